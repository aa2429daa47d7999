"""Tests of baselines.compare / agents / report: the micro preset end to end."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from baselines import agents as agents_module
from baselines.agents import AGENTS, AgentSpec, TrainOutcome, TrainRequest, get_agent
from baselines.compare import FULL_LINEUP, PRESETS, Preset, main, make_jobs, run_comparison
from baselines.report import mean_ci95, steps_to_threshold, t_quantile_975

REPO = Path(__file__).resolve().parents[1]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def compare_cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "baselines.compare", *args],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=300,
        check=False,
    )


def read_rows(path: Path) -> list[dict[str, str]]:
    with path.open() as stream:
        return list(csv.DictReader(stream))


# --- statistics ------------------------------------------------------------------------


def test_mean_ci95_uses_student_t() -> None:
    mean, half = mean_ci95([0.8, 0.9, 1.0])
    assert mean == pytest.approx(0.9)
    assert half == pytest.approx(4.303 * 0.1 / math.sqrt(3))
    assert math.isnan(mean_ci95([0.5])[1])
    assert math.isnan(mean_ci95([])[0])
    assert mean_ci95([1.0, math.nan, 3.0])[0] == pytest.approx(2.0)
    assert t_quantile_975(1) == pytest.approx(12.706)
    assert t_quantile_975(100) == pytest.approx(1.96)


def test_steps_to_threshold_is_first_crossing() -> None:
    curve = [
        {"env_steps": 0.0, "success_rate": 0.0},
        {"env_steps": 2000.0, "success_rate": 0.95},
        {"env_steps": 4000.0, "success_rate": 0.5},
    ]
    assert steps_to_threshold(curve, 0.9) == 2000
    assert steps_to_threshold(curve, 0.99) is None


# --- registry --------------------------------------------------------------------------


def test_registry_has_every_agent() -> None:
    assert list(AGENTS)[:6] == [
        "random", "handcrafted", "dqn", "ppo", "fuzzy_ahc_paper", "fuzzy_ahc_best"
    ]  # fmt: skip
    assert AGENTS["ppo"].is_learner and not AGENTS["handcrafted"].is_learner
    assert get_agent("fuzzy_ahc_paper").is_learner and get_agent("fuzzy_ahc_best").is_learner
    assert agents_module.fuzzy_population(50_000) == 10
    assert agents_module.fuzzy_population(2000) == 3
    with pytest.raises(KeyError, match="unknown agent 'sac'"):
        get_agent("sac")
    with pytest.raises(ValueError, match="already registered"):
        agents_module.register_agent(AGENTS["random"])


def test_fixed_policies_return_valid_commands(tmp_path: Path) -> None:
    handcrafted = AGENTS["handcrafted"].load_policy(tmp_path, 0)
    assert handcrafted(np.array([0.5, 2000.0], dtype=np.float32)) == 3  # left, close: turn
    assert handcrafted(np.array([0.0, 100.0], dtype=np.float32)) == 0  # ahead: forward
    observation = np.array([0.5, 300.0], dtype=np.float32)
    policy_a, policy_b, other = (AGENTS["random"].load_policy(tmp_path, seed) for seed in (4, 4, 5))
    sequence = [policy_a(observation) for _ in range(50)]
    assert sequence == [policy_b(observation) for _ in range(50)]
    assert sequence != [other(observation) for _ in range(50)]
    assert set(sequence) == {0, 1, 2, 3, 4}


def test_deterministic_agent_runs_once_seeded_agents_per_seed(tmp_path: Path) -> None:
    preset = Preset(
        name="t", description="t", agents=("handcrafted", "random", "ppo"), seeds=(0, 5)
    )
    jobs = make_jobs(preset, tmp_path)
    assert [(j.agent.name, j.seed, j.budget) for j in jobs] == [
        ("handcrafted", 0, 0),
        ("random", 0, 0),
        ("random", 5, 0),
        ("ppo", 0, AGENTS["ppo"].default_budget),
        ("ppo", 5, AGENTS["ppo"].default_budget),
    ]


# --- the micro preset end to end -------------------------------------------------------


def test_micro_preset_end_to_end_then_rerun_skips(tmp_path: Path) -> None:
    out = tmp_path / "micro"
    completed = compare_cli("--preset", "micro", "--output-dir", str(out), "--workers", "2")
    assert completed.returncode == 0, completed.stderr[-3000:]
    assert "[6/6]" in completed.stdout

    summary = {row["agent"]: row for row in read_rows(out / "summary.csv")}
    assert list(summary) == list(FULL_LINEUP)
    assert float(summary["handcrafted"]["success_rate"]) >= 2 / 3
    assert float(summary["ppo"]["env_steps"]) == 512
    assert float(summary["dqn"]["env_steps"]) == 256
    assert float(summary["random"]["env_steps"]) == 0
    assert summary["dqn"]["runs_reaching_90"] in ("0/1", "1/1")

    runs = read_rows(out / "runs.csv")
    assert [(r["agent"], r["status"]) for r in runs] == [(a, "ok") for a in FULL_LINEUP]
    for name in ("fuzzy_ahc_paper", "fuzzy_ahc_best"):  # budget respected, a curve point
        assert 0 < float(summary[name]["env_steps"]) <= 2400
    curves = read_rows(out / "learning_curves.csv")
    assert {r["agent"] for r in curves} == {"dqn", "ppo", "fuzzy_ahc_paper", "fuzzy_ahc_best"}
    assert [r["env_steps"] for r in curves if r["agent"] == "ppo"] == ["0", "512"]
    episodes = read_rows(out / "episodes.csv")
    assert len(episodes) == 6 * PRESETS["micro"].final_eval_episodes
    assert all(int(e["seed"]) >= 1_000_000 for e in episodes)  # held-out seeds

    for name in ("learning_curves.png", "commands_to_ball.png"):
        data = (out / name).read_bytes()
        assert data.startswith(PNG_MAGIC) and len(data) > 5000
    markdown = (out / "summary.md").read_text()
    assert "| Handcrafted FLC | 1 |" in markdown
    assert "learning_curves.png" in markdown
    assert "python -m baselines.compare --preset micro" in markdown
    assert "Handcrafted FLC: success" in (out / "summary.txt").read_text()

    result_file = out / "runs" / "AiboApproachBall-v0__ppo__0" / "result.json"
    stamp = result_file.stat().st_mtime_ns
    rerun = compare_cli("--preset", "micro", "--output-dir", str(out), "--workers", "2")
    assert rerun.returncode == 0, rerun.stderr[-3000:]
    assert rerun.stdout.count("(finished before)") == 6
    assert result_file.stat().st_mtime_ns == stamp

    # One worker gives the same results as two.
    single = tmp_path / "single"
    completed = compare_cli(
        "--preset", "micro", "--output-dir", str(single), "--workers", "1",
        "--agents", "random", "dqn", "--quiet",
    )  # fmt: skip
    assert completed.returncode == 0, completed.stderr[-3000:]
    columns = ("success_rate", "mean_commands_to_ball", "mean_return", "env_steps")
    one = {r["agent"]: [r[c] for c in columns] for r in read_rows(single / "runs.csv")}
    two = {r["agent"]: [r[c] for c in columns] for r in runs}
    assert one == {name: two[name] for name in ("random", "dqn")}
    dqn_curve = [r for r in curves if r["agent"] == "dqn"]
    assert [r for r in read_rows(single / "learning_curves.csv")] == dqn_curve


# --- failures and reruns ---------------------------------------------------------------


def failing_trainer(request: TrainRequest) -> TrainOutcome:
    raise RuntimeError(f"injected failure for seed {request.seed}")


def test_failed_job_is_reported_and_others_survive(tmp_path: Path) -> None:
    broken = AgentSpec(
        name="broken",
        label="Broken",
        description="always fails",
        load_policy=agents_module.load_random_policy,
        train=failing_trainer,
        default_budget=10,
    )
    agents_module.register_agent(broken, replace=True)
    try:
        preset = Preset(
            name="t",
            description="t",
            agents=("broken", "random"),
            seeds=(0, 1),
            final_eval_episodes=2,
        )
        results = run_comparison(preset, tmp_path, workers=2, verbose=0)
    finally:
        del AGENTS["broken"]
    assert [(r["agent"], r["seed"], r["status"]) for r in results] == [
        ("broken", 0, "failed"), ("broken", 1, "failed"), ("random", 0, "ok"), ("random", 1, "ok")
    ]  # fmt: skip
    assert "injected failure for seed 1" in results[1]["error"]
    traceback_text = (
        tmp_path / "runs" / "AiboApproachBall-v0__broken__1" / "error.txt"
    ).read_text()
    assert "RuntimeError: injected failure for seed 1" in traceback_text
    assert "FAILED" in (tmp_path / "summary.md").read_text()
    summary = {row["agent"]: row for row in read_rows(tmp_path / "summary.csv")}
    assert summary["broken"]["runs"] == "0" and summary["broken"]["failed"] == "2"
    assert summary["random"]["runs"] == "2"


def test_force_reruns_and_changed_settings_rerun(tmp_path: Path) -> None:
    preset = Preset(
        name="t", description="t", agents=("random",), seeds=(0,), final_eval_episodes=1
    )
    run_comparison(preset, tmp_path, verbose=0)
    result_file = tmp_path / "runs" / "AiboApproachBall-v0__random__0" / "result.json"
    first = result_file.stat().st_mtime_ns
    run_comparison(preset, tmp_path, verbose=0)
    assert result_file.stat().st_mtime_ns == first
    run_comparison(preset, tmp_path, verbose=0, force=True)
    second = result_file.stat().st_mtime_ns
    assert second != first
    changed = Preset(
        name="t", description="t", agents=("random",), seeds=(0,), final_eval_episodes=2
    )
    run_comparison(changed, tmp_path, verbose=0)
    assert json.loads(result_file.read_text())["evaluation"]["episodes"] == 2.0


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--preset", "huge"], "invalid choice: 'huge'"),
        (["--agents", "sac"], "unknown agent 'sac'"),
        (["--workers", "0"], "--workers must be >= 1"),
        (["--seeds", "-1"], "seeds must be in"),
    ],
)
def test_bad_arguments_exit_with_clear_errors(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main([*argv, "--output-dir", str(tmp_path / "out")])
    assert exit_info.value.code == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
