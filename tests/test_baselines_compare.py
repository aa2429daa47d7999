"""Tests of baselines.compare / agents: presets, jobs and the micro preset end to end."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from aibo_common.spec import EVAL_SEED_BASE, N_COMMANDS
from baselines import agents as agents_module
from baselines.agents import AGENTS, AgentSpec, get_agent
from baselines.compare import PRESETS, Preset, load_presets, main, make_jobs, run_comparison
from baselines.harness.contract import TrainOutcome, TrainRequest
from baselines.harness.local import LocalBackend
from baselines.sb3.algos import ALGOS

REPO = Path(__file__).resolve().parents[1]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
PRIVILEGED = ["oracle_search", "privileged_bearing"]
LINEUP = [
    "random",
    "handcrafted",
    "remembering",
    *PRIVILEGED,
    "fuzzy_ahc_paper",
    "fuzzy_ga_speed",
    "fuzzy_ga_twin",
    "fuzzy_ga_memory",
    *ALGOS,
]


def compare_cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "baselines.compare", *args],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=600,
        check=False,
    )


def read_rows(path: Path) -> list[dict[str, str]]:
    with path.open() as stream:
        return list(csv.DictReader(stream))


# --- registry and presets --------------------------------------------------------------


def test_registry_has_every_agent() -> None:
    assert list(AGENTS) == LINEUP
    assert {"a2c", "qrdqn"} <= set(AGENTS)
    assert AGENTS["ppo"].is_learner and not AGENTS["handcrafted"].is_learner
    assert get_agent("fuzzy_ahc_paper").resumable and not get_agent("dqn").resumable
    # The speed GA's budget: 40 validation episodes of the top 5 reserved (5 x 40 x 30 steps).
    full = agents_module.fuzzy_config({}, 0, 50_000)
    assert (full.population, full.budget_steps, full.validation_episodes) == (10, 44_000, 40)
    small = agents_module.fuzzy_config({}, 0, 4000)  # 5 x 5 x 30 reserved; 3 x 4 x 200 fits
    assert (small.population, small.budget_steps, small.validation_episodes) == (3, 3250, 5)
    swept = agents_module.fuzzy_config({"population": 6}, 0, 50_000)  # a sweep's population wins
    assert (swept.population, swept.budget_steps) == (6, 44_000)
    paper = agents_module.fuzzy_config(agents_module.PAPER_SETTINGS, 0, 50_000)
    assert (paper.population, paper.budget_steps, paper.fitness) == (10, 50_000, "td")
    assert [AGENTS[n].privileged for n in LINEUP] == [n in PRIVILEGED for n in LINEUP]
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
    assert set(sequence) == set(range(N_COMMANDS))


def test_presets_are_data_with_budgets_per_kind_and_name() -> None:
    assert list(PRESETS) == ["micro", "quick", "full", "full_mujoco", "pixels", "twin",
                             "twin_fuzzy", "memory_quick", "memory", "suite", "suite_micro"]  # fmt: skip
    micro, full = PRESETS["micro"], PRESETS["full"]
    assert list(micro.agents) == LINEUP
    assert micro.budget(AGENTS["dqn"]) == 256 and micro.budget(AGENTS["a2c"]) == 512
    assert (
        full.budget(AGENTS["qrdqn"]) == 30_000 and full.budget(AGENTS["fuzzy_ga_speed"]) == 50_000
    )
    assert full.budget(AGENTS["random"]) == 0


def test_bad_preset_file_is_rejected(tmp_path: Path) -> None:
    bad = tmp_path / "presets.yml"
    bad.write_text("p:\n  description: d\n  agents: [random, sac]\n  seeds: [0]\n")
    with pytest.raises(ValueError, match=r"unknown agents \['sac'\]"):
        load_presets(bad)
    bad.write_text("p:\n  description: d\n  seeds: [0]\n  budget: 5\n")
    with pytest.raises(ValueError, match="budget"):
        load_presets(bad)
    bad.write_text("p:\n  description: d\n  seeds: [0]\n  budgets: {sb3: 0}\n")
    with pytest.raises(ValueError, match=r"budgets \{'sb3': 0\}; a budget is a whole number"):
        load_presets(bad)


def test_deterministic_agent_runs_once_seeded_agents_per_seed() -> None:
    preset = Preset(name="t", description="t", agents=("handcrafted", "random", "ppo"),
                    seeds=(0, 5), budgets={"sb3": 1000})  # fmt: skip
    jobs = make_jobs(preset)
    assert [(j.group, j.seed, j.config["budget"]) for j in jobs] == [
        ("handcrafted", 0, 0), ("random", 0, 0), ("random", 5, 0), ("ppo", 0, 1000),
        ("ppo", 5, 1000),
    ]  # fmt: skip
    assert [j.title for j in jobs][2:4] == ["random seed 5, fixed", "ppo seed 0, 1k steps"]
    assert jobs[0].name == "AiboApproachBall-v0__handcrafted__0"
    with pytest.raises(ValueError, match="held-out evaluation seeds"):
        make_jobs(Preset(name="t", description="t", agents=("random",), seeds=(EVAL_SEED_BASE,)))


# --- the micro preset end to end -------------------------------------------------------


@pytest.mark.slow
def test_micro_preset_end_to_end_rerun_skips_and_agents_merge(tmp_path: Path) -> None:
    out = tmp_path / "micro"
    completed = compare_cli("--preset", "micro", "--output-dir", str(out), "--workers", "2",
                            "--no-replays")  # fmt: skip
    assert completed.returncode == 0, completed.stderr[-3000:]
    assert f"[{len(LINEUP)}/{len(LINEUP)}]" in completed.stdout
    assert "qrdqn seed 0, 256 twin steps" in completed.stdout  # agent, budget, training env
    assert "remaining" in completed.stderr  # the progress bar

    summary = {row["agent"]: row for row in read_rows(out / "summary.csv")}
    assert list(summary) == LINEUP
    assert float(summary["handcrafted"]["success_rate"]) >= 2 / 3
    # An SB3 agent's env steps: its training budget (PPO: whole rollouts) plus the
    # validation episodes of its best-snapshot selection, recorded in its run.json.
    for name, trained in (("ppo", 512), ("dqn", 256), ("ppo_twin", 512)):
        info = json.loads(
            (out / "runs" / f"AiboApproachBall-v0__{name}__0" / "run.json").read_text()
        )
        assert info["env_steps"] == trained
        assert info["validation_env_steps"] > 0
        assert float(summary[name]["env_steps"]) == trained + info["validation_env_steps"]
    assert float(summary["random"]["env_steps"]) == 0
    # The twin's steps (the micro preset's pretrain_budget) stay apart from MuJoCo's.
    assert float(summary["ppo_twin"]["pretrain_env_steps"]) == 4096  # whole PPO rollouts
    assert float(summary["ppo"]["pretrain_env_steps"]) == 0
    # The fuzzy GA's twin steps include its twin validation; its curve starts at step 0
    # with the twin's actor, before any MuJoCo step.
    assert float(summary["fuzzy_ga_twin"]["pretrain_env_steps"]) > 0
    assert 0 < float(summary["fuzzy_ga_twin"]["env_steps"]) <= 4000
    runs = read_rows(out / "runs.csv")
    assert [(r["agent"], r["status"]) for r in runs] == [(a, "ok") for a in LINEUP]
    for name in ("fuzzy_ahc_paper", "fuzzy_ga_speed"):  # budget respected, a curve point
        assert 0 < float(summary[name]["env_steps"]) <= 4000
    # The privileged references see the true bearing: faster than handcrafted, every time.
    assert float(summary["privileged_bearing"]["success_rate"]) == 1.0
    hand = float(summary["handcrafted"]["mean_commands_to_ball"])
    assert float(summary["privileged_bearing"]["mean_commands_to_ball"]) < hand
    curves = read_rows(out / "learning_curves.csv")
    assert {r["agent"] for r in curves} == {name for name in LINEUP if AGENTS[name].is_learner}
    assert [r["env_steps"] for r in curves if r["agent"] == "ppo"] == ["0", "512"]
    assert [r["env_steps"] for r in curves if r["agent"] == "fuzzy_ga_twin"][0] == "0"
    episodes = read_rows(out / "episodes.csv")
    assert len(episodes) == len(LINEUP) * PRESETS["micro"].final_eval_episodes
    assert all(int(e["seed"]) >= EVAL_SEED_BASE for e in episodes)  # held-out seeds
    for name in ("learning_curves.png", "commands_to_ball.png"):
        data = (out / name).read_bytes()
        assert data.startswith(PNG_MAGIC) and len(data) > 5000
    markdown = (out / "summary.md").read_text()
    assert "| Handcrafted FLC | 1 |" in markdown and "| QR-DQN | 1 |" in markdown
    assert "python -m baselines.compare --preset micro" in markdown
    assert "Handcrafted FLC: success" in (out / "summary.txt").read_text()
    # The paired table against the handcrafted controller and rliable's aggregates.
    assert "## Paired against Handcrafted FLC" in markdown
    paired = {r["agent"]: r for r in read_rows(out / "paired.csv")}
    assert set(paired) == set(LINEUP) - {"handcrafted"}
    assert paired["privileged_bearing"]["verdict"] in ("faster", "not resolved")
    assert {r["metric"] for r in read_rows(out / "aggregates.csv")} == {
        "median", "iqm", "mean", "optimality_gap"}  # fmt: skip
    assert (out / "report.html").read_text().count('data-name="') >= 6

    result_file = out / "runs" / "AiboApproachBall-v0__ppo__0" / "result.json"
    stamp = result_file.stat().st_mtime_ns
    rerun = compare_cli("--preset", "micro", "--output-dir", str(out), "--workers", "2",
                        "--no-replays")  # fmt: skip
    assert rerun.returncode == 0, rerun.stderr[-3000:]
    assert rerun.stdout.count("(finished before)") == len(LINEUP)
    assert result_file.stat().st_mtime_ns == stamp

    # --agents into the same folder: the report keeps the other agents' finished jobs.
    merged = compare_cli("--preset", "micro", "--output-dir", str(out), "--agents", "random",
                         "--force", "--verbose", "0", "--no-replays")  # fmt: skip
    assert merged.returncode == 0, merged.stderr[-3000:]
    assert [r["agent"] for r in read_rows(out / "summary.csv")] == LINEUP
    assert "Not in this report" not in (out / "summary.md").read_text()

    # One worker, a fresh folder, two agents: the same results as two workers, and the
    # report names what it leaves out.
    single = tmp_path / "single"
    completed = compare_cli(
        "--preset", "micro", "--output-dir", str(single), "--workers", "1",
        "--agents", "random", "dqn", "--verbose", "0", "--no-replays",
    )  # fmt: skip
    assert completed.returncode == 0, completed.stderr[-3000:]
    columns = ("success_rate", "mean_commands_to_ball", "mean_return", "env_steps")
    one = {r["agent"]: [r[c] for c in columns] for r in read_rows(single / "runs.csv")}
    two = {r["agent"]: [r[c] for c in columns] for r in runs}
    assert one == {name: two[name] for name in ("random", "dqn")}
    dqn_curve = [r for r in curves if r["agent"] == "dqn"]
    assert read_rows(single / "learning_curves.csv") == dqn_curve
    left_out = (single / "summary.md").read_text()
    assert "**Not in this report**" in left_out and "ppo seed 0, 512 twin steps" in left_out
    assert "not in the report" in completed.stdout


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
        preset = Preset(name="t", description="t", agents=("broken", "random"), seeds=(0, 1),
                        final_eval_episodes=2)  # fmt: skip
        # In this process: the agent is registered here only.
        comparison = run_comparison(
            preset, tmp_path, verbose=0, backend=LocalBackend(1, in_process=True)
        )
    finally:
        del AGENTS["broken"]
    records = comparison.records
    assert [(r["group"], r["seed"], r["status"]) for r in records] == [
        ("broken", 0, "failed"), ("broken", 1, "failed"), ("random", 0, "ok"), ("random", 1, "ok")
    ]  # fmt: skip
    assert "injected failure for seed 1" in records[1]["error"]
    traceback_text = (
        tmp_path / "runs" / "AiboApproachBall-v0__broken__1" / "error.txt"
    ).read_text()
    assert "RuntimeError: injected failure for seed 1" in traceback_text
    assert "FAILED" in (tmp_path / "summary.md").read_text()
    summary = {row["agent"]: row for row in read_rows(tmp_path / "summary.csv")}
    assert summary["broken"]["runs"] == "0" and summary["broken"]["failed"] == "2"
    assert summary["random"]["runs"] == "2"


def test_force_reruns_and_changed_settings_rerun(tmp_path: Path) -> None:
    preset = Preset(name="t", description="t", agents=("random",), seeds=(0,),
                    final_eval_episodes=1)  # fmt: skip
    run_comparison(preset, tmp_path, verbose=0)
    result_file = tmp_path / "runs" / "AiboApproachBall-v0__random__0" / "result.json"
    first = result_file.stat().st_mtime_ns
    assert run_comparison(preset, tmp_path, verbose=0).run.reused == (
        "AiboApproachBall-v0__random__0",
    )
    assert result_file.stat().st_mtime_ns == first
    run_comparison(preset, tmp_path, verbose=0, force=True)
    assert result_file.stat().st_mtime_ns != first
    changed = Preset(name="t", description="t", agents=("random",), seeds=(0,),
                     final_eval_episodes=2)  # fmt: skip
    comparison = run_comparison(changed, tmp_path, verbose=0)
    assert comparison.records[0]["evaluation"]["episodes"] == 2.0


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--preset", "huge"], "unknown preset 'huge'; choose from micro, quick, full"),
        (["--agents", "sac"], "unknown agent(s) ['sac']; preset quick has: random,"),
        (["--workers", "0"], "--workers must be >= 1"),
        (["--seeds", "-1"], "held-out evaluation seeds"),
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


def test_help_names_presets_and_agents_without_planned_slots() -> None:
    completed = compare_cli("--help")
    assert completed.returncode == 0
    assert "--preset" in completed.stdout and "qrdqn" in completed.stdout
    assert "planned" not in completed.stdout


def test_agents_outside_the_preset_are_refused_by_name(tmp_path: Path) -> None:
    # The full preset lists its agents without ppo_pixels: asking for it must not run nothing.
    with pytest.raises(ValueError, match=r"unknown agent\(s\) \['ppo_pixels'\]; preset full has:"):
        run_comparison(PRESETS["full"], tmp_path, agents=["ppo_pixels"])
    assert not any(tmp_path.iterdir())
    completed = compare_cli("--preset", "full", "--agents", "ppo_pixels",
                            "--output-dir", str(tmp_path / "cli"))  # fmt: skip
    assert completed.returncode == 2
    assert "unknown agent(s) ['ppo_pixels']; preset full has:" in completed.stderr


def test_a_fuzzy_budget_too_small_for_the_validation_is_refused_by_name() -> None:
    with pytest.raises(
        ValueError,
        match=r"a budget of 600 env steps cannot hold the final "
        r"validation's reserve of 750 \(final_candidates 5 x 5 episodes x 30\)",
    ):
        agents_module.fuzzy_config({}, 0, 600)
    small = agents_module.fuzzy_config({"final_candidates": 0, "trials": 1}, 0, 600)
    assert (small.budget_steps, small.population) == (600, 3)


def test_the_cli_exits_1_and_names_a_failed_job_the_others_finish(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import baselines.compare as compare_module

    # A fuzzy budget too small for the speed GA's validation reserve fails that job alone.
    tiny = Preset(name="tiny", description="d", agents=("handcrafted", "fuzzy_ga_speed"),
                  seeds=(0,), budgets={"fuzzy": 600}, eval_freq=600, eval_episodes=1,
                  final_eval_episodes=2)  # fmt: skip
    monkeypatch.setitem(compare_module.PRESETS, "tiny", tiny)
    status = main(["--preset", "tiny", "--output-dir", str(tmp_path), "--verbose", "0"])
    assert status == 1
    err = capsys.readouterr().err
    assert "1 of 2 jobs failed: fuzzy_ga_speed seed 0" in err
    runs = {r["agent"]: r["status"] for r in read_rows(tmp_path / "runs.csv")}
    assert runs == {"handcrafted": "ok", "fuzzy_ga_speed": "failed"}
    error = (tmp_path / "runs" / "AiboApproachBall-v0__fuzzy_ga_speed__0" / "error.txt").read_text()
    assert "cannot hold the final validation's reserve" in error
