"""The learner study, the episode-ending study, the soaks and the SB3 screen run briefly."""

from __future__ import annotations

import csv
import importlib.util
import json
import sys
from pathlib import Path
from types import ModuleType

import gymnasium as gym
import pytest

import envs
from envs.scripted import greedy_policy

REPO = Path(__file__).resolve().parents[1]


def load_benchmark(name: str, monkeypatch: pytest.MonkeyPatch) -> ModuleType:
    # Jobs run in spawned processes, which import the runner's module by name.
    monkeypatch.syspath_prepend(str(REPO / "benchmarks"))
    spec = importlib.util.spec_from_file_location(name, REPO / "benchmarks" / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, name, module)  # the harness names runners by module
    spec.loader.exec_module(module)
    return module


def summary_rows(path: Path) -> dict[str, dict[str, str]]:
    with (path / "summary.csv").open() as stream:
        return {row["agent"]: row for row in csv.DictReader(stream)}


def test_learner_study_runs_resumes_and_reports(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    study = load_benchmark("learner_study", monkeypatch)
    argv = ["--variants", "return", "--seeds", "0", "--budget", "1200", "--eval-freq", "600",
            "--eval-episodes", "1", "--final-eval-episodes", "2", "--random-actors", "1",
            "--output-dir", str(tmp_path)]  # fmt: skip
    assert study.main(argv) == 0
    first = summary_rows(tmp_path)
    assert list(first) == ["handcrafted", "random", "return"]
    assert 0 < float(first["return"]["env_steps"]) <= 1200
    assert (tmp_path / "runs" / "return__0" / "learner" / "checkpoint.json").is_file()

    # An interrupted learner run (job.json and checkpoint, no result.json) resumes to the
    # same result as the uninterrupted one.
    result = tmp_path / "runs" / "return__0" / "result.json"
    curve = tmp_path / "runs" / "return__0" / "learning_curve.csv"
    before, curve_before = json.loads(result.read_text()), curve.read_text()
    result.unlink()
    assert study.main(argv) == 0
    after = json.loads(result.read_text())
    assert after["resumed"] is True
    assert after["evaluation"] == before["evaluation"]
    assert after["env_steps"] == before["env_steps"]
    # Resumed, not rerun: the learning curve (with its wall times) was read back, not redone.
    assert curve.read_text() == curve_before
    assert summary_rows(tmp_path)["return"]["success_rate"] == first["return"]["success_rate"]

    # --report-only lists what is missing.
    assert study.main([*argv, "--report-only"]) == 0
    assert "paper seed 0, 1k steps" in (tmp_path / "summary.md").read_text()


def test_episode_endings_runs_briefly(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    endings = load_benchmark("episode_endings", monkeypatch)
    argv = ["--timesteps", "1000", "--seeds", "0", "--modes", "terminate", "--eval-episodes",
            "1", "--final-eval-episodes", "2", "--output-dir", str(tmp_path)]  # fmt: skip
    assert endings.main(argv) == 0
    rows = summary_rows(tmp_path)
    assert list(rows) == ["terminate"] and rows["terminate"]["episodes"] == "2"
    assert "| Training `episode_ending` | Runs |" in (tmp_path / "summary.md").read_text()


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="the soak reads /proc")
@pytest.mark.slow
def test_kill_resume_soak_runs_briefly(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    soak = load_benchmark("kill_resume_soak", monkeypatch)
    assert soak.main(["--target", "train", "--kills", "1"]) == 0
    out = capsys.readouterr().out
    assert "train: 1 kill -9 of the parent, 2 starts" in out and "byte-identical" in out
    assert "0 orphaned workers" in out


def test_learner_study_refuses_a_zero_budget(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    study = load_benchmark("learner_study", monkeypatch)
    with pytest.raises(SystemExit) as exit_info:
        study.main(["--budget", "0", "--output-dir", str(tmp_path / "out")])
    assert exit_info.value.code == 2
    assert "--budget must be a whole number of env steps >= 1, got 0" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_env_soak_runs_briefly_and_its_digest_tells_runs_apart(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    soak = load_benchmark("env_soak", monkeypatch)
    assert soak.main(["--commands", "300", "--check-commands", "60"]) == 0
    out = capsys.readouterr().out
    assert "soak: 300 commands," in out
    assert "0 non-finite steps, 0 MuJoCo warnings" in out
    assert ("another process: identical, sync vector env: identical, "
            "async vector env: identical") in out  # fmt: skip
    # The digest can tell: another seed, or another obstacle count, is another run.
    digest = soak.trajectory_digest(40, 0, 3)
    assert soak.trajectory_digest(40, 1, 3) != digest != soak.trajectory_digest(40, 0, 0)
    assert soak.vector_digest(40, 0, 3, mode="sync") == digest
    counts = soak.soak(300, 3, 3)  # deterministic: 3 successes and a truncation
    assert (counts.commands, counts.episodes, counts.successes) == (300, 4, 3)
    assert counts.successes + counts.falls + counts.truncations == counts.episodes


def test_env_soak_counts_the_warnings_of_every_episode(monkeypatch: pytest.MonkeyPatch) -> None:
    # reset() clears MuJoCo's warning counters: the soak must add them up per episode.
    soak = load_benchmark("env_soak", monkeypatch)
    from envs.aibo_approach_ball_v0 import AiboApproachBallEnv

    original = AiboApproachBallEnv.step

    def step_with_a_warning(self, action):  # type: ignore[no-untyped-def]
        self.data.warning[0].number += 1  # one warning per command, as if unstable
        return original(self, action)

    monkeypatch.setattr(AiboApproachBallEnv, "step", step_with_a_warning)
    counts = soak.soak(300, 3, 3)  # 4 episodes (see the test above)
    assert counts.warnings == 300


def test_sb3_screen_runs_briefly_and_the_goal_value_probe_changes_the_reward(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    screen = load_benchmark("sb3_screen", monkeypatch)
    output = tmp_path / "screen.jsonl"
    common = ["--algo", "dqn", "--seeds", "100", "--train-env", "twin", "--eval", "twin",
              "--episodes", "2", "--output", str(output), "--set", "n_timesteps=64",
              "--set", "learning_starts=16"]  # fmt: skip
    assert screen.main(common) == 0
    assert screen.main([*common, "--goal-value", "100", "--set", "exploration_fraction=0.5"]) == 0
    rows = [json.loads(line) for line in output.read_text().splitlines()]
    assert [row["goal_value"] for row in rows] == [None, 100.0]
    assert rows[1]["overrides"] == {"n_timesteps": 64, "learning_starts": 16,
                                    "exploration_fraction": 0.5}  # fmt: skip
    assert 0.0 <= rows[0]["twin"]["success_rate"] <= 1.0
    assert "success" in capsys.readouterr().out
    env = screen.GoalValue(gym.make(envs.KINEMATIC_ENV_ID), 100.0)
    observation, _ = env.reset(seed=5)
    for _ in range(200):
        observation, reward, terminated, truncated, info = env.step(greedy_policy(observation))
        if terminated or truncated:
            break
    assert info["is_success"] and reward == 100.0  # the goal step pays the probe's value
    with pytest.raises(SystemExit):
        screen.main(["--algo", "dqn", "--set", "no_equals_sign"])
