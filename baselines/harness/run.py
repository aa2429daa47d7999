"""Running an experiment: every job of a list by the cache rule, with progress and Ctrl-C.

:func:`run_jobs` owns the results folder for the whole run (one lock), reuses finished
jobs, resumes interrupted ones, runs the rest on a backend (longest first) and returns a
:class:`RunSummary`; see :mod:`baselines.harness.jobs` for the job model and cache rule.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from aibo_common.locks import DirectoryLock
from aibo_common.progress import ProgressBar, read_progress
from baselines.harness.jobs import (
    ERROR_FILE,
    INTERRUPTED,
    PROGRESS_FILE,
    Job,
    Task,
    _base_record,
    can_resume,
    job_dir,
    job_fingerprint,
    load_finished,
)
from baselines.harness.local import Backend, LocalBackend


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
    commands = summary["mean_commands_to_ball"]
    return (
        f"success {summary['success_rate']:.1%}, commands "
        f"{'n/a (no successful episode)' if math.isnan(commands) else f'{commands:.1f}'}, "
        f"return {summary['mean_return']:.2f}, "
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
        verbose: 0 quiet; 1 a progress bar (elapsed and remaining time, the env steps
            done, moving within jobs: :class:`_Progress`) and one line per job; 2 also the
            runners' own progress lines.
        description: The progress bar's name.

    Returns:
        The records, in the jobs' order, and what was reused or resumed. On Ctrl-C
        (``KeyboardInterrupt``) the running jobs are stopped, the queued ones are not
        started, and the summary says ``interrupted`` instead of raising.

    Raises:
        ValueError: If two jobs share a name.
        aibo_common.locks.DirectoryLockedError: If another live process runs jobs in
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
    started = time.time()  # progress files older than this are an earlier run's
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
    progress = _Progress(jobs, records, output, description, verbose, since=started)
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


POLL_S = 0.5
"""Seconds between two reads of the running jobs' progress files."""


class _Progress:
    """One progress bar over the jobs to run, moving within jobs; one line per finished job.

    The bar's work is the jobs' estimated costs (``Job.cost``). A finished job counts
    its whole cost; a running one, the env steps its progress file reports
    (:data:`baselines.harness.jobs.PROGRESS_FILE`, read every :data:`POLL_S` seconds),
    each worth its ``Job.step_costs`` share, at most 95 % of its cost until it ends. So
    the remaining time comes from the jobs' own budgets, and the bar moves while long
    jobs run. Its note counts the env steps of this run's jobs and the finished jobs.
    """

    def __init__(
        self,
        jobs: Sequence[Job],
        records: Mapping[int, Any],
        output: Path,
        description: str,
        verbose: int,
        since: float,
    ) -> None:
        self.jobs, self.output, self.since = jobs, output, since
        self.total, self.count = len(jobs), 0
        self._unfinished = {i for i in range(len(jobs)) if i not in records}
        self._finished_cost = 0.0
        self._steps: dict[int, int] = {}
        self._work: dict[int, float] = {}
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self.bar: ProgressBar | None = None
        self._thread: threading.Thread | None = None
        if verbose:
            self.bar = ProgressBar(sum(jobs[i].cost for i in self._unfinished), description)
            self._thread = threading.Thread(target=self._poll, name="job-progress", daemon=True)
            self._thread.start()

    def _poll(self) -> None:
        while not self._stop.wait(POLL_S):
            self.refresh()

    def _read(self, index: int) -> None:
        job = self.jobs[index]
        counts = read_progress(job_dir(self.output, job) / PROGRESS_FILE, since=self.since)
        steps = sum(counts.values())
        work = sum(n * job.step_costs.get(key, 0.0) for key, n in counts.items())
        # Monotone: a resumed job's file starts again from its own first report.
        self._steps[index] = max(self._steps.get(index, 0), steps)
        self._work[index] = max(self._work.get(index, 0.0), min(work, 0.95 * job.cost))

    def refresh(self) -> None:
        """Read the unfinished jobs' progress files and update the bar."""
        with self._lock:
            for index in list(self._unfinished):
                self._read(index)
            self._show()

    def _show(self) -> None:
        if self.bar is None:
            return
        running = sum(self._work[i] for i in self._unfinished if i in self._work)
        self.bar.set(self._finished_cost + running)
        steps = sum(self._steps.values())
        self.bar.set_note(f"{steps:,} env steps, {self.count}/{self.total} jobs done")

    def done(self, index: int, record: dict[str, Any], output: Path, note: str = "") -> None:
        with self._lock:
            self.count += 1
            job = self.jobs[index]
            if index in self._unfinished:
                self._read(index)  # its last counts
                self._unfinished.discard(index)
                self._finished_cost += job.cost
            if self.bar is None:
                return
            line = f"[{self.count}/{self.total}] {job.title}{note}: "
            self.bar.write(line + _outcome_text(record, job_dir(output, job)))
            self._show()

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
        if self.bar is not None:
            with self._lock:
                self._show()
                if not self._unfinished:  # all done (or nothing to do): a full bar
                    self.bar.set(self.bar.total)
            self.bar.close()
