"""The autograder's machinery (the command line is :mod:`course.grade`).

:func:`grade` runs the assignment's checks (``course/checks/a{1..4}.py``) on a submission folder, each
within its own time limit, and prints a human summary: one line per check with its
points, then the total. Two machine-readable outputs land in ``--output-dir`` (default
``grading/``):

- ``gradescope.json``: Gradescope's autograder format (``--gradescope PATH``
  writes it elsewhere, e.g. ``/autograder/results/results.json``);
- ``{assignment}_{name}_results.json`` (one per evaluation the checks ran): the results
  files of :mod:`course.results`, which :mod:`course.leaderboard` ranks.

A check that finds an unfinished template (a ``NotImplementedError`` from a TODO) fails
with the TODO's message, never a traceback. The exit code is 0 when every check passed,
1 otherwise, 2 on bad arguments.

Evaluation seeds: ``--seeds-file``, else ``AIBO_GRADER_SEEDS``, else the public seeds
(:func:`course.evaluation.grader_seeds`).
"""

from __future__ import annotations

import contextlib
import importlib
import importlib.util
import io
import os
import signal
import sys
import time
import traceback
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from types import FrameType, ModuleType
from typing import Any

from course.evaluation import grader_seeds, seeds_hash
from course.results import make_results, write_results
from envs.evaluation import EvaluationResult

__all__ = [
    "ASSIGNMENTS",
    "Assignment",
    "Check",
    "CheckFailed",
    "CheckOutcome",
    "Context",
    "GradeReport",
    "grade",
    "load_assignment",
]

ASSIGNMENTS = ("a1", "a2", "a3", "a4")
"""The assignments, each with a handout in ``course/assignments/{id}/README.md``."""


class CheckFailed(Exception):
    """A check's verdict that the submission falls short (the message says how)."""


class CheckTimeout(Exception):
    """A check ran past its time limit."""


@dataclass
class Context:
    """What a check gets: the submission and the grader's settings.

    Attributes:
        assignment: The assignment id.
        submission_dir: The submission folder.
        seeds: The grader's evaluation seeds (one episode each).
        output_dir: Where results files go.
        options: Per-assignment settings from the command line (e.g. ``timesteps``).
        results: Results records written so far (filled by :meth:`record`).
    """

    assignment: str
    submission_dir: Path
    seeds: list[int]
    output_dir: Path
    options: dict[str, Any] = field(default_factory=dict)
    results: list[Path] = field(default_factory=list)
    _modules: dict[str, ModuleType] = field(default_factory=dict, repr=False)

    def file(self, name: str) -> Path:
        """A file of the submission; fails the check with a clear message if it is missing."""
        path = self.submission_dir / name
        if not path.exists():
            raise CheckFailed(f"{name} is missing from the submission folder {self.submission_dir}")
        return path

    def module(self, name: str = "submission.py") -> ModuleType:
        """Import a Python file of the submission (once), failing the check on import errors."""
        if name not in self._modules:
            path = self.file(name)
            module_name = f"_course_{self.assignment}_{path.stem}_{abs(hash(str(path)))}"
            spec = importlib.util.spec_from_file_location(module_name, path)
            if spec is None or spec.loader is None:
                raise CheckFailed(f"{name} cannot be imported as Python")
            module = importlib.util.module_from_spec(spec)
            sys.modules[module_name] = module
            try:
                spec.loader.exec_module(module)
            except Exception as error:
                del sys.modules[module_name]
                raise CheckFailed(f"importing {name} failed: {_short_error(error, path)}") from None
            self._modules[name] = module
        return self._modules[name]

    def function(self, name: str, file: str = "submission.py") -> Callable[..., Any]:
        """A function the submission must define."""
        module = self.module(file)
        value = getattr(module, name, None)
        if not callable(value):
            raise CheckFailed(f"{file} must define a function {name}(...); it is missing")
        return value

    def record(
        self, result: EvaluationResult, name: str, env_kwargs: dict[str, Any] | None = None
    ) -> Path:
        """Write a results file for an evaluation on :attr:`seeds`."""
        student = self.options.get("name") or self.submission_dir.resolve().name
        record = make_results(
            result,
            name=f"{student}" if name == "policy" else f"{student}:{name}",
            seeds_sha256=seeds_hash(self.seeds),
            assignment=self.assignment,
            env_kwargs=env_kwargs,
        )
        path = write_results(record, self.output_dir / f"{self.assignment}_{name}_results.json")
        self.results.append(path)
        return path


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
        time_limit_s: Wall-time limit (s); past it the check fails.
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
    """

    id: str
    title: str
    checks: tuple[Check, ...]
    default_episodes: int


@dataclass(frozen=True)
class GradeReport:
    """The outcome of grading one submission.

    Attributes:
        assignment: The assignment graded.
        outcomes: One per check, in order.
        seconds: Total wall time.
        results_files: The results files written.
    """

    assignment: Assignment
    outcomes: tuple[CheckOutcome, ...]
    seconds: float
    results_files: tuple[Path, ...]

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
        return all(o.passed for o in self.outcomes)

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
        """Gradescope's ``results.json`` content."""
        leaderboard = [
            {"name": key, "value": value, "order": "desc" if "success" in key else "asc"}
            for outcome in self.outcomes
            for key, value in outcome.leaderboard.items()
        ]
        return {
            "score": self.score,
            "execution_time": round(self.seconds, 1),
            "output": self.summary(),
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


def _short_error(error: BaseException, near: Path | None = None) -> str:
    """``Type: message``, with the deepest line of the submission's own files it came from."""
    where = ""
    frames = traceback.extract_tb(error.__traceback__)
    if near is not None:
        own = [f for f in frames if Path(f.filename).resolve().parent == near.resolve().parent]
        if own:
            where = f" (at {Path(own[-1].filename).name}, line {own[-1].lineno})"
    elif frames:
        where = f" (at {Path(frames[-1].filename).name}, line {frames[-1].lineno})"
    return f"{type(error).__name__}: {error}{where}"


@contextlib.contextmanager
def _time_limit(seconds: float) -> Iterator[None]:
    """Raise :class:`CheckTimeout` in the main thread after ``seconds`` of wall time."""

    def alarm(signum: int, frame: FrameType | None) -> None:
        raise CheckTimeout

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _run_check(check: Check, context: Context) -> CheckOutcome:
    start = time.perf_counter()
    leaderboard: dict[str, float] = {}
    captured = io.StringIO()
    try:
        with _time_limit(check.time_limit_s), contextlib.redirect_stdout(captured):
            value = check.run(context)
        message, leaderboard = value if isinstance(value, tuple) else (value, {})
        passed = True
    except CheckFailed as failure:
        message, passed = str(failure), False
    except CheckTimeout:
        message, passed = f"time limit of {check.time_limit_s:g} s exceeded", False
    except NotImplementedError as todo:
        message, passed = f"not done yet: {todo}", False
    except Exception as error:  # a bug in the submission: say where, briefly
        submission = context.submission_dir / "submission.py"
        message, passed = f"the submission raised {_short_error(error, submission)}", False
    printed = captured.getvalue().strip()
    if printed and passed:
        message = f"{message}\n{printed}"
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


def grade(
    assignment_id: str,
    submission_dir: str | os.PathLike[str],
    *,
    episodes: int | None = None,
    seeds_file: str | os.PathLike[str] | None = None,
    output_dir: str | os.PathLike[str] = "grading",
    options: dict[str, Any] | None = None,
) -> GradeReport:
    """Grade a submission folder.

    Args:
        assignment_id: ``"a1"`` .. ``"a4"``.
        submission_dir: The folder holding the student's files.
        episodes: Evaluation episodes (default: the assignment's).
        seeds_file: A file of grader seeds (else ``AIBO_GRADER_SEEDS``, else public seeds).
        output_dir: Where results files go.
        options: Per-assignment settings (e.g. ``{"timesteps": 512}`` for a4).

    Returns:
        The report (nothing is printed or written besides the results files).

    Raises:
        ValueError: On an unknown assignment or a missing submission folder.
    """
    assignment = load_assignment(assignment_id)
    folder = Path(submission_dir)
    if not folder.is_dir():
        raise ValueError(f"submission folder {str(folder)!r} does not exist")
    context = Context(
        assignment=assignment.id,
        submission_dir=folder,
        seeds=grader_seeds(episodes or assignment.default_episodes, seeds_file),
        output_dir=Path(output_dir),
        options=dict(options or {}),
    )
    start = time.perf_counter()
    outcomes = tuple(_run_check(check, context) for check in assignment.checks)
    return GradeReport(assignment, outcomes, time.perf_counter() - start, tuple(context.results))
