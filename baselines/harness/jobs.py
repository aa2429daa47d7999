"""The job model of the experiment harness: jobs, run folders, fingerprints, the cache rule.

Every experiment of the project (:mod:`baselines.compare`, ``benchmarks/learner_study.py``,
``benchmarks/episode_endings.py``) is a list of :class:`Job` run by
:func:`baselines.harness.run.run_jobs` on a backend (:mod:`baselines.harness.local`,
:mod:`baselines.harness.ray_backend`) and reported by
:func:`baselines.harness.report.write_report`.

**Job model.** A job is a module-level *runner* function, a JSON-ready *config* and a
folder. ``runner(config, context)`` trains and/or evaluates, writes its files into
``context.job_dir`` and returns a :class:`JobOutput` (the final held-out evaluation,
written by :func:`evaluate_into`, the env steps used and the learning-curve file).
:func:`execute` runs one job in its folder and never raises.

**Run-folder layout.** ``{output_dir}/runs/{job.name}/`` holds ``job.json`` (written
first: the config and fingerprint), the runner's files, ``episodes.csv`` (every
final-evaluation episode), ``progress.json`` (the env steps done, by what they were for
and by env, while it runs: :data:`PROGRESS_FILE`) and ``result.json`` (written last,
atomically: its presence with the job's fingerprint means the job finished).
``result.json`` records the SHA-256 of ``episodes.csv`` and of the learning-curve file
(``files``) and carries a checksum of its own content (:mod:`aibo_common.reading`). A
failed job writes ``error.txt`` (its traceback) instead of ``result.json``. The report
files go into ``output_dir``.

**Cache rule.** A job's fingerprint (:func:`job_fingerprint`) digests its runner, its
config and the source of all the code it can run (:func:`code_digest`). Then:

- a finished job (:func:`load_finished`: ``result.json`` with the same fingerprint and a
  valid checksum, whose files are the ones it recorded and agree with it) is skipped;
  a job whose files disagree (an edited, truncated or swapped ``episodes.csv``, a
  ``result.json`` written before checksums existed) counts as not finished and reruns;
- otherwise, a job whose runner can resume (``Job.resumable``) and whose ``job.json`` has
  the same fingerprint was interrupted: it is resumed in its folder;
- otherwise (never started, failed, or a changed config or code) the folder is emptied and
  the job runs from the start. ``force`` reruns everything.
"""

from __future__ import annotations

import hashlib
import json
import math
import shutil
import sys
import time
import traceback
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from functools import cache
from importlib.util import find_spec
from pathlib import Path
from typing import Any

from aibo_common.files import write_csv_atomic, write_text_atomic
from aibo_common.progress import progress_file
from aibo_common.provenance import provenance
from aibo_common.reading import (
    InvalidFileError,
    file_sha256,
    is_number,
    read_csv,
    read_json_object,
    verify_checksum,
    with_checksum,
)
from aibo_common.spec import ENV_ID
from envs.evaluation import EpisodeResult, EvaluationResult, Policy, evaluate_policy

RUNS_DIR = "runs"
"""Sub-folder of the output folder holding one folder per job."""

JOB_FILE = "job.json"

RESULT_FILE = "result.json"

ERROR_FILE = "error.txt"

EPISODES_FILE = "episodes.csv"

PROGRESS_FILE = "progress.json"
"""The env steps a running job has done so far (:class:`aibo_common.progress.ProgressFile`,
written by :func:`execute` at most once a second; the parent's progress bar reads it)."""

INTERRUPTED = "interrupted"
"""``status`` of a job that Ctrl-C stopped (besides ``"ok"`` and ``"failed"``)."""

EPISODE_FIELDS: tuple[str, ...] = tuple(f.name for f in fields(EpisodeResult))
"""Columns of ``episodes.csv``: the fields of :class:`envs.evaluation.EpisodeResult`."""

CODE_SOURCES: tuple[tuple[str, str], ...] = (
    ("aibo_common", "**/*.py"),
    ("envs", "**/*.py"),
    ("fuzzy_agent", "**/*.py"),
    ("baselines", "**/*.py"),
    ("baselines", "**/*.yml"),
    ("assets", "*.xml"),
)
"""``(package, glob)`` of every file a job's result can depend on (:func:`code_digest`)."""

REPORT_ONLY: tuple[str, ...] = (
    "baselines/harness/cli.py", "baselines/presets.yml", "baselines/harness/report.py",
    "baselines/harness/stats.py", "baselines/harness/ray_backend.py", "baselines/harness/tune.py",
    "baselines/sweep.py", "aibo_common/ray_cluster.py", "baselines/harness/paired.py",
    "baselines/harness/aggregates.py", "baselines/harness/comparison.py",
    "baselines/harness/html_page.py", "baselines/comparison_report.py", "baselines/replays.py",
)  # fmt: skip
"""Files of :data:`CODE_SOURCES` that no job runs (command lines, presets whose values are
in each job's config, the report, where jobs run): changing them reruns nothing."""


@dataclass(frozen=True)
class JobContext:
    """What a runner is told besides its config.

    Attributes:
        job_dir: The job's folder (the runner owns it).
        resume: The folder holds an interrupted run of this very job: continue it.
        verbose: 0 quiet, 1 the runner may print progress lines.
    """

    job_dir: Path
    resume: bool = False
    verbose: int = 0


@dataclass(frozen=True)
class JobOutput:
    """What a runner returns.

    Attributes:
        evaluation: The final held-out evaluation summary
            (:meth:`envs.evaluation.EvaluationResult.summary`).
        env_steps: Env steps used for training (0 for fixed controllers).
        learning_curve: The learning-curve CSV relative to the job folder, or None.
        pretrain_env_steps: Env steps on a pre-training env (the kinematic twin) before
            the ``env_steps``; kept apart, never summed with them.
    """

    evaluation: Mapping[str, float]
    env_steps: int = 0
    learning_curve: str | None = None
    pretrain_env_steps: int = 0


Runner = Callable[[Mapping[str, Any], JobContext], JobOutput]
"""``runner(config, context) -> JobOutput``; must be a module-level function (pickled)."""


@dataclass(frozen=True)
class Job:
    """One unit of an experiment.

    Attributes:
        name: Folder name under ``runs/``, unique in the experiment.
        group: The table row it belongs to (an agent, a variant, a mode).
        label: The row's name in tables and plots.
        seed: Its seed.
        title: Its progress-line name, e.g. ``"ppo seed 0, 10k steps"``.
        runner: The function that runs it.
        config: Everything the result depends on besides code (JSON-ready).
        cost: Expected relative cost; longer jobs start first.
        resumable: The runner can continue an interrupted run (``JobContext.resume``).
        step_costs: The share of ``cost`` one reported env step of each kind stands for
            (keys :func:`aibo_common.progress.step_key`, e.g.
            ``"eval/AiboApproachBall-v0"``), so that a progress bar can count a running
            job's steps as work done; none: the job counts when it ends.
    """

    name: str
    group: str
    label: str
    seed: int
    title: str
    runner: Runner
    config: Mapping[str, Any] = field(default_factory=dict)
    cost: float = 1.0
    resumable: bool = False
    step_costs: Mapping[str, float] = field(default_factory=dict)


def read_csv_rows(path: Path) -> list[dict[str, str]]:
    """The rows of a CSV file with a header, as dicts of strings.

    Raises:
        FileNotFoundError: If there is no such file.
        aibo_common.reading.InvalidFileError: If it is not a regular UTF-8 CSV file whose
            rows all have the header's fields (:func:`aibo_common.reading.read_csv`).
    """
    return read_csv(path, ())


def _parse_bool(text: str) -> bool:
    if text not in ("True", "False"):
        raise ValueError(f"True or False, got {text[:20]!r}")
    return text == "True"


def _parse_count(text: str) -> int:
    value = int(text)
    if value < 0:
        raise ValueError(f"an integer >= 0, got {value}")
    return value


def read_episodes(path: Path) -> EvaluationResult:
    """An ``episodes.csv`` file (:func:`evaluate_into`) read back, every field checked.

    Raises:
        FileNotFoundError: If there is no such file.
        aibo_common.reading.InvalidFileError: Naming the file, the row and the column of
            the first bad value (the header must be :data:`EPISODE_FIELDS`).
    """
    rows = read_csv(path, EPISODE_FIELDS)
    episodes = []
    for number, row in enumerate(rows, start=1):
        column = "seed"
        try:
            seed = _parse_count(row["seed"])
            column = "success"
            success = _parse_bool(row["success"])
            column = "commands_to_ball"
            commands = None if row["commands_to_ball"] == "" else _parse_count(row[column])
            column = "length"
            length = _parse_count(row["length"])
            column = "episode_return"
            episode_return = float(row["episode_return"])
            column = "fell"
            fell = _parse_bool(row["fell"])
        except ValueError as error:
            raise InvalidFileError(
                path, f"in row {number} is not valid ({error})", column
            ) from None
        if commands is not None and commands > length:
            raise InvalidFileError(
                path, f"in row {number} is more than its 'length'", "commands_to_ball"
            )
        if not math.isfinite(episode_return):
            raise InvalidFileError(path, f"in row {number} is not finite", "episode_return")
        episodes.append(EpisodeResult(seed, success, commands, length, episode_return, fell))
    return EvaluationResult(tuple(episodes))


def seeded_jobs(
    group: str,
    label: str,
    seeds: Sequence[int],
    runner: Runner,
    config: Mapping[str, Any],
    *,
    title: str,
    cost: float = 1.0,
    resumable: bool = False,
    prefix: str = "",
    step_costs: Mapping[str, float] | None = None,
) -> list[Job]:
    """The jobs of one row, one per seed.

    Each is named ``{prefix}{group}__{seed}``, titled ``"{group} seed {seed}, {title}"``
    and has ``config`` plus ``"seed"``.
    """
    return [
        Job(
            name=f"{prefix}{group}__{seed}",
            group=group,
            label=label,
            seed=seed,
            title=f"{group} seed {seed}, {title}",
            runner=runner,
            config={**config, "seed": seed},
            cost=cost,
            resumable=resumable,
            step_costs=dict(step_costs or {}),
        )  # fmt: skip
        for seed in seeds
    ]


def _package_dir(package: str) -> Path:
    spec = find_spec(package)
    if spec is None or not spec.submodule_search_locations:
        raise ModuleNotFoundError(f"package {package!r} not found")
    return Path(next(iter(spec.submodule_search_locations)))


def _source_files(
    sources: Iterable[tuple[str, str]], exclude: Iterable[str] = REPORT_ONLY
) -> list[tuple[str, Path]]:
    files: dict[str, Path] = {}
    for package, pattern in sources:
        root = _package_dir(package)
        for path in root.glob(pattern):
            name = f"{package}/{path.relative_to(root).as_posix()}"
            if path.is_file() and "__pycache__" not in path.parts and name not in exclude:
                files[name] = path
    return sorted(files.items())


def digest_files(files: Iterable[tuple[str, Path]]) -> str:
    """SHA-256 (hex, 16 digits) of the names and bytes of ``(name, path)`` pairs."""
    hasher = hashlib.sha256()
    for name, path in files:
        hasher.update(name.encode() + b"\0" + path.read_bytes() + b"\0")
    return hasher.hexdigest()[:16]


@cache
def code_digest(
    sources: tuple[tuple[str, str], ...] = CODE_SOURCES, exclude: tuple[str, ...] = REPORT_ONLY
) -> str:
    """Digest of every file in ``sources`` but ``exclude`` (default: the whole code a job runs).

    Coarse on purpose: any change to the env, the fuzzy package, the baselines or their
    hyperparameter files changes every job's fingerprint, so no stored result outlives a
    change of the code it ran (cached per process).
    """
    return digest_files(_source_files(sources, exclude))


def _runner_name(runner: Runner) -> str:
    return f"{runner.__module__}.{runner.__qualname__}"


def _runner_file(runner: Runner) -> Path | None:
    module = sys.modules.get(runner.__module__)
    path = getattr(module, "__file__", None)
    return Path(path) if path else None


def job_fingerprint(job: Job) -> str:
    """Digest of the job's runner, config and code (:func:`code_digest`).

    A runner defined outside the packages of :data:`CODE_SOURCES` (a benchmark script)
    adds its own file to the digest.
    """
    parts: dict[str, Any] = {
        "runner": _runner_name(job.runner),
        "config": job.config,
        "code": code_digest(),
    }
    runner_file = _runner_file(job.runner)
    if runner_file is not None and not any(
        runner_file.is_relative_to(_package_dir(p)) for p, _ in CODE_SOURCES
    ):
        parts["runner_file"] = digest_files([(runner_file.name, runner_file)])
    text = json.dumps(parts, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def job_dir(output_dir: Path, job: Job) -> Path:
    """The folder of ``job`` in the experiment folder ``output_dir``."""
    return Path(output_dir) / RUNS_DIR / job.name


def _read_json(path: Path) -> dict[str, Any] | None:
    try:
        return read_json_object(path)
    except (OSError, InvalidFileError):  # missing, not a file, binary, not strict JSON, ...
        return None


def _is_count(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value >= 0


RESULT_FIELDS = frozenset({
    "name", "group", "seed", "fingerprint", "status", "evaluation", "env_steps",
    "pretrain_env_steps", "learning_curve", "resumed", "wall_time_s", "files", "provenance",
    "checksum",
})  # fmt: skip
"""The keys of a finished job's ``result.json`` (:func:`execute`)."""
CURVE_COLUMNS = ("env_steps", "success_rate", "mean_return")
"""Columns every learning-curve file has (:data:`baselines.harness.contract.CURVE_FIELDS`)."""


def read_curve_file(path: Path) -> list[dict[str, float]]:
    """A learning-curve CSV read back: the :data:`CURVE_COLUMNS` at least, every value a number.

    An empty value (a figure an evaluation did not have) reads as NaN.

    Raises:
        FileNotFoundError: If there is no such file.
        aibo_common.reading.InvalidFileError: Naming the file, the row and the column.
    """
    rows = []
    for number, row in enumerate(read_csv(path, CURVE_COLUMNS), start=1):
        values = {}
        for column, text in row.items():
            try:
                values[column] = float(text) if text != "" else math.nan
            except ValueError:
                raise InvalidFileError(path, f"in row {number} is not a number: {text[:20]!r}",
                                       column) from None  # fmt: skip
        rows.append(values)
    return rows


def job_env_ids(config: Mapping[str, Any]) -> tuple[str, ...]:
    """The env ids a job's config runs: its task (default ``AiboApproachBall-v0``) and training env."""
    ids = [str(config.get("env_id") or ENV_ID)]
    if config.get("train_env") and config["train_env"] not in ids:
        ids.append(str(config["train_env"]))
    return tuple(ids)


def _checked_files(learning_curve: str | None) -> tuple[str, ...]:
    """The files of a job folder whose SHA-256 its ``result.json`` records."""
    return (EPISODES_FILE, *([learning_curve] if learning_curve else []))


def _inside(folder: Path, relative: str) -> bool:
    """Whether ``relative`` names a file inside ``folder`` (no absolute path, no ``..``)."""
    path = Path(relative)
    return not path.is_absolute() and ".." not in path.parts and relative not in ("", ".")


def _same_summary(a: dict[str, Any], b: dict[str, Any]) -> bool:
    """Equal summaries (NaN equal to NaN: no successful episode has no mean commands)."""
    return a.keys() == b.keys() and all(
        x == y or (isinstance(x, float) and isinstance(y, float) and math.isnan(x) and math.isnan(y))
        for x, y in ((a[k], b[k]) for k in a)
    )  # fmt: skip


def result_problem(folder: Path, result: dict[str, Any], fingerprint: str) -> str | None:
    """Why the stored ``result`` of ``folder`` does not make the job finished (None if it does).

    It must be a finished job's record with the fingerprint, of the folder's job, with a
    valid checksum; ``job.json`` must have the same fingerprint; ``episodes.csv`` and the
    learning curve must be the files it recorded (SHA-256) and read back cleanly, and the
    episodes must give its evaluation.
    """
    if result.get("fingerprint") != fingerprint:
        return "another fingerprint (other settings or code)"
    if result.get("status") != "ok":
        return f"status {result.get('status')!r}"
    if set(result) != RESULT_FIELDS:
        return f"its keys are not those of a finished job ({sorted(set(result) ^ RESULT_FIELDS)})"
    try:
        verify_checksum(result, folder / RESULT_FILE)
    except InvalidFileError as error:
        return str(error)
    evaluation, curve, files = result["evaluation"], result["learning_curve"], result["files"]
    if not (
        isinstance(evaluation, dict)
        and all(isinstance(k, str) and is_number(v) for k, v in evaluation.items())
        and _is_count(result["env_steps"])
        and _is_count(result["pretrain_env_steps"])
        and is_number(result["wall_time_s"])
        and result["name"] == folder.name
        and (curve is None or (isinstance(curve, str) and _inside(folder, curve)))
        and isinstance(files, dict)
        and all(
            isinstance(k, str) and _inside(folder, k) and isinstance(v, str)
            for k, v in files.items()
        )  # fmt: skip
    ):
        return "a field of the wrong type or value"
    started = _read_json(folder / JOB_FILE)
    if started is None or started.get("fingerprint") != fingerprint:
        return f"{JOB_FILE} is missing or of another job"
    for name in {*_checked_files(curve), *files}:
        path = folder / name
        try:
            digest = file_sha256(path) if path.exists() or path.is_symlink() else None
        except (OSError, InvalidFileError) as error:
            return str(error)
        if digest != files.get(name):
            return f"{name} is not the file {RESULT_FILE} recorded (changed, missing or added)"
    try:
        if EPISODES_FILE in files:
            summary = read_episodes(folder / EPISODES_FILE).summary()
            if not _same_summary(summary, evaluation):
                return f"the episodes of {EPISODES_FILE} do not give its evaluation"
        if curve is not None:
            read_curve_file(folder / curve)
    except InvalidFileError as error:
        return str(error)
    return None


def load_finished(folder: Path, fingerprint: str) -> dict[str, Any] | None:
    """The stored result in ``folder`` if it finished with ``fingerprint``, else None.

    A ``result.json`` that is unreadable, not strict JSON, of the wrong shape or
    fingerprint, edited (its checksum), or that disagrees with the folder's other files
    (:func:`result_problem`) counts as not finished: the job reruns, never is reported
    from files that contradict each other, and never stops the whole experiment.
    """
    result = _read_json(folder / RESULT_FILE)
    if result is None or result_problem(folder, result, fingerprint) is not None:
        return None
    return result


def collect_finished(
    jobs: Sequence[Job], output_dir: str | Path
) -> tuple[list[Job], list[dict[str, Any]], list[Job]]:
    """The jobs of ``jobs`` finished in ``output_dir`` (with their records) and the others.

    For reports over jobs that this invocation did not run: a job counts only if its
    ``result.json`` has the job's current fingerprint (same config, same code).

    Returns:
        ``(finished_jobs, their_records, missing_jobs)``, each in the order of ``jobs``.
    """
    finished, records, missing = [], [], []
    for job in jobs:
        record = load_finished(job_dir(Path(output_dir), job), job_fingerprint(job))
        if record is None:
            missing.append(job)
        else:
            finished.append(job)
            records.append(record)
    return finished, records, missing


def can_resume(job: Job, folder: Path, fingerprint: str) -> bool:
    """Whether ``folder`` holds an interrupted run of ``job`` that its runner can continue."""
    started = _read_json(folder / JOB_FILE)
    return job.resumable and started is not None and started.get("fingerprint") == fingerprint


def evaluate_into(
    policy: Policy,
    job_dir: Path,
    n_episodes: int,
    env_kwargs: Mapping[str, Any] | None = None,
    env_id: str = ENV_ID,
) -> dict[str, float]:
    """Evaluate ``policy`` on the held-out protocol; write ``episodes.csv``; the summary.

    Args:
        policy: The policy.
        job_dir: Where ``episodes.csv`` goes.
        n_episodes: Held-out episodes.
        env_kwargs: ``gym.make`` keyword arguments of the evaluation env (e.g. an
            ``observation_mode``; the episodes are the same).
        env_id: The task's env id (default: ``AiboApproachBall-v0``).
    """
    evaluation = evaluate_policy(
        policy, n_episodes=n_episodes, env_kwargs=env_kwargs, env_id=env_id
    )
    write_csv_atomic(job_dir / EPISODES_FILE, evaluation.to_records(), EPISODE_FIELDS)
    return evaluation.summary()


def _base_record(job: Job, fingerprint: str) -> dict[str, Any]:
    return {"name": job.name, "group": job.group, "seed": job.seed, "fingerprint": fingerprint}


def execute(job: Job, folder: Path, fingerprint: str, resume: bool, verbose: int) -> dict[str, Any]:
    """Run one job in ``folder``; never raises.

    Returns:
        The job's result record: ``status`` ``"ok"`` with the :class:`JobOutput` fields and
        ``wall_time_s`` (also written to ``result.json``), or ``"failed"`` with ``error``
        (the traceback is in ``error.txt``).
    """
    start = time.perf_counter()
    base = _base_record(job, fingerprint)
    try:
        if not resume and folder.exists():
            shutil.rmtree(folder)
        folder.mkdir(parents=True, exist_ok=True)
        (folder / ERROR_FILE).unlink(missing_ok=True)
        started = {**base, "title": job.title, "runner": _runner_name(job.runner),
                   "config": job.config, "code": code_digest()}  # fmt: skip
        write_text_atomic(folder / JOB_FILE, json.dumps(started, indent=2, default=str) + "\n")
        with progress_file(folder / PROGRESS_FILE):  # the env steps, for the parent's bar
            output = job.runner(job.config, JobContext(folder, resume=resume, verbose=verbose))
        checked = [name for name in _checked_files(output.learning_curve)
                   if name == output.learning_curve or (folder / name).exists()]  # fmt: skip
        result = with_checksum({
            **base,
            "status": "ok",
            "evaluation": dict(output.evaluation),
            "env_steps": int(output.env_steps),
            "pretrain_env_steps": int(output.pretrain_env_steps),
            "learning_curve": output.learning_curve,
            "resumed": resume,
            "wall_time_s": round(time.perf_counter() - start, 3),
            "files": {name: file_sha256(folder / name) for name in checked},
            "provenance": provenance(job_env_ids(job.config)),
        })  # fmt: skip
        write_text_atomic(folder / RESULT_FILE, json.dumps(result, indent=2) + "\n")
        return result
    except Exception as error:  # noqa: BLE001  (a failed job must not stop the others)
        message = f"{type(error).__name__}: {error}"
        try:
            folder.mkdir(parents=True, exist_ok=True)
            write_text_atomic(folder / ERROR_FILE, traceback.format_exc())
        except OSError as unwritten:  # e.g. the folder became read-only: say so, do not raise
            message += f" (and {ERROR_FILE} could not be written: {unwritten})"
        return {
            **base,
            "status": "failed",
            "error": message,
            "wall_time_s": round(time.perf_counter() - start, 3),
        }


def _execute_task(task: tuple[Job, Path, str, bool, int]) -> dict[str, Any]:
    return execute(*task)


Task = tuple[Job, Path, str, bool, int]
"""The arguments of :func:`execute` for one job."""
