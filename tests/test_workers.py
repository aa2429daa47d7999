"""Worker processes with real signals: a killed worker, a killed parent, Ctrl-C (Linux /proc)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pytest

from baselines.harness.jobs import Job, JobContext, JobOutput, job_dir
from baselines.harness.local import LocalBackend
from baselines.harness.run import run_jobs

REPO = Path(__file__).resolve().parents[1]
SUMMARY = {"episodes": 2.0, "success_rate": 0.5, "mean_commands_to_ball": 30.0,
           "std_commands_to_ball": 0.0, "mean_return": 10.0, "falls": 0.0}  # fmt: skip
needs_proc = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")


def dying_runner(config: Mapping[str, Any], context: JobContext) -> JobOutput:
    """Kills its own process (kill -9) on its first ``deaths`` attempts."""
    marker = context.job_dir.parent.parent / f"{config['name']}.attempts"
    attempt = int(marker.read_text()) if marker.exists() else 0
    marker.write_text(str(attempt + 1))
    if attempt < config["deaths"]:
        os.kill(os.getpid(), signal.SIGKILL)
    return JobOutput(evaluation=SUMMARY, env_steps=attempt + 1)


def test_a_killed_worker_costs_only_its_job_retried_once(tmp_path: Path) -> None:
    deaths = {"a": 0, "b": 1, "c": 2, "d": 0}
    jobs = [Job(name=n, group=n, label=n, seed=0, title=f"job {n}", runner=dying_runner,
                config={"name": n, "deaths": k}) for n, k in deaths.items()]  # fmt: skip
    summary = run_jobs(jobs, tmp_path, LocalBackend(workers=2), verbose=0)
    assert [r["status"] for r in summary.records] == ["ok", "ok", "failed", "ok"]
    assert summary.records[1]["env_steps"] == 2 and summary.records[1]["attempts"] == 2
    assert (tmp_path / "c.attempts").read_text() == "2"  # retried once, not more
    error = (job_dir(tmp_path, jobs[2]) / "error.txt").read_text()
    assert "worker process was killed by SIGKILL (exit code -9), 2 times" in error
    assert summary.records[2]["error"].startswith("worker process was killed by SIGKILL")


# --- the parent dies: its workers follow ----------------------------------------------


def _stat(pid: int) -> tuple[int, str] | None:
    """(parent pid, state) of ``pid`` from /proc, None if it is gone."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return None
    return int(fields[1]), fields[0]


def children(pid: int) -> list[int]:
    """Live (non-zombie) direct children of ``pid``."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            stat = _stat(int(entry.name))
            if stat is not None and stat[0] == pid and stat[1] != "Z":
                found.append(int(entry.name))
    return found


def helper(pid: int) -> bool:
    """multiprocessing's resource tracker or fork server (not a worker)."""
    try:
        cmdline = Path(f"/proc/{pid}/cmdline").read_text()
    except OSError:
        return True
    return "resource_tracker" in cmdline or "forkserver" in cmdline


def workers_of(pid: int) -> list[int]:
    """The worker processes of ``pid``: its children and the fork server's, but the helpers."""
    found = []
    for child in children(pid):
        if helper(child):
            # The fork server's children are the job processes: forks of it, they keep
            # its command line.
            found += children(child)
        else:
            found.append(child)
    return found


def alive(pid: int) -> bool:
    stat = _stat(pid)
    return stat is not None and stat[1] != "Z"


def wait_for(condition: Any, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.2)


def kill_parent_and_check_workers_exit(command: list[str], n_workers: int) -> None:
    parent = subprocess.Popen(command, cwd=REPO, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)  # fmt: skip
    try:
        # Workers: the spawned or forked processes but multiprocessing's helpers.
        def workers() -> list[int]:
            return workers_of(parent.pid)

        wait_for(lambda: len(workers()) >= n_workers, 120, f"{n_workers} workers")
        time.sleep(1.0)  # let them get into their work
        started = workers()
        parent.send_signal(signal.SIGKILL)
        parent.wait()
        wait_for(lambda: not any(alive(p) for p in started), 5, f"workers {started} to exit")
    finally:
        parent.kill()
        parent.wait()


@needs_proc
@pytest.mark.slow
def test_compare_workers_exit_when_the_parent_is_killed(tmp_path: Path) -> None:
    kill_parent_and_check_workers_exit(
        [sys.executable, "-m", "baselines.compare", "--preset", "micro", "--agents",
         "fuzzy_ahc_paper", "fuzzy_ga_speed", "--output-dir", str(tmp_path), "--workers", "2"],
        2,
    )  # fmt: skip


@needs_proc
def test_fuzzy_train_workers_exit_when_the_parent_is_killed(tmp_path: Path) -> None:
    kill_parent_and_check_workers_exit(
        [sys.executable, "-m", "fuzzy_agent", "train", "--run-dir", str(tmp_path / "run"),
         "--workers", "2", "--population", "6", "--generations", "50", "--no-progress",
         "--budget-steps", "None"],
        2,
    )  # fmt: skip


# --- Ctrl-C on the main process -------------------------------------------------------


def start(command: list[str]) -> subprocess.Popen[str]:
    return subprocess.Popen(command, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"})  # fmt: skip


def interrupt(process: subprocess.Popen[str], ready: Any) -> tuple[list[int], str]:
    """After ``ready()``, Ctrl-C ``process``; its workers then and its stderr."""
    try:
        ready()
        workers = children(process.pid) + workers_of(process.pid)
        assert workers
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=30)
    finally:
        process.kill()
        process.wait()
    return workers, err


@needs_proc
@pytest.mark.slow
def test_ctrl_c_on_compare_keeps_finished_jobs_reports_them_and_exits_130(tmp_path: Path) -> None:
    command = [sys.executable, "-m", "baselines.compare", "--preset", "micro", "--agents",
               "random", "fuzzy_ga_twin", "--output-dir", str(tmp_path), "--workers", "2"]  # fmt: skip
    compare = start(command)

    def random_finished() -> None:
        assert compare.stdout is not None
        # The fixed agent finishes first; the fuzzy one (twin, then MuJoCo) runs on.
        for line in compare.stdout:
            if "random seed 0" in line:
                return

    workers, err = interrupt(compare, random_finished)
    assert compare.returncode == 130, err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err
    assert "1 of 2 jobs finished" in err and "run the same command again" in err
    runs = (tmp_path / "runs.csv").read_text()
    assert "random" in runs and "fuzzy_ga_twin" not in runs
    assert "fuzzy" in (tmp_path / "summary.md").read_text()  # named as left out
    wait_for(lambda: not any(alive(p) for p in workers), 5, "the workers to exit")
    assert not (tmp_path / ".lock").exists()


@needs_proc
@pytest.mark.slow
def test_ctrl_c_on_fuzzy_train_stops_its_workers_and_says_how_to_resume(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    common = ["--run-dir", str(run_dir), "--workers", "2", "--population", "4", "--trials",
              "1", "--no-progress", "--budget-steps", "None"]  # fmt: skip
    train = start([sys.executable, "-m", "fuzzy_agent", "train", "--generations", "50", *common])
    workers, err = interrupt(
        train,
        lambda: wait_for(lambda: (run_dir / "checkpoint.json").exists(), 120, "a generation"),
    )
    assert train.returncode == 130, err
    assert "Traceback" not in err and "to continue: python -m fuzzy_agent train" in err
    assert err.rstrip().endswith("--resume")
    wait_for(lambda: not any(alive(p) for p in workers), 5, "the workers to exit")
    assert not (run_dir / ".lock").exists()
    done = int(json.loads((run_dir / "checkpoint.json").read_text())["generation"])
    resumed = subprocess.run(
        [sys.executable, "-m", "fuzzy_agent", "train", "--generations", str(done + 1), *common,
         "--resume"], cwd=REPO, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert resumed.returncode == 0, resumed.stderr
    assert f"{done + 1} generations" in resumed.stdout
