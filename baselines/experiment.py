"""The experiment harness: jobs, run folders, the cache rule, backends and progress.

Every experiment of the project (:mod:`baselines.compare`, ``benchmarks/learner_study.py``,
``benchmarks/episode_endings.py``) is a list of :class:`Job` run by :func:`run_jobs` and
reported by :func:`baselines.report.write_report`.

**Job model.** A job is a module-level *runner* function, a JSON-ready *config* and a
folder. ``runner(config, context)`` trains and/or evaluates, writes its files into
``context.job_dir`` and returns a :class:`JobOutput` (the final held-out evaluation,
written by :func:`evaluate_into`, the env steps used and the learning-curve file).

**Run-folder layout.** ``{output_dir}/runs/{job.name}/`` holds ``job.json`` (written
first: the config and fingerprint), the runner's files, ``episodes.csv`` (every
final-evaluation episode) and ``result.json`` (written last, atomically: its presence with
the job's fingerprint means the job finished). A failed job writes ``error.txt`` (its
traceback) instead of ``result.json``. The report files go into ``output_dir``.

**Cache rule.** A job's fingerprint (:func:`job_fingerprint`) digests its runner, its
config and the source of all the code it can run (:func:`code_digest`). Then:

- ``result.json`` with the same fingerprint: the job is finished and skipped;
- otherwise, a job whose runner can resume (``Job.resumable``) and whose ``job.json`` has
  the same fingerprint was interrupted: it is resumed in its folder;
- otherwise (never started, failed, or a changed config or code) the folder is emptied and
  the job runs from the start. ``force`` reruns everything.

**Backends.** :class:`LocalBackend` runs each job in a fresh spawned process (or, for
debugging, in this process); a backend is anything with :meth:`Backend.map_unordered`, so a cluster backend
is one class. Each job is single-threaded and seeded only by its own config, so results do
not depend on the backend, the number of workers or the order jobs finish in.
"""

from __future__ import annotations

import csv
import hashlib
import json
import multiprocessing
import os
import shutil
import signal
import sys
import time
import traceback
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, fields
from functools import cache
from importlib.util import find_spec
from multiprocessing.connection import wait as wait_connections
from pathlib import Path
from typing import Any, Protocol

from envs.evaluation import EpisodeResult, Policy, evaluate_policy
from envs.files import write_csv_atomic, write_text_atomic
from envs.locks import DirectoryLock
from envs.processes import become_worker

RUNS_DIR = "runs"
"""Sub-folder of the output folder holding one folder per job."""
JOB_FILE = "job.json"
RESULT_FILE = "result.json"
ERROR_FILE = "error.txt"
EPISODES_FILE = "episodes.csv"
INTERRUPTED = "interrupted"
"""``status`` of a job that Ctrl-C stopped (besides ``"ok"`` and ``"failed"``)."""
EPISODE_FIELDS: tuple[str, ...] = tuple(f.name for f in fields(EpisodeResult))
"""Columns of ``episodes.csv``: the fields of :class:`envs.evaluation.EpisodeResult`."""

CODE_SOURCES: tuple[tuple[str, str], ...] = (
    ("envs", "**/*.py"),
    ("fuzzy_agent", "**/*.py"),
    ("baselines", "**/*.py"),
    ("baselines", "**/*.yml"),
    ("assets", "*.xml"),
)
"""``(package, glob)`` of every file a job's result can depend on (:func:`code_digest`)."""
REPORT_ONLY: tuple[str, ...] = (
    "baselines/cli.py", "baselines/presets.yml", "baselines/report.py", "baselines/stats.py",
    "baselines/ray_backend.py", "baselines/sweep.py", "envs/ray_cluster.py",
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


def read_csv_rows(path: Path) -> list[dict[str, str]]:
    """The rows of a CSV file with a header, as dicts of strings."""
    with Path(path).open(newline="") as stream:
        return list(csv.DictReader(stream))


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
        )  # fmt: skip
        for seed in seeds
    ]


# --- fingerprints ---------------------------------------------------------------------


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


# --- running one job ------------------------------------------------------------------


def job_dir(output_dir: Path, job: Job) -> Path:
    """The folder of ``job`` in the experiment folder ``output_dir``."""
    return Path(output_dir) / RUNS_DIR / job.name


def _read_json(path: Path) -> dict[str, Any] | None:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):  # missing, binary, not JSON, absurdly nested
        return None
    return data if isinstance(data, dict) else None


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _well_formed(result: dict[str, Any]) -> bool:
    """Whether a stored ``result.json`` has the fields and types :func:`execute` writes."""
    evaluation = result.get("evaluation")
    return (
        result.get("status") == "ok"
        and isinstance(evaluation, dict)
        and all(isinstance(k, str) and _is_number(v) for k, v in evaluation.items())
        and isinstance(result.get("env_steps"), int)
        and isinstance(result.get("pretrain_env_steps", 0), int)
        and _is_number(result.get("wall_time_s"))
        and (result.get("learning_curve") is None or isinstance(result["learning_curve"], str))
    )


def load_finished(folder: Path, fingerprint: str) -> dict[str, Any] | None:
    """The stored result in ``folder`` if it finished with ``fingerprint``, else None.

    A ``result.json`` that is unreadable, not JSON or of the wrong shape counts as not
    finished (the job reruns), never as an error of the whole experiment.
    """
    result = _read_json(folder / RESULT_FILE)
    if result is None or result.get("fingerprint") != fingerprint or not _well_formed(result):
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
) -> dict[str, float]:
    """Evaluate ``policy`` on the held-out protocol; write ``episodes.csv``; the summary.

    Args:
        policy: The policy.
        job_dir: Where ``episodes.csv`` goes.
        n_episodes: Held-out episodes.
        env_kwargs: ``gym.make`` keyword arguments of the evaluation env (e.g. an
            ``observation_mode``; the episodes are the same).
    """
    evaluation = evaluate_policy(policy, n_episodes=n_episodes, env_kwargs=env_kwargs)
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
        output = job.runner(job.config, JobContext(folder, resume=resume, verbose=verbose))
        result = {
            **base,
            "status": "ok",
            "evaluation": dict(output.evaluation),
            "env_steps": int(output.env_steps),
            "pretrain_env_steps": int(output.pretrain_env_steps),
            "learning_curve": output.learning_curve,
            "resumed": resume,
            "wall_time_s": round(time.perf_counter() - start, 3),
        }
        write_text_atomic(folder / RESULT_FILE, json.dumps(result, indent=2) + "\n")
        return result
    except Exception as error:  # noqa: BLE001  (a failed job must not stop the others)
        folder.mkdir(parents=True, exist_ok=True)
        write_text_atomic(folder / ERROR_FILE, traceback.format_exc())
        return {
            **base,
            "status": "failed",
            "error": f"{type(error).__name__}: {error}",
            "wall_time_s": round(time.perf_counter() - start, 3),
        }


def _execute_task(task: tuple[Job, Path, str, bool, int]) -> dict[str, Any]:
    return execute(*task)


# --- backends -------------------------------------------------------------------------

Task = tuple[Job, Path, str, bool, int]
"""The arguments of :func:`execute` for one job."""


class Backend(Protocol):
    """Where jobs run."""

    def map_unordered(self, tasks: Sequence[Task]) -> Iterator[tuple[int, dict[str, Any]]]:
        """Run :func:`execute` on every task; yield ``(index, record)`` as each finishes."""
        ...


@dataclass(frozen=True)
class LocalBackend:
    """This machine: each job in a fresh spawned process, ``workers`` at a time.

    A fresh process per job keeps a job from seeing what an
    earlier job left in its process, so results cannot depend on the scheduling (the
    2026-12-13 quick-preset PPO seed-1 run, made in a reused worker, could not be
    reproduced by the same code in a fresh process on 2026-12-16).

    Attributes:
        workers: Worker processes (>= 1).
        in_process: Run the jobs one by one in this process instead (``workers`` must be
            1): for debugging, and for agents registered at run time. Results can then
            depend on the jobs run before.
    """

    workers: int = 1
    in_process: bool = False

    def __post_init__(self) -> None:
        if isinstance(self.workers, bool) or not isinstance(self.workers, int) or self.workers < 1:
            raise ValueError(f"workers must be an integer >= 1, got {self.workers!r}")
        if self.in_process and self.workers != 1:
            raise ValueError(f"in_process needs workers=1, got {self.workers}")

    def map_unordered(self, tasks: Sequence[Task]) -> Iterator[tuple[int, dict[str, Any]]]:
        """Run the tasks; a worker that dies costs its own job only.

        Each job runs in its own spawned process (:func:`_job_process`). A process that
        ends without sending its record (killed by a signal, out of memory) is retried once
        (resuming, if its runner can); a second death is reported as a failed job with an
        ``error.txt`` saying how the process ended. Closing the iterator (the caller's
        Ctrl-C, an exception) stops the running processes, and the processes exit by
        themselves if this one dies (:func:`envs.processes.become_worker`).
        """
        if self.in_process:
            for index, task in enumerate(tasks):
                yield index, _execute_task(task)
            return
        context = multiprocessing.get_context("spawn")
        queue = deque(range(len(tasks)))
        attempts = [0] * len(tasks)
        running: dict[Any, tuple[int, Any]] = {}
        try:
            while queue or running:
                while queue and len(running) < self.workers:
                    index = queue.popleft()
                    attempts[index] += 1
                    job, folder, fingerprint, resume, verbose = tasks[index]
                    if attempts[index] > 1:  # a retry continues what the dead worker saved
                        resume = can_resume(job, folder, fingerprint)
                    receiver: Any
                    receiver, sender = context.Pipe(duplex=False)
                    process = context.Process(
                        target=_job_process,
                        args=(sender, (job, folder, fingerprint, resume, verbose), os.getpid()),
                        name=f"job {job.name}",
                    )
                    process.start()
                    sender.close()  # our copy: the child's end closing is how death shows
                    running[receiver] = (index, process)
                for ready in wait_connections(list(running)):
                    receiver, (index, process) = ready, running.pop(ready)
                    record: dict[str, Any] | None
                    try:
                        record = receiver.recv()
                    except EOFError:
                        record = None
                    receiver.close()
                    process.join()
                    if record is None and attempts[index] < WORKER_ATTEMPTS:
                        queue.appendleft(index)
                        continue
                    if record is None:
                        record = _worker_died(tasks[index], process.exitcode, attempts[index])
                    if attempts[index] > 1:
                        record = {**record, "attempts": attempts[index]}
                    yield index, record
        finally:
            _stop(process for _, process in running.values())


WORKER_ATTEMPTS = 2
"""Runs of a job whose worker process dies before the job ends (the first, one retry)."""


def _job_process(sender: Any, task: Task, parent: int) -> None:
    """The body of a job's worker process: run it, send its record to the parent."""
    become_worker(parent)
    sender.send(_execute_task(task))
    sender.close()


def _exit_text(exitcode: int | None) -> str:
    if exitcode is not None and exitcode < 0:
        try:
            return f"was killed by {signal.Signals(-exitcode).name} (exit code {exitcode})"
        except ValueError:
            pass
    return f"exited with code {exitcode} before sending its result"


def _worker_died(task: Task, exitcode: int | None, attempts: int) -> dict[str, Any]:
    """The failed record of a job whose worker died ``attempts`` times; writes error.txt."""
    job, folder, fingerprint, _, _ = task
    message = f"worker process {_exit_text(exitcode)}, {attempts} times"
    write_text_atomic(
        folder / ERROR_FILE,
        f"{job.title}: {message}. The process ended without a Python error (a signal such "
        "as kill -9 or the out-of-memory killer), so there is no traceback; rerun the "
        "command to try again.\n",
    )
    return {**_base_record(job, fingerprint), "status": "failed",
            "error": message, "wall_time_s": None}  # fmt: skip


def _stop(processes: Iterable[Any], grace_s: float = 5.0) -> None:
    """Terminate ``processes`` (SIGTERM, then SIGKILL after ``grace_s``) and reap them."""
    processes = list(processes)
    for process in processes:
        process.terminate()
    deadline = time.monotonic() + grace_s
    for process in processes:
        process.join(max(0.0, deadline - time.monotonic()))
        if process.is_alive():
            process.kill()
            process.join()


# --- running an experiment ------------------------------------------------------------


@dataclass(frozen=True)
class RunSummary:
    """What :func:`run_jobs` did.

    Attributes:
        records: One result record per job, in the jobs' order.
        reused: Names of the jobs that were finished before (skipped).
        resumed: Names of the jobs that continued an interrupted run.
        wall_time_s: This invocation's wall time.
        interrupted: Ctrl-C stopped the run; the jobs it stopped have status
            :data:`INTERRUPTED` (their folders are kept: a rerun resumes or restarts them).
    """

    records: list[dict[str, Any]]
    reused: tuple[str, ...]
    resumed: tuple[str, ...]
    wall_time_s: float
    interrupted: bool = False

    @property
    def compute_time_s(self) -> float:
        """Sum of the jobs' own wall times (including jobs finished before)."""
        return float(sum(r.get("wall_time_s") or 0.0 for r in self.records))

    @property
    def failed(self) -> list[dict[str, Any]]:
        """The records of failed jobs (not those Ctrl-C stopped)."""
        return [r for r in self.records if r["status"] == "failed"]

    @property
    def finished(self) -> list[dict[str, Any]]:
        """The records of the jobs that ran to the end (ok or failed)."""
        return [r for r in self.records if r["status"] != INTERRUPTED]


def _outcome_text(record: dict[str, Any], folder: Path) -> str:
    if record["status"] != "ok":
        return f"FAILED ({record['error']}); see {folder / ERROR_FILE}"
    summary = record["evaluation"]
    return (
        f"success {summary['success_rate']:.1%}, commands "
        f"{summary['mean_commands_to_ball']:.1f}, return {summary['mean_return']:.2f}, "
        f"{record['env_steps']} env steps, {record['wall_time_s']:.0f} s"
    )


def run_jobs(
    jobs: Sequence[Job],
    output_dir: str | Path,
    backend: Backend | None = None,
    force: bool = False,
    verbose: int = 1,
    description: str = "jobs",
) -> RunSummary:
    """Run (or reuse, or resume) every job under ``output_dir`` by the cache rule.

    Args:
        jobs: The jobs (names unique).
        output_dir: The experiment folder.
        backend: Where to run them (default: one local process).
        force: Rerun finished jobs too.
        verbose: 0 quiet; 1 a progress bar (elapsed and remaining time) and one line per
            job; 2 also the runners' own progress lines.
        description: The progress bar's name.

    Returns:
        The records, in the jobs' order, and what was reused or resumed. On Ctrl-C
        (``KeyboardInterrupt``) the running jobs are stopped, the queued ones are not
        started, and the summary says ``interrupted`` instead of raising.

    Raises:
        ValueError: If two jobs share a name.
        envs.locks.DirectoryLockedError: If another live process runs jobs in
            ``output_dir`` (the folder is locked for the whole run).
    """
    names = [job.name for job in jobs]
    if len(set(names)) != len(names):
        raise ValueError(f"job names must be unique, got {names}")
    output = Path(output_dir)
    # Owned for the whole run: a second run on the folder would race on every job.
    with DirectoryLock(output, "results folder"):
        return _run_jobs(jobs, output, backend, force, verbose, description)


def _run_jobs(
    jobs: Sequence[Job],
    output: Path,
    backend: Backend | None,
    force: bool,
    verbose: int,
    description: str,
) -> RunSummary:
    start = time.perf_counter()
    records: dict[int, dict[str, Any]] = {}
    tasks: list[Task] = []
    indices: list[int] = []
    resumed: list[str] = []
    for index, job in enumerate(jobs):
        folder, fingerprint = job_dir(output, job), job_fingerprint(job)
        finished = None if force else load_finished(folder, fingerprint)
        if finished is not None:
            records[index] = finished
            continue
        resume = not force and can_resume(job, folder, fingerprint)
        if resume:
            resumed.append(job.name)
        tasks.append((job, folder, fingerprint, resume, max(0, verbose - 1)))
        indices.append(index)
    reused = tuple(jobs[i].name for i in sorted(records))
    # Longest jobs first: better packing on few workers.
    order = sorted(range(len(tasks)), key=lambda k: (-jobs[indices[k]].cost, indices[k]))
    tasks, indices = [tasks[k] for k in order], [indices[k] for k in order]
    progress = _Progress(jobs, records, total=len(jobs), description=description, verbose=verbose)
    for index in sorted(records):
        progress.done(index, records[index], output, note=" (finished before)")
    results = (backend or LocalBackend()).map_unordered(tasks)
    interrupted = False
    try:
        for position, record in results:
            records[indices[position]] = record
            progress.done(indices[position], record, output)
    except KeyboardInterrupt:  # Ctrl-C: keep what finished, stop the rest (resumable later)
        interrupted = True
    finally:
        close = getattr(results, "close", None)
        if close is not None:
            close()  # a generator backend stops its running workers
        progress.close()
    for index, job in enumerate(jobs):
        if index not in records:
            records[index] = {**_base_record(job, job_fingerprint(job)), "status": INTERRUPTED,
                              "error": "interrupted before it finished", "wall_time_s": None}  # fmt: skip
    return RunSummary(
        records=[records[i] for i in range(len(jobs))],
        reused=reused,
        resumed=tuple(resumed),
        wall_time_s=time.perf_counter() - start,
        interrupted=interrupted,
    )


class _Progress:
    """One overall progress bar, weighted by job cost, plus one line per finished job."""

    def __init__(
        self,
        jobs: Sequence[Job],
        records: Mapping[int, Any],
        total: int,
        description: str,
        verbose: int,
    ) -> None:
        self.jobs, self.total, self.count, self.verbose = jobs, total, 0, verbose
        self.bar: Any = None
        if verbose:
            from tqdm.auto import tqdm

            # Weighted by cost so the remaining-time estimate is not fooled by cheap jobs.
            pending = sum(j.cost for i, j in enumerate(jobs) if i not in records)
            self.bar = tqdm(
                total=round(pending, 3),
                desc=description,
                bar_format="{desc} {percentage:3.0f}%|{bar}| {elapsed} elapsed, "
                "{remaining} remaining{postfix}",
                dynamic_ncols=True,
            )

    def done(self, index: int, record: dict[str, Any], output: Path, note: str = "") -> None:
        self.count += 1
        if self.bar is None:
            return
        job = self.jobs[index]
        line = f"[{self.count}/{self.total}] {job.title}{note}: "
        self.bar.write(line + _outcome_text(record, job_dir(output, job)))
        self.bar.set_postfix_str(
            f"{self.count}/{self.total} jobs, last: {job.title}", refresh=False
        )
        if not note:
            self.bar.update(job.cost)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
