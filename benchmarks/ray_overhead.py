"""When does Ray pay off? Start-up cost, per-job overhead and presets, local vs Ray backend.

Each (backend, CPUs) runs in a fresh process of its own (a process keeps the first Ray
instance it starts), which reports:

- ``startup_s``: for Ray, ``import ray`` and starting a local instance; 0 for local;
- ``noop``: ``--jobs`` harness jobs that do nothing (a runner returning at once): the
  wall time per job is the backend's own cost of a job (a fresh process, its imports,
  scheduling and the result files);
- ``--preset NAME``: the wall time of that comparison preset (``--force``, into a
  temporary folder).

Usage (the figures of docs/ray.md)::

    python benchmarks/ray_overhead.py --jobs 20 --preset micro --cpus 1 2
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from baselines.harness.cli import parse
from baselines.harness.jobs import Job, JobContext, JobOutput
from baselines.harness.run import run_jobs


def run_noop(config: Mapping[str, Any], context: JobContext) -> JobOutput:
    """A job that does nothing: what is left of its wall time is the backend's."""
    del config, context
    return JobOutput(evaluation={"success_rate": 0.0})


@dataclass(frozen=True)
class Options:
    """Options of ``python benchmarks/ray_overhead.py``."""

    jobs: int = 20
    """No-op jobs per backend (the per-job overhead)."""
    preset: str | None = "micro"
    """Also time this comparison preset on each backend (None: skip)."""
    cpus: tuple[int, ...] = (1, 2)
    """CPU counts to measure (local worker processes, or the CPUs of the local Ray instance)."""
    backends: tuple[str, ...] = ("local", "ray")
    """Backends to measure."""
    one: str | None = None
    """Internal: measure only 'BACKEND:CPUS' in this process and print JSON."""


def measure(backend_kind: str, cpus: int, jobs: int, preset: str | None) -> dict[str, Any]:
    """The figures of one backend and CPU count, measured in this process."""
    from baselines.compare import PRESETS, run_comparison
    from baselines.harness.ray_backend import RayOptions, make_backend

    start = time.perf_counter()
    backend = make_backend(backend_kind, cpus, RayOptions())  # type: ignore[arg-type]
    figures: dict[str, Any] = {"backend": backend_kind, "cpus": cpus,
                               "startup_s": time.perf_counter() - start}  # fmt: skip
    noop = [Job(name=f"noop{i}", group="noop", label="noop", seed=i, title=f"noop {i}",
                runner=run_noop) for i in range(jobs)]  # fmt: skip
    with tempfile.TemporaryDirectory() as folder:
        run = run_jobs(noop, folder, backend, force=True, verbose=0)
        figures["noop_wall_s"] = run.wall_time_s
        figures["noop_per_job_s"] = run.wall_time_s / jobs
        if preset:
            compared = run_comparison(PRESETS[preset], Path(folder) / preset, workers=cpus,
                                      force=True, verbose=0, backend=backend)  # fmt: skip
            figures["preset"] = preset
            figures["preset_wall_s"] = compared.run.wall_time_s
            figures["preset_compute_s"] = compared.run.compute_time_s
            figures["preset_failed"] = len(compared.run.failed)
    return figures


def main(argv: list[str] | None = None) -> int:
    """Measure every (backend, CPUs) in its own process; print a Markdown table."""
    options = parse(Options, argv, "python benchmarks/ray_overhead.py", __doc__.splitlines()[0])
    if options.one:
        kind, cpu_text = options.one.split(":")
        print(json.dumps(measure(kind, int(cpu_text), options.jobs, options.preset)))
        return 0
    rows = []
    for kind in options.backends:
        for cpus in options.cpus:
            command = [sys.executable, __file__, "--one", f"{kind}:{cpus}",
                       "--jobs", str(options.jobs), "--preset", str(options.preset)]  # fmt: skip
            output = subprocess.run(command, capture_output=True, text=True, check=True).stdout
            rows.append(json.loads(output.strip().splitlines()[-1]))
            print(rows[-1], flush=True)
    preset = f" | {options.preset} preset wall (s)" if options.preset else ""
    print(f"\n| backend | CPUs | start-up (s) | no-op job (s per job){preset} |")
    print("|---|---:|---:|---:|" + ("---:|" if options.preset else ""))
    for row in rows:
        cell = f" | {row['preset_wall_s']:.0f}" if options.preset else ""
        print(f"| {row['backend']} | {row['cpus']} | {row['startup_s']:.1f} | "
              f"{row['noop_per_job_s']:.2f}{cell} |")  # fmt: skip
    return 0


if __name__ == "__main__":
    os.environ.setdefault("MPLBACKEND", "Agg")
    sys.exit(main())
