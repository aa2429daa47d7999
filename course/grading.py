"""The autograder's machinery (the command line is :mod:`course.grade`).

:func:`grade` runs the assignment's checks (``course/checks/a{1..4}.py``) on a
submission folder and returns a :class:`GradeReport`: one line per check with its
points, then the total. The grader never imports the submission: each check that needs
the submission's code starts its own sandboxed process (:mod:`course.sandbox`), calls
the submission's functions through :mod:`course.server` with data, and validates what
comes back; the env, the locked evaluation and every verdict stay in the grader's
process. A check's time limit is the wall-clock deadline of that process, after which
it is killed. Files the checks read from the folder (``actor.json``, models,
``answer.md``) are read by the grader as data: regular files inside the folder only,
size-limited, never executed or unpickled.

Results files (one per evaluation, :mod:`course.results`) are written by the caller
(:func:`course.grade.main`) from :attr:`GradeReport.evaluations`, after every child is
gone. A check that finds an unfinished template fails with the TODO's message, never a
traceback.

Evaluation seeds: ``--seeds-file``, else ``AIBO_GRADER_SEEDS``, else the public seeds
(:func:`course.evaluation.grader_seeds`).
"""

from __future__ import annotations

import importlib
import os
import stat
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from course.evaluation import grader_seeds
from course.sandbox import (
    Limits,
    SubmissionCrashed,
    SubmissionError,
    SubmissionProcess,
    SubmissionTimeout,
    require_sandbox,
)
from envs.evaluation import EvaluationResult

__all__ = [
    "ASSIGNMENTS",
    "Assignment",
    "Check",
    "CheckFailed",
    "CheckOutcome",
    "Context",
    "Evaluation",
    "GradeReport",
    "grade",
    "load_assignment",
]

ASSIGNMENTS = ("a1", "a2", "a3", "a4")
"""The assignments, each with a handout in ``course/assignments/{id}/README.md``."""
MAX_FILE_BYTES = 64 * 2**20
"""Largest submission file the grader reads (a model file is well below)."""


class CheckFailed(Exception):
    """A check's verdict that the submission falls short (the message says how)."""


@dataclass(frozen=True)
class Evaluation:
    """An evaluation a check ran in the grader: what its results file will record.

    Attributes:
        name: The evaluation's name (``"policy"``, ``"absorbing"``, ...).
        result: Its episodes.
        env_kwargs: The ``gym.make`` keyword arguments it ran with.
        replay: The policy, for a replay of one episode (``None``: no replay).
    """

    name: str
    result: EvaluationResult
    env_kwargs: dict[str, Any]
    replay: Callable[[Any], int] | None = field(default=None, compare=False)


@dataclass
class Context:
    """What a check gets: the submission and the grader's settings.

    Attributes:
        assignment: The assignment id.
        submission_dir: The submission folder.
        seeds: The grader's evaluation seeds (one episode each).
        options: Per-assignment settings from the command line (e.g. ``timesteps``).
        sandbox: The sandbox kind (:data:`course.sandbox.SANDBOXES`).
        evaluations: Evaluations run so far (filled by :meth:`record`).
        cache: What one check measured that later checks of the grading reuse (the
            grader's own data, never the submission's objects).
    """

    assignment: str
    submission_dir: Path
    seeds: list[int]
    options: dict[str, Any] = field(default_factory=dict)
    sandbox: str = "bubblewrap"
    evaluations: list[Evaluation] = field(default_factory=list)
    cache: dict[str, Any] = field(default_factory=dict)
    _child: SubmissionProcess | None = field(default=None, repr=False)
    _limit_s: float = field(default=60.0, repr=False)

    def call(self, operation: str, **params: Any) -> Any:
        """Call the submission through :mod:`course.server` (its process starts on first use).

        Raises:
            course.sandbox.SubmissionError: The submission's code raised or exited.
            course.sandbox.SubmissionTimeout: Past the check's time limit.
            course.sandbox.SubmissionCrashed: Its process ended or broke the protocol.
        """
        if self._child is None:
            self._child = SubmissionProcess(
                self.submission_dir, Limits(wall_s=self._limit_s), self.sandbox,
                numba_cache=self.cache.get("numba cache"),
            ).__enter__()  # fmt: skip
        return self._child.call(operation, **params)

    def _end_child(self) -> str:
        """Kill the check's process (if any); what it printed."""
        child, self._child = self._child, None
        if child is None:
            return ""
        child.close()
        return child.output

    def read(self, name: str, limit: int = MAX_FILE_BYTES) -> bytes:
        """The bytes of a file of the submission, read once.

        Only a regular file inside the folder (no symbolic link anywhere on the way),
        of at most ``limit`` bytes.

        Raises:
            CheckFailed: If it is missing, not such a file, or too large.
        """
        root = self.submission_dir.resolve()
        path = root / name
        if not os.path.lexists(path):
            raise CheckFailed(f"{name} is missing from the submission folder {self.submission_dir}")
        if path.resolve() != path or root not in path.parents:
            raise CheckFailed(f"{name} must be a file in the submission folder, not a link")
        try:
            descriptor = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
        except OSError as error:
            raise CheckFailed(f"{name} cannot be read: {error.strerror}") from None
        with os.fdopen(descriptor, "rb") as handle:
            info = os.fstat(handle.fileno())
            if not stat.S_ISREG(info.st_mode):
                raise CheckFailed(f"{name} must be a regular file")
            if info.st_size > limit:
                raise CheckFailed(f"{name} has {info.st_size} bytes, more than the {limit} allowed")
            data = handle.read(limit + 1)
        if len(data) > limit:
            raise CheckFailed(f"{name} has more than the {limit} bytes allowed")
        return data

    def record(
        self,
        result: EvaluationResult,
        name: str,
        env_kwargs: dict[str, Any] | None = None,
        replay: Callable[[Any], int] | None = None,
    ) -> None:
        """Note an evaluation on :attr:`seeds` for its results file (and its replay)."""
        self.evaluations.append(Evaluation(name, result, dict(env_kwargs or {}), replay))


@dataclass(frozen=True)
class CheckOutcome:
    """A check's result.

    Attributes:
        name: The check's name.
        score: Points earned.
        max_score: Points available.
        passed: Whether it passed.
        output: What it found (a sentence or a few lines).
        seconds: Wall time.
        leaderboard: Figures it contributes to Gradescope's leaderboard.
    """

    name: str
    score: float
    max_score: float
    passed: bool
    output: str
    seconds: float
    leaderboard: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class Check:
    """One graded test.

    Attributes:
        name: Shown in the summary.
        points: Points for passing.
        time_limit_s: Wall-clock limit (s) of the check's submission process (its
            start, imports and every call); past it the process is killed and the check
            fails. The grader's own evaluation is not counted.
        run: Does the work; returns the message of a pass (or ``(message, leaderboard)``),
            raises :class:`CheckFailed` with the message of a failure.
    """

    name: str
    points: float
    time_limit_s: float
    run: Callable[[Context], str | tuple[str, dict[str, float]]]


@dataclass(frozen=True)
class Assignment:
    """An assignment's checks and defaults.

    Attributes:
        id: ``"a1"`` .. ``"a4"``.
        title: Its title.
        checks: The checks, run in order.
        default_episodes: Evaluation episodes when ``--episodes`` is not given.
        standard_env_kwargs: Each evaluation's ``gym.make`` keyword arguments, by name:
            the leaderboard refuses results files of an evaluation with others.
    """

    id: str
    title: str
    checks: tuple[Check, ...]
    default_episodes: int
    standard_env_kwargs: dict[str, dict[str, Any]] = field(default_factory=dict)


@dataclass(frozen=True)
class GradeReport:
    """The outcome of grading one submission.

    Attributes:
        assignment: The assignment graded.
        outcomes: One per check run, in order.
        seconds: Total wall time.
        evaluations: The evaluations the checks ran (for the results files).
        seeds: The seeds evaluated on (never written anywhere but as a hash).
        sandbox: The sandbox the submission ran in.
    """

    assignment: Assignment
    outcomes: tuple[CheckOutcome, ...]
    seconds: float
    evaluations: tuple[Evaluation, ...] = ()
    seeds: tuple[int, ...] = ()
    sandbox: str = "bubblewrap"

    @property
    def score(self) -> float:
        """Points earned."""
        return sum(o.score for o in self.outcomes)

    @property
    def max_score(self) -> float:
        """Points available."""
        return sum(o.max_score for o in self.outcomes)

    @property
    def passed(self) -> bool:
        """Whether every check passed."""
        return bool(self.outcomes) and all(o.passed for o in self.outcomes)

    def summary(self) -> str:
        """The human summary: one line per check, its output indented, then the total."""
        lines = [f"Assignment {self.assignment.id}: {self.assignment.title}"]
        for outcome in self.outcomes:
            mark = "PASS" if outcome.passed else "FAIL"
            lines.append(
                f"  [{mark}] {outcome.name}: {outcome.score:g}/{outcome.max_score:g} points "
                f"({outcome.seconds:.1f} s)"
            )
            lines.extend(f"         {line}" for line in outcome.output.splitlines())
        lines.append(f"Total: {self.score:g}/{self.max_score:g} points in {self.seconds:.0f} s")
        return "\n".join(lines)

    def gradescope(self) -> dict[str, Any]:
        """Gradescope's ``results.json`` content.

        The autograder's own standard output stays hidden from students
        (``stdout_visibility``); the tests' outputs are the checks' verdicts and what the
        submission printed, which holds nothing the student's code did not have.
        """
        leaderboard = [
            {"name": key, "value": value, "order": "desc" if "success" in key else "asc"}
            for outcome in self.outcomes
            for key, value in outcome.leaderboard.items()
        ]
        return {
            "score": self.score,
            "execution_time": round(self.seconds, 1),
            "output": self.summary(),
            "stdout_visibility": "hidden",
            "tests": [
                {
                    "name": o.name,
                    "score": o.score,
                    "max_score": o.max_score,
                    "status": "passed" if o.passed else "failed",
                    "output": o.output,
                }
                for o in self.outcomes
            ],
            "leaderboard": leaderboard,
        }


def _run_check(check: Check, context: Context) -> CheckOutcome:
    start = time.perf_counter()
    leaderboard: dict[str, float] = {}
    context._limit_s = check.time_limit_s
    try:
        value = check.run(context)
        message, leaderboard = value if isinstance(value, tuple) else (value, {})
        passed = True
    except CheckFailed as failure:
        message, passed = str(failure), False
    except SubmissionError as error:
        prefix = {"todo": "not done yet: ", "error": "the submission raised "}.get(error.kind, "")
        message, passed = f"{prefix}{error}", False
    except (SubmissionTimeout, SubmissionCrashed) as error:
        message, passed = str(error), False
    finally:
        printed = context._end_child()
    if printed:
        message = f"{message}\nprinted by the submission:\n{printed}"
    return CheckOutcome(
        name=check.name,
        score=check.points if passed else 0.0,
        max_score=check.points,
        passed=passed,
        output=message,
        seconds=time.perf_counter() - start,
        leaderboard=leaderboard if passed else {},
    )


def load_assignment(assignment_id: str) -> Assignment:
    """The :class:`Assignment` of ``course/checks/{assignment_id}.py``.

    Raises:
        ValueError: For an unknown id (the message lists the known ones).
    """
    if assignment_id not in ASSIGNMENTS:
        raise ValueError(f"unknown assignment {assignment_id!r}; choose one of {ASSIGNMENTS}")
    module = importlib.import_module(f"course.checks.{assignment_id}")
    assignment: Assignment = module.ASSIGNMENT
    return assignment


def select_checks(assignment: Assignment, question: str | None) -> tuple[Check, ...]:
    """The checks to run: all, or the one ``question`` names (its number from 1, or its name).

    Raises:
        ValueError: If ``question`` names no check (the message lists them).
    """
    if question is None:
        return assignment.checks
    for number, check in enumerate(assignment.checks, 1):
        if question in (str(number), check.name):
            return (check,)
    known = ", ".join(f"{n} ({c.name})" for n, c in enumerate(assignment.checks, 1))
    raise ValueError(f"{assignment.id} has no check {question!r}; its checks: {known}")


def grade(
    assignment_id: str,
    submission_dir: str | os.PathLike[str],
    *,
    episodes: int | None = None,
    seeds_file: str | os.PathLike[str] | None = None,
    options: dict[str, Any] | None = None,
    sandbox: str = "bubblewrap",
    question: str | None = None,
) -> GradeReport:
    """Grade a submission folder.

    Args:
        assignment_id: ``"a1"`` .. ``"a4"``.
        submission_dir: The folder holding the student's files.
        episodes: Evaluation episodes (default: the assignment's).
        seeds_file: A file of grader seeds (else ``AIBO_GRADER_SEEDS``, else public seeds).
        options: Per-assignment settings (e.g. ``{"timesteps": 512}`` for a4).
        sandbox: Where the submission's code runs (:data:`course.sandbox.SANDBOXES`).
        question: Run only this check (its number from 1, or its name).

    Returns:
        The report (nothing is printed or written).

    Raises:
        ValueError: On an unknown assignment or check, a missing submission folder, or
            seeds that the submissions could read or that overlap the training seeds.
        course.sandbox.SandboxUnavailable: If the sandbox cannot run here.
    """
    assignment = load_assignment(assignment_id)
    checks = select_checks(assignment, question)
    folder = Path(submission_dir)
    if not folder.is_dir():
        raise ValueError(f"submission folder {str(folder)!r} does not exist")
    require_sandbox(sandbox)
    seeds = grader_seeds(episodes or assignment.default_episodes, seeds_file, guard=True)
    context = Context(
        assignment=assignment.id,
        submission_dir=folder,
        seeds=seeds,
        options=dict(options or {}),
        sandbox=sandbox,
    )
    start = time.perf_counter()
    outcomes = tuple(_run_check(check, context) for check in checks)
    return GradeReport(
        assignment,
        outcomes,
        time.perf_counter() - start,
        tuple(context.evaluations),
        tuple(seeds),
        sandbox,
    )
