"""Tests of baselines.harness.jobs: the job model, the cache rule, failures, fingerprints."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pytest

from baselines.harness import jobs as experiment
from baselines.harness.jobs import Job, JobContext, JobOutput, code_digest, job_dir, job_fingerprint
from baselines.harness.local import LocalBackend
from baselines.harness.run import run_jobs

SUMMARY = {"episodes": 2.0, "success_rate": 0.5, "mean_commands_to_ball": 30.0,
           "std_commands_to_ball": 0.0, "mean_return": 10.0, "falls": 0.0}  # fmt: skip


def counting_runner(config: Mapping[str, Any], context: JobContext) -> JobOutput:
    """Appends one line per call to calls.txt (kept across reruns, outside the job folder)."""
    with (context.job_dir.parent.parent / "calls.txt").open("a") as stream:
        stream.write(f"{config['value']} resume={context.resume}\n")
    if config.get("fail_once") and not (context.job_dir / "partial.txt").exists():
        (context.job_dir / "partial.txt").write_text("half done")
        raise RuntimeError(f"interrupted at value {config['value']}")
    if config.get("fail"):
        raise RuntimeError(f"injected failure for value {config['value']}")
    return JobOutput(evaluation=SUMMARY, env_steps=int(config["value"]))


def make_job(value: int, **config: Any) -> Job:
    return Job(name=f"job{value}", group="g", label="G", seed=value, title=f"job {value}",
               runner=counting_runner, config={"value": value, **config}, resumable=True)  # fmt: skip


def calls(root: Path) -> list[str]:
    path = root / "calls.txt"
    return path.read_text().splitlines() if path.exists() else []


def test_finished_jobs_are_skipped_changed_config_reruns_force_reruns(tmp_path: Path) -> None:
    jobs = [make_job(1), make_job(2)]
    first = run_jobs(jobs, tmp_path, verbose=0)
    assert [r["status"] for r in first.records] == ["ok", "ok"]
    assert [r["env_steps"] for r in first.records] == [1, 2]
    assert len(calls(tmp_path)) == 2
    layout = sorted(p.name for p in job_dir(tmp_path, jobs[0]).iterdir())
    assert layout == ["job.json", "result.json"]

    again = run_jobs(jobs, tmp_path, verbose=0)
    assert again.reused == ("job1", "job2") and len(calls(tmp_path)) == 2
    assert again.compute_time_s == pytest.approx(first.compute_time_s)

    changed = [make_job(1), make_job(2, extra=True)]
    run_jobs(changed, tmp_path, verbose=0)
    assert calls(tmp_path)[2:] == ["2 resume=False"]

    run_jobs(changed, tmp_path, verbose=0, force=True)
    assert len(calls(tmp_path)) == 5


def test_changed_code_changes_the_fingerprint_and_reruns(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A change to any fuzzy_agent module (here genetic.py, in a copy) reruns the job."""
    copy = tmp_path / "pkg" / "fuzzy_agent"
    shutil.copytree(experiment._package_dir("fuzzy_agent"), copy)
    real_package_dir = experiment._package_dir
    monkeypatch.setattr(
        experiment,
        "_package_dir",
        lambda package: copy if package == "fuzzy_agent" else real_package_dir(package),
    )
    code_digest.cache_clear()
    job = make_job(1)
    out = tmp_path / "out"
    before = job_fingerprint(job)
    run_jobs([job], out, verbose=0)
    assert len(calls(out)) == 1

    with (copy / "genetic.py").open("a") as stream:
        stream.write("\n# a changed operator\n")
    code_digest.cache_clear()
    assert job_fingerprint(job) != before
    run_jobs([job], out, verbose=0)
    assert len(calls(out)) == 2

    # A report-only file does not rerun anything.
    code_digest.cache_clear()
    digest = code_digest()
    report = experiment._package_dir("baselines") / "harness" / "report.py"
    assert "baselines/harness/report.py" in experiment.REPORT_ONLY and report.is_file()
    assert digest == experiment.digest_files(
        experiment._source_files(experiment.CODE_SOURCES, experiment.REPORT_ONLY)
    )
    code_digest.cache_clear()


def test_interrupted_resumable_job_resumes_and_others_start_over(tmp_path: Path) -> None:
    resumable = make_job(1, fail_once=True)
    fresh = Job(**{**resumable.__dict__, "name": "job2", "resumable": False})
    first = run_jobs([resumable, fresh], tmp_path, verbose=0)
    assert [r["status"] for r in first.records] == ["failed", "failed"]
    assert "interrupted at value 1" in first.records[0]["error"]
    assert "RuntimeError: interrupted" in (job_dir(tmp_path, resumable) / "error.txt").read_text()

    second = run_jobs([resumable, fresh], tmp_path, verbose=0)
    assert second.resumed == ("job1",)
    # job1 continued in its folder (partial.txt kept); job2's folder was emptied, so it
    # failed again from the start.
    assert [r["status"] for r in second.records] == ["ok", "failed"]
    assert second.records[0]["resumed"] is True
    assert not (job_dir(tmp_path, resumable) / "error.txt").exists()
    assert calls(tmp_path)[2:] == ["1 resume=True", "1 resume=False"]


def test_failed_job_writes_error_and_the_others_finish(tmp_path: Path) -> None:
    jobs = [make_job(1, fail=True), make_job(2), make_job(3)]
    summary = run_jobs(jobs, tmp_path, LocalBackend(workers=2), verbose=0)
    assert [r["status"] for r in summary.records] == ["failed", "ok", "ok"]
    assert [r["name"] for r in summary.failed] == ["job1"]
    traceback_text = (job_dir(tmp_path, jobs[0]) / "error.txt").read_text()
    assert "RuntimeError: injected failure for value 1" in traceback_text
    assert not (job_dir(tmp_path, jobs[0]) / "result.json").exists()
    assert json.loads((job_dir(tmp_path, jobs[1]) / "result.json").read_text())["env_steps"] == 2


def test_bad_jobs_and_backends_are_rejected(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="unique"):
        run_jobs([make_job(1), make_job(1)], tmp_path, verbose=0)
    with pytest.raises(ValueError, match="workers must be an integer >= 1, got 0"):
        LocalBackend(workers=0)
    with pytest.raises(ValueError, match="in_process needs workers=1"):
        LocalBackend(workers=2, in_process=True)


def pid_runner(config: Mapping[str, Any], context: JobContext) -> JobOutput:
    (context.job_dir / "pid.txt").write_text(str(os.getpid()))
    return JobOutput(evaluation=SUMMARY)


def test_every_job_runs_in_a_fresh_process(tmp_path: Path) -> None:
    """No job sees what an earlier one left in its process (results independent of order)."""
    jobs = [Job(name=f"p{i}", group="g", label="G", seed=i, title=f"p {i}", runner=pid_runner)
            for i in range(4)]  # fmt: skip
    run_jobs(jobs, tmp_path, LocalBackend(workers=2), verbose=0)
    pids = {(job_dir(tmp_path, job) / "pid.txt").read_text() for job in jobs}
    assert len(pids) == 4 and str(os.getpid()) not in pids


def test_writing_a_report_imports_no_torch() -> None:
    modules = ("baselines.harness.report", "baselines.compare", "baselines.agents",
               "baselines.harness.jobs", "baselines.harness.stats", "baselines.sb3.algos",
               "baselines.sb3.hyperparams", "baselines.sb3.wrappers")  # fmt: skip
    code = (
        "import sys\n"
        + "".join(f"import {m}\n" for m in modules)
        + "print(sorted(m for m in ('torch', 'stable_baselines3', 'sb3_contrib', 'mujoco')"
        " if m in sys.modules))"
    )
    completed = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    )
    assert completed.stdout.strip() == "[]"
