"""The local backend of the experiment harness: each job in a fresh process of this machine.

A backend is anything with :meth:`Backend.map_unordered`, so a cluster backend is one class
(:mod:`baselines.harness.ray_backend`). Each job is single-threaded and seeded only by its
own config, so results do not depend on the backend, the number of workers or the order
jobs finish in.

**Fresh processes without a fresh import.** A job process forked from a *fork server*
(:mod:`multiprocessing`'s ``forkserver`` start method) starts with the modules the
server imported once (:attr:`LocalBackend.preload`, e.g. torch and Stable-Baselines3,
about 4 CPU seconds each time otherwise) and with nothing else: the server runs no job,
so every job process starts from the same state, whichever jobs ran before and however
many workers there are. Where ``forkserver`` is missing (Windows) jobs are spawned.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import signal
import time
from collections import deque
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from multiprocessing.connection import wait as wait_connections
from typing import Any, Literal, Protocol

from aibo_common.files import write_text_atomic
from aibo_common.processes import become_worker
from baselines.harness.jobs import ERROR_FILE, Task, _base_record, _execute_task, can_resume


class Backend(Protocol):
    """Where jobs run."""

    def map_unordered(self, tasks: Sequence[Task]) -> Iterator[tuple[int, dict[str, Any]]]:
        """Run :func:`execute` on every task; yield ``(index, record)`` as each finishes."""
        ...


StartMethod = Literal["forkserver", "spawn"]
"""How job processes start: forked from a fork server that imported the preloaded
modules once, or spawned (a new interpreter that imports everything itself)."""


def default_start_method() -> StartMethod:
    """``"forkserver"`` where this platform has it, else ``"spawn"``."""
    return "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"


@dataclass(frozen=True)
class LocalBackend:
    """This machine: each job in a fresh process, ``workers`` at a time.

    A fresh process per job keeps a job from seeing what an
    earlier job left in its process, so results cannot depend on the scheduling (the
    2026-12-13 quick-preset PPO seed-1 run, made in a reused worker, could not be
    reproduced by the same code in a fresh process on 2026-12-16). The processes are
    forked from a fork server that imported :attr:`preload` and the tasks' runner modules
    once (see the module docstring), or spawned.

    Attributes:
        workers: Worker processes (>= 1).
        in_process: Run the jobs one by one in this process instead (``workers`` must be
            1): for debugging, and for agents registered at run time. Results can then
            depend on the jobs run before.
        preload: Modules the fork server imports before it forks the first job (besides
            the runners' modules); one that does not import is skipped. Only the
            start-up time depends on it, never a result.
        start_method: ``"forkserver"`` or ``"spawn"`` (default:
            :func:`default_start_method`).
    """

    workers: int = 1
    in_process: bool = False
    preload: tuple[str, ...] = ()
    start_method: StartMethod | None = None

    def __post_init__(self) -> None:
        if isinstance(self.workers, bool) or not isinstance(self.workers, int) or self.workers < 1:
            raise ValueError(f"workers must be an integer >= 1, got {self.workers!r}")
        if self.in_process and self.workers != 1:
            raise ValueError(f"in_process needs workers=1, got {self.workers}")
        if self.start_method not in (None, "forkserver", "spawn"):
            raise ValueError(
                f"start_method must be 'forkserver' or 'spawn', got {self.start_method!r}"
            )

    def _context(self, tasks: Sequence[Task]) -> Any:
        """The multiprocessing context the job processes start from."""
        method = self.start_method or default_start_method()
        context = multiprocessing.get_context(method)
        if method == "forkserver":
            runners = [task[0].runner.__module__ for task in tasks]
            modules = dict.fromkeys([__name__, *self.preload, *runners])  # ordered, unique
            # Read when the server starts (once per parent process); later calls are
            # harmless: a server that runs already keeps what it imported.
            context.set_forkserver_preload([m for m in modules if m != "__main__"])
        return context

    def map_unordered(self, tasks: Sequence[Task]) -> Iterator[tuple[int, dict[str, Any]]]:
        """Run the tasks; a worker that dies costs its own job only.

        Each job runs in its own fresh process (:func:`_job_process`). A process that
        ends without sending its record (killed by a signal, out of memory) is retried once
        (resuming, if its runner can); a second death is reported as a failed job with an
        ``error.txt`` saying how the process ended. Closing the iterator (the caller's
        Ctrl-C, an exception) stops the running processes, and the processes exit by
        themselves if this one dies (:func:`aibo_common.processes.become_worker`).
        """
        if self.in_process:
            for index, task in enumerate(tasks):
                yield index, _execute_task(task)
            return
        context = self._context(tasks)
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
                    forked = context.get_start_method() == "forkserver"
                    task = (job, folder, fingerprint, resume, verbose)
                    process = context.Process(
                        target=_job_process,
                        args=(sender, task, os.getpid(), forked),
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


def _job_process(sender: Any, task: Task, parent: int, forked: bool) -> None:
    """The body of a job's worker process: run it, send its record to the parent.

    A process forked by the fork server is the server's child, and the server exits when
    ``parent`` (the process that runs the jobs) does, so a ``forked`` job watches the
    server; a spawned one watches ``parent`` itself.

    :func:`~baselines.harness.jobs.execute` never raises; anything else that could fail
    here (e.g. a record that cannot be sent) becomes a failed record, or, if even that
    cannot be sent, a silent exit that the parent reports: a worker prints no traceback.
    """
    if forked:
        if not _alive(parent):  # the server outlived it for a moment: nothing to run for
            os._exit(1)
        _release_fork_server()
        become_worker(os.getppid())
    else:
        become_worker(parent)
    try:
        record = _execute_task(task)
    except BaseException as error:  # noqa: BLE001  (the parent reports it, not a traceback)
        job, _, fingerprint, _, _ = task
        record = {**_base_record(job, fingerprint), "status": "failed",
                  "error": f"{type(error).__name__}: {error}", "wall_time_s": None}  # fmt: skip
    try:
        sender.send(record)
        sender.close()
    except BaseException:  # noqa: BLE001  (the parent sees the closed pipe: a died worker)
        os._exit(1)


def _release_fork_server() -> None:
    """Close this forked job's copy of the fork server's life line.

    The server exits when every copy of the write end of its "alive" pipe is closed: the
    parent's, and the one multiprocessing hands each forked process (for its own forks).
    While a job kept it, the server, and so the job watching it, outlived a killed
    parent. A job that forks with ``forkserver`` itself then starts a server of its own.
    """
    from multiprocessing import forkserver

    server: Any = forkserver._forkserver  # private: where multiprocessing keeps the fd
    fd = getattr(server, "_forkserver_alive_fd", None)
    if fd is not None:
        with contextlib.suppress(OSError):
            os.close(fd)
        server._forkserver_alive_fd = None


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # alive, another user's
        return True
    return True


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
    try:
        write_text_atomic(
            folder / ERROR_FILE,
            f"{job.title}: {message}. The process ended without a Python error (a signal "
            "such as kill -9 or the out-of-memory killer), so there is no traceback; rerun "
            "the command to try again.\n",
        )
    except OSError as error:  # e.g. a read-only folder: the record still says what happened
        message += f" ({ERROR_FILE} could not be written: {error})"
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
