"""Ray Tune with ASHA as a harness backend: each job one trial, stopped on its learning curve.

Each job runs in a fresh process of its own (as on the local backend), which its trial
watches: the trial reports each new learning-curve point (``env_steps``, the metric), and
ASHA (:class:`ray.tune.schedulers.ASHAScheduler`, ``time_attr="env_steps"``) stops the
trials whose curve falls behind at its rungs. A stopped job has its curve but no final
evaluation. :mod:`baselines.sweep` runs sweeps with it (``--backend ray``).
"""

from __future__ import annotations

import json
import math
import os
import pickle
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from aibo_common.files import write_text_atomic
from aibo_common.ray_cluster import require_ray
from baselines.harness.contract import read_curve
from baselines.harness.jobs import (
    Job,
    can_resume,
    execute,
    job_dir,
    job_fingerprint,
    load_finished,
)
from baselines.harness.ray_backend import RayBackend

CURVE_POLL_S = 1.0
"""Seconds between a Tune trial's looks at its job's learning-curve file."""


@dataclass(frozen=True)
class AshaSettings:
    """ASHA's early stopping on the held-out learning curve (Ray backend only).

    Attributes:
        grace_period: Env steps every trial runs before it can be stopped.
        reduction_factor: A rung keeps the best ``1 / reduction_factor`` of the trials.
    """

    grace_period: int = 1
    reduction_factor: float = 2.0


def job_process(task_file: str, parent: int) -> None:
    """Entry of a trial's job process: run the pickled task, write its record beside it.

    The process exits when its parent (the Tune trial) is gone, so a trial that ASHA
    stops ends its job too.
    """
    threading.Thread(target=_exit_with_parent, args=(parent,), daemon=True).start()
    path = Path(task_file)
    record = execute(*pickle.loads(path.read_bytes()))
    write_text_atomic(path.with_suffix(".json"), json.dumps(record))


def _exit_with_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(CURVE_POLL_S)
    os._exit(1)


def _start_job(job: Job, folder: Path, fingerprint: str, scratch: Path) -> subprocess.Popen[bytes]:
    task_file = scratch / "task.pickle"
    resume = can_resume(job, folder, fingerprint)
    task_file.write_bytes(pickle.dumps((job, folder, fingerprint, resume, 0)))
    code = f"from baselines.harness.tune import job_process; job_process({str(task_file)!r}, {os.getpid()})"
    return subprocess.Popen([sys.executable, "-c", code])


def tune_trial(params: Mapping[str, Any], jobs: Mapping[str, Job], output_dir: str) -> None:
    """Ray Tune trainable of one job: run it, report each new learning-curve point.

    The job runs in a fresh process of its own (as on the local backend), which this
    trial watches: it reports ``{"env_steps", metric}`` for each new row of the job's
    learning curve (ASHA's input). A job finished before (the cache rule) reports its
    stored curve. ``params["job"]`` names the job; ``params["metric"]`` is the column.

    Raises:
        RuntimeError: If the job failed (Tune records the trial as errored).
    """
    from ray import tune

    job, metric = jobs[params["job"]], params["metric"]
    folder, fingerprint = job_dir(Path(output_dir), job), job_fingerprint(job)
    with tempfile.TemporaryDirectory() as scratch:
        child = None
        if load_finished(folder, fingerprint) is None:
            child = _start_job(job, folder, fingerprint, Path(scratch))
        reported = 0
        while True:
            running = child is not None and child.poll() is None
            rows = read_curve(folder)
            if running:
                # The last point (at the budget, ASHA's max_t) ends the trial: not before
                # the job has finished (its final evaluation).
                rows = [row for row in rows if int(row["env_steps"]) < job.config["budget"]]
            for row in rows[reported:]:
                value = float(row[metric]) if row[metric] not in ("", "nan") else math.nan
                tune.report({"env_steps": int(row["env_steps"]), metric: value})
            reported = len(rows)
            if not running:
                break
            time.sleep(CURVE_POLL_S)
        output = Path(scratch) / "task.json"
        if child is not None:
            record = json.loads(output.read_text()) if output.exists() else None
            if record is None or record["status"] != "ok":
                error = record["error"] if record else f"exit status {child.returncode}"
                raise RuntimeError(f"job {job.name} failed: {error}")


def run_tune(
    jobs: Sequence[Job],
    output_dir: Path,
    backend: RayBackend,
    *,
    name: str,
    metric: str,
    mode: Literal["max", "min"],
    budget: int,
    asha: AshaSettings,
) -> None:
    """Run ``jobs`` as Ray Tune trials with ASHA on the learning curve (results on disk).

    Args:
        jobs: The jobs, one trial each.
        output_dir: The experiment folder (Tune's own files go to ``tune/`` in it).
        backend: The Ray backend (its cluster, CPUs per job and retries).
        name: The experiment's name in Tune.
        metric: The learning-curve column ASHA compares.
        mode: Whether a larger (``"max"``) or smaller (``"min"``) metric is better.
        budget: Env steps of a whole trial (ASHA's ``max_t``).
        asha: ASHA's grace period and reduction factor.
    """
    require_ray(tune=True)
    backend.start()
    from ray import tune
    from ray.tune.schedulers import ASHAScheduler

    scheduler = ASHAScheduler(
        time_attr="env_steps",
        max_t=budget,
        grace_period=asha.grace_period,
        reduction_factor=asha.reduction_factor,
    )
    trainable = tune.with_resources(
        tune.with_parameters(
            tune_trial, jobs={job.name: job for job in jobs}, output_dir=str(output_dir.resolve())
        ),
        {"cpu": backend.cpus_per_job},
    )
    tuner = tune.Tuner(
        trainable,
        param_space={"job": tune.grid_search([job.name for job in jobs]), "metric": metric},
        tune_config=tune.TuneConfig(
            metric=metric, mode=mode, scheduler=scheduler, reuse_actors=False
        ),
        run_config=tune.RunConfig(
            name=name,
            storage_path=str((output_dir / "tune").resolve()),
            failure_config=tune.FailureConfig(max_failures=backend.max_retries),
            verbose=0,
        ),
    )
    tuner.fit()
