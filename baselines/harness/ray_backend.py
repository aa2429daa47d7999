"""The Ray backend of the experiment harness: each job a Ray task, on one machine or a cluster.

:class:`RayBackend` is a :class:`baselines.harness.local.Backend`: :func:`baselines.harness.run.run_jobs`
keeps the output folder, the cache rule, the failure records and the report; only where
:func:`baselines.harness.jobs.execute` runs changes. Each job is a Ray task that reserves
``cpus_per_job`` CPUs and runs in a fresh worker process (``max_calls=1``, as
:class:`~baselines.harness.local.LocalBackend` uses a fresh process per job), so the results
equal the local backend's for the same seeds. A task whose worker process dies (killed,
out of memory, a lost node) is rerun up to ``max_retries`` times, then reported as failed;
the other jobs go on.

Every CLI that takes ``--backend`` (``baselines.compare``, ``baselines.sweep``,
``benchmarks/learner_study.py``) builds its backend with :func:`make_backend` from
:class:`RayOptions`. Ray is an optional extra (``pip install -e ".[ray]"``); see docs/ray.md.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from aibo_common.ray_cluster import connect
from baselines.harness.jobs import Task, _base_record, _execute_task
from baselines.harness.local import Backend, LocalBackend

WAIT_S = 1.0
"""Seconds of one ``ray.wait`` for finished jobs (signals are handled between waits)."""
BackendKind = Literal["local", "ray"]
"""The ``--backend`` choices: this machine's processes or Ray."""


@dataclass(frozen=True)
class RayOptions:
    """Options of the Ray backend on the command lines (used with ``--backend ray``)."""

    ray_address: str | None = None
    """Ray cluster to join: 'auto' (started here by `ray start --head`), 'HOST:PORT' or 'ray://HOST:PORT'; default: start a local instance with --workers CPUs."""
    ray_cpus_per_job: float = 1.0
    """CPUs Ray reserves for each job (> 0)."""
    ray_max_retries: int = 2
    """Reruns of a job whose worker process dies, before it is reported as failed (>= 0)."""
    ray_working_dir: Path | None = None
    """Ship this folder (a checkout of the project) to the cluster's workers as Ray's runtime_env working_dir, instead of installing the package on every node."""


@dataclass(frozen=True)
class RayBackend:
    """Jobs as Ray tasks, each in a fresh worker process.

    Ray is started (or joined) on first use, or by :meth:`start`; a process keeps the
    first instance it starts or joins. The output folder must be one path that every
    node can write (the local disk on one machine; a shared file system on a cluster).

    Attributes:
        address: The cluster to join (:func:`aibo_common.ray_cluster.connect`); None starts a
            local instance.
        num_cpus: CPUs of a local instance (None: all of this machine's).
        cpus_per_job: CPUs reserved by each job's task.
        max_retries: Reruns of a task whose worker dies.
        runtime_env: Ray ``runtime_env`` of the driver (e.g. ``{"working_dir": "."}`` to
            ship this checkout to a cluster's workers); None for an installed package.
    """

    address: str | None = None
    num_cpus: int | None = None
    cpus_per_job: float = 1.0
    max_retries: int = 2
    runtime_env: Mapping[str, Any] | None = None

    def __post_init__(self) -> None:
        if isinstance(self.cpus_per_job, bool) or not self.cpus_per_job > 0:
            raise ValueError(f"cpus_per_job must be > 0, got {self.cpus_per_job!r}")
        if (
            isinstance(self.max_retries, bool)
            or not isinstance(self.max_retries, int)
            or self.max_retries < 0
        ):
            raise ValueError(f"max_retries must be an integer >= 0, got {self.max_retries!r}")

    def start(self) -> Any:
        """Start or join Ray now (fail fast on a wrong address); return the ``ray`` module.

        Raises:
            aibo_common.ray_cluster.RayNotInstalledError: Without the ``ray`` extra.
            ConnectionError: If no cluster answers at ``address``.
        """
        runtime_env = dict(self.runtime_env) if self.runtime_env is not None else None
        return connect(self.address, self.num_cpus, runtime_env)

    def map_unordered(self, tasks: Sequence[Task]) -> Iterator[tuple[int, dict[str, Any]]]:
        """Run the tasks on Ray; yield ``(index, record)`` as each finishes.

        Leaving the iteration early (an error, Ctrl-C) cancels the jobs not yet finished.
        """
        if not tasks:
            return
        ray = self.start()
        remote = ray.remote(
            num_cpus=self.cpus_per_job,
            max_calls=1,  # a fresh worker process per job, as LocalBackend
            max_retries=self.max_retries,
            retry_exceptions=False,  # execute() records a job's own errors; only deaths retry
        )(_execute_task)
        # Absolute folders: a worker's working directory need not be this one.
        refs = {
            remote.remote((job, folder.resolve(), *rest)): index
            for index, (job, folder, *rest) in enumerate(tasks)
        }
        pending = list(refs)
        try:
            while pending:
                # A timeout, so that Ctrl-C is handled between waits.
                done, pending = ray.wait(pending, num_returns=1, timeout=WAIT_S)
                for ref in done:
                    yield refs[ref], self._record(ray, ref, tasks[refs[ref]])
        finally:
            for ref in pending:
                ray.cancel(ref, force=True)

    def _record(self, ray: Any, ref: Any, task: Task) -> dict[str, Any]:
        try:
            record: dict[str, Any] = ray.get(ref)
            return record
        except ray.exceptions.RayError as error:  # the worker died max_retries + 1 times
            job, _, fingerprint, _, _ = task
            return {
                **_base_record(job, fingerprint),
                "status": "failed",
                "error": f"Ray task failed after {self.max_retries} retries: "
                f"{type(error).__name__}: {str(error).splitlines()[0] if str(error) else ''}",
                "wall_time_s": float("nan"),
            }


WORKING_DIR_EXCLUDES: tuple[str, ...] = (
    ".git", ".venv", "results", "runs", "build", "**/__pycache__",
)  # fmt: skip
"""What :func:`working_dir_env` leaves out of the shipped folder (results, environments)."""


def working_dir_env(folder: Path) -> dict[str, Any]:
    """Ray's ``runtime_env`` shipping ``folder`` (the project's code) to every worker.

    Raises:
        FileNotFoundError: If ``folder`` is not a directory.
    """
    if not Path(folder).is_dir():
        raise FileNotFoundError(f"--ray-working-dir must be a folder, got {folder}")
    return {"working_dir": str(Path(folder).resolve()), "excludes": list(WORKING_DIR_EXCLUDES)}


def make_backend(
    kind: BackendKind,
    workers: int,
    options: RayOptions | None = None,
    preload: tuple[str, ...] = (),
) -> Backend:
    """The backend a CLI asked for, started (so a wrong Ray address fails here, at once).

    Args:
        kind: ``"local"`` or ``"ray"``.
        workers: Local worker processes; for Ray without an address, the CPUs of the
            local instance.
        options: The Ray options (default: :class:`RayOptions`).
        preload: Modules the local backend's fork server imports once
            (:attr:`~baselines.harness.local.LocalBackend.preload`).

    Raises:
        ValueError: For an unknown kind or bad options.
        aibo_common.ray_cluster.RayNotInstalledError: For ``"ray"`` without the extra.
        ConnectionError: If no Ray cluster answers at the address.
        FileNotFoundError: If ``options.ray_working_dir`` is not a folder.
    """
    if kind == "local":
        return LocalBackend(workers, preload=preload)
    if kind != "ray":
        raise ValueError(f"backend must be 'local' or 'ray', got {kind!r}")
    options = options or RayOptions()
    backend = RayBackend(
        address=options.ray_address,
        num_cpus=None if options.ray_address else workers,
        cpus_per_job=options.ray_cpus_per_job,
        max_retries=options.ray_max_retries,
        runtime_env=working_dir_env(options.ray_working_dir) if options.ray_working_dir else None,
    )
    backend.start()
    return backend
