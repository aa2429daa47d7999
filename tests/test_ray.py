"""The Ray backend against a real local Ray instance (2 CPUs, started once for the module).

Same results as the local backend (comparison jobs, sweeps, the learner's population), a
killed worker retried, and the errors for a wrong address or a missing Ray.
"""

from __future__ import annotations

import csv
import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from aibo_common.ray_cluster import PROBE_TIMEOUT_S, RAY_EXTRA, connect
from baselines import compare, sweep
from baselines.compare import PRESETS, make_jobs, run_comparison
from baselines.harness.jobs import JobContext
from baselines.harness.local import LocalBackend
from baselines.harness.ray_backend import RayBackend
from baselines.harness.run import run_jobs
from baselines.harness.tune import AshaSettings
from baselines.sweep import SweepSpec, run_sweep
from fuzzy_agent import cli as fuzzy_cli

# A Ray cluster starts per session (about a minute): the whole module is the slow tier.
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
AGENTS = ("random", "ppo", "fuzzy_ga_speed")  # a fixed controller, SB3, the resumable learner


@pytest.fixture(scope="module")
def ray_address() -> Iterator[str]:
    ray = connect(num_cpus=2)
    yield ray.get_runtime_context().gcs_address
    ray.shutdown()


@pytest.fixture(scope="module")
def local_micro(tmp_path_factory: pytest.TempPathFactory) -> Path:
    output = tmp_path_factory.mktemp("local")
    run_comparison(PRESETS["micro"], output, agents=AGENTS, backend=LocalBackend(2), verbose=0)
    return output


def closed_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])  # nothing listens once closed


def curve_without_times(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as stream:
        return [
            {k: v for k, v in row.items() if k != "wall_time_s"} for row in csv.DictReader(stream)
        ]


def assert_same_runs(one: Path, two: Path, names: list[str]) -> None:
    for name in names:
        a, b = one / "runs" / name, two / "runs" / name
        assert (a / "episodes.csv").read_bytes() == (b / "episodes.csv").read_bytes(), name
        if (a / "learning_curve.csv").exists():
            assert curve_without_times(a / "learning_curve.csv") == curve_without_times(
                b / "learning_curve.csv"
            )


def test_micro_on_ray_equals_the_local_backend(
    ray_address: str, local_micro: Path, tmp_path: Path
) -> None:
    del ray_address
    result = run_comparison(
        PRESETS["micro"], tmp_path, agents=AGENTS, backend=RayBackend(), verbose=0
    )
    assert [r["status"] for r in result.run.records] == ["ok"] * len(AGENTS)
    assert_same_runs(local_micro, tmp_path, [job.name for job in result.jobs])
    assert (local_micro / "episodes.csv").read_bytes() == (tmp_path / "episodes.csv").read_bytes()
    again = run_comparison(
        PRESETS["micro"], tmp_path, agents=AGENTS, backend=RayBackend(), verbose=0
    )
    assert set(again.run.reused) == {job.name for job in result.jobs}  # the cache rule holds


def _executing_worker() -> int | None:
    """The pid of a Ray worker process running a harness job (its title names the task)."""
    for entry in Path("/proc").iterdir():
        try:
            if entry.name.isdigit() and (entry / "cmdline").read_bytes().startswith(
                b"ray::_execute_task"
            ):
                return int(entry.name)
        except OSError:
            continue
    return None


def _run_and_kill(
    jobs: list[Any], output: Path, retries: int, after: Path | None = None
) -> tuple[list[dict[str, Any]], int]:
    """Run ``jobs`` on Ray and kill -9 the worker of a running job (once ``after`` exists)."""
    summary: list[Any] = []
    runner = threading.Thread(
        target=lambda: summary.append(
            run_jobs(jobs, output, RayBackend(max_retries=retries), verbose=0)
        )
    )
    runner.start()
    deadline = time.monotonic() + 60
    while after is not None and not after.exists() and time.monotonic() < deadline:
        time.sleep(0.05)  # the other job is done: the one worker still executing is PPO's
    while (pid := _executing_worker()) is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert pid is not None, "no Ray worker ran the job"
    time.sleep(1.0)  # inside the job, past the worker's start
    os.kill(pid, signal.SIGKILL)
    runner.join(timeout=180)
    return summary[0].records, pid


def test_a_killed_worker_is_retried_and_the_result_is_unchanged(
    ray_address: str, local_micro: Path, tmp_path: Path
) -> None:
    del ray_address
    ppo = [job for job in make_jobs(PRESETS["micro"]) if job.group == "ppo"]
    records, pid = _run_and_kill(ppo, tmp_path, retries=1)
    assert records[0]["status"] == "ok", records[0]
    assert not Path(f"/proc/{pid}").exists()  # the job outlived the process it started in
    assert_same_runs(local_micro, tmp_path, [ppo[0].name])


def test_a_worker_killed_past_its_retries_fails_its_job_only(
    ray_address: str, tmp_path: Path
) -> None:
    del ray_address
    jobs = [job for job in make_jobs(PRESETS["micro"]) if job.group in ("ppo", "handcrafted")]
    handcrafted = next(job for job in jobs if job.group == "handcrafted")
    done = tmp_path / "runs" / handcrafted.name / "result.json"
    records, _ = _run_and_kill(jobs, tmp_path, retries=0, after=done)
    by_group = {job.group: record for job, record in zip(jobs, records, strict=True)}
    assert by_group["handcrafted"]["status"] == "ok"
    assert by_group["ppo"]["status"] == "failed"
    assert "Ray task failed after 0 retries" in by_group["ppo"]["error"]


def test_a_sweep_ranks_the_same_on_both_backends(ray_address: str, tmp_path: Path) -> None:
    del ray_address
    spec = SweepSpec(
        name="tiny", agents=("ppo",), budget=512, eval_freq=256, eval_episodes=2,
        final_eval_episodes=3, params={"ppo": {"learning_rate": [1e-4, 3e-3]}},
        asha=AshaSettings(grace_period=256),
    )  # fmt: skip
    local = run_sweep(spec, tmp_path / "local", LocalBackend(2), verbose=0)
    on_ray = run_sweep(spec, tmp_path / "ray", RayBackend(), verbose=0)
    assert [r.status for r in local.ranking] == ["finished", "finished"]
    assert [(r.config, r.metric, r.status) for r in on_ray.ranking] == [
        (r.config, r.metric, r.status) for r in local.ranking
    ]
    # the two configurations really differ, and the better one is first
    assert local.ranking[0].metric > local.ranking[1].metric
    assert_same_runs(tmp_path / "local", tmp_path / "ray", [job.name for job in local.jobs])
    ranked = (tmp_path / "ray" / "ranking.csv").read_text().splitlines()
    assert ranked[1].startswith(f"1,{local.ranking[0].config},ppo,")


def test_fuzzy_train_on_ray_equals_one_worker_bit_for_bit(ray_address: str, tmp_path: Path) -> None:
    del ray_address
    tiny = ["train", "--generations", "2", "--population", "4", "--trials", "1", "--init",
            "handcrafted", "--seed", "5", "--no-progress", "--budget-steps", "None"]  # fmt: skip
    assert fuzzy_cli.main([*tiny, "--run-dir", str(tmp_path / "w1")]) == 0
    ray_run = [*tiny, "--run-dir", str(tmp_path / "ray"), "--backend", "ray", "--workers", "2"]
    assert fuzzy_cli.main(ray_run) == 0
    for name in ("actor.json", "critic.json", "initial_actor.json"):
        assert (tmp_path / "w1" / name).read_bytes() == (tmp_path / "ray" / name).read_bytes()

    def core(run: str) -> dict[str, Any]:
        data = json.loads((tmp_path / run / "checkpoint.json").read_text())
        data.pop("wall_time")
        data.pop("checksum")  # it covers the wall time and workers (checked on reading)
        data["config"].pop("workers")
        data["rows"] = [{k: v for k, v in r.items() if k != "wall_time"} for r in data["rows"]]
        return data

    assert core("w1") == core("ray")


def test_an_unreachable_address_fails_fast_with_the_address(
    ray_address: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    del ray_address
    address = f"127.0.0.1:{closed_port()}"
    start = time.monotonic()
    with pytest.raises(SystemExit) as exit_info:
        compare.main(["--preset", "micro", "--agents", "random", "--output-dir",
                      str(tmp_path / "c"), "--backend", "ray", "--ray-address", address])  # fmt: skip
    assert exit_info.value.code == 2
    assert f"no Ray cluster reachable at '{address}'" in capsys.readouterr().err
    assert not (tmp_path / "c").exists()
    fuzzy = [
        "train",
        "--run-dir",
        str(tmp_path / "f"),
        "--backend",
        "ray",
        "--ray-address",
        address,
    ]
    assert fuzzy_cli.main(fuzzy) == 2
    assert address in capsys.readouterr().err
    assert not (tmp_path / "f").exists()
    assert time.monotonic() - start < 2 * PROBE_TIMEOUT_S + 5  # not Ray's minute of retries


def test_without_ray_the_error_names_the_extra(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` now fails as if not installed
    with pytest.raises(SystemExit) as exit_info:
        compare.main(["--preset", "micro", "--output-dir", str(tmp_path), "--backend", "ray"])
    assert exit_info.value.code == 2
    assert RAY_EXTRA in capsys.readouterr().err
    sweep_file = tmp_path / "s.yml"
    sweep_file.write_text("agents: [ppo]\nparams: {ppo: {learning_rate: [0.001]}}\n")
    with pytest.raises(SystemExit):
        sweep.main([str(sweep_file), "--backend", "ray"])
    assert RAY_EXTRA in capsys.readouterr().err


def test_bad_sweep_files_are_refused_with_the_bad_value(tmp_path: Path) -> None:
    cases = {
        "agents: [handcrafted]\n": "fixed controller",
        "agents: [ppo]\nmetric: speed\n": "metric must be one of",
        "agents: [ppo]\nparams: {ppo: {learning_rate: 0.001}}\n": "non-empty list",
        "agents: [ppo]\nsearch: random\nparams: {ppo: {n_steps: {normal: [1, 2]}}}\n": "normal",
        "agents: [ppo]\nbudgets: 5\n": "unknown keys ['budgets']",
        "agents: [ppo]\nparams: {dqn: {learning_rate: [1]}}\n": "not in agents",
        "agents: [ppo]\nparams: {ppo: {seed: [1, 2]}}\n": "params.ppo.seed: set by the sweep",
    }
    for text, message in cases.items():
        path = tmp_path / "bad.yml"
        path.write_text(text)
        with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("]", r"\]")):
            sweep.load_sweep(path)


def test_random_search_draws_the_same_configurations_from_its_seed() -> None:
    space = {"fuzzy_ga_speed": {"population": {"randint": [4, 13]},
                                "p_m": {"uniform": [0.05, 0.5]},
                                "sigma_fraction": {"loguniform": [0.03, 0.3]}}}  # fmt: skip
    spec = SweepSpec(name="r", agents=("fuzzy_ga_speed",), search="random", samples=5, params=space)
    drawn = sweep.configurations(spec)
    assert drawn == sweep.configurations(spec) and len(drawn) == 5
    assert all(4 <= p["population"] < 13 and 0.03 <= p["sigma_fraction"] <= 0.3 for _, p in drawn)
    assert len({p["p_m"] for _, p in drawn}) == 5


def test_the_example_runs_on_the_test_cluster(ray_address: str, tmp_path: Path) -> None:
    result = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "ray_cluster.py"), "--ray-address", ray_address,
         "--output-dir", str(tmp_path), "--agents", "handcrafted"],  # fmt: skip
        capture_output=True, text=True, timeout=300, cwd=ROOT,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )  # fmt: skip
    assert result.returncode == 0, result.stderr[-3000:]
    assert "handcrafted seed 0, fixed: ok, held-out success 100%" in result.stdout
    assert "sweep rank 1: ppo__c0" in result.stdout
    assert (tmp_path / "sweep" / "ranking.md").is_file()
    assert (tmp_path / "compare" / "summary.md").is_file()


def test_the_shipped_sweep_files_load() -> None:
    counts = {"ppo_lr.yml": 4, "fuzzy_ga.yml": 6}
    for name, count in counts.items():
        spec = sweep.load_sweep(ROOT / "examples" / "sweeps" / name)
        assert len(sweep.configurations(spec)) == count
        assert len(sweep.make_jobs(spec)) == count * len(spec.seeds)


def test_hyperparams_reach_the_fuzzy_learner(tmp_path: Path) -> None:
    config = {"agent": "fuzzy_ga_speed", "budget": 600, "eval_freq": 600, "eval_episodes": 1,
              "final_eval_episodes": 1, "seed": 0,
              "hyperparams": {"population": 3, "trials": 1, "p_m": 0.4,
                              "final_candidates": 0}}  # no validation reserve: all 600 train  # fmt: skip
    compare.run_agent_job(config, JobContext(tmp_path))
    learner = json.loads((tmp_path / "learner" / "config.json").read_text())
    assert (learner["population"], learner["trials"], learner["p_m"]) == (3, 1, 0.4)
    assert (learner["seed"], learner["budget_steps"]) == (0, 600)


def test_the_overhead_benchmark_runs_briefly() -> None:
    result = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "ray_overhead.py"), "--jobs", "2",
         "--preset", "None", "--cpus", "1"],  # fmt: skip
        capture_output=True, text=True, timeout=300, cwd=ROOT,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr[-3000:]
    table = [line for line in result.stdout.splitlines() if line.startswith(("| local", "| ray"))]
    assert [line.split("|")[1].strip() for line in table] == ["local", "ray"]
    ray_startup = float(table[1].split("|")[3])
    assert ray_startup > 0  # Ray's start is measured, the local backend has none
