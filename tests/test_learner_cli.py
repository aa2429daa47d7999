"""``python -m fuzzy_agent train|evaluate`` as subprocesses, and its error messages."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from envs.evaluation import evaluate_policy
from fuzzy_agent import handcrafted_actor, load_policy, save
from fuzzy_agent.learner import PAPER_SETTINGS, LearnerConfig


def run(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "fuzzy_agent", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=120,
    )


@pytest.mark.slow
def test_train_resume_and_evaluate(tmp_path: Path) -> None:
    common = ["--population", "3", "--seed", "1", "--budget-steps", "None", "--init", "handcrafted"]
    common += ["--trials", "1", "--eval-every", "1", "--eval-episodes", "2", "--no-progress"]
    first = run("train", "--generations", "1", *common, "--run-dir", "run", cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    assert "generations: 1 generations" in first.stdout
    again = run(
        "train", "--generations", "2", *common, "--run-dir", "run", "--resume", cwd=tmp_path
    )
    assert again.returncode == 0, again.stderr
    run_dir = tmp_path / "run"
    for name in ("config.json", "log.csv", "checkpoint.json", "actor.json", "critic.json"):
        assert (run_dir / name).is_file(), name
    assert (run_dir / "learning_curves.png").stat().st_size > 1000
    assert (run_dir / "membership_comparison.png").stat().st_size > 1000
    lines = (run_dir / "log.csv").read_text().splitlines()
    assert len(lines) == 3 and lines[0].startswith("generation,best_fitness")
    assert json.loads((run_dir / "config.json").read_text())["population"] == 3
    evaluated = run(
        "evaluate", str(run_dir / "actor.json"), "--episodes", "2", "--json", cwd=tmp_path
    )
    assert evaluated.returncode == 0, evaluated.stderr
    summary = json.loads(evaluated.stdout)
    in_process = evaluate_policy(load_policy(run_dir / "actor.json"), n_episodes=2).summary()
    assert summary == pytest.approx(in_process, nan_ok=True)


def test_evaluate_prints_the_protocol_figures(tmp_path: Path) -> None:
    path = save(handcrafted_actor(), tmp_path / "h.json")
    result = run("evaluate", str(path), "--episodes", "2", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "success rate 100.0% over 2 held-out episodes" in result.stdout
    assert "commands to ball" in result.stdout and "mean return" in result.stdout


def test_bad_arguments_exit_with_a_clear_message(tmp_path: Path) -> None:
    bad = run("train", "--population", "1", "--run-dir", "r", cwd=tmp_path)
    assert bad.returncode == 2 and "population must be >= 2, got 1" in bad.stderr
    bad = run("train", "--fitness", "reward", cwd=tmp_path)
    assert bad.returncode == 2 and "invalid choice 'reward'" in bad.stderr
    bad = run("train", "--run-dir", "nothing", "--resume", cwd=tmp_path)
    assert bad.returncode == 2 and "no checkpoint" in bad.stderr
    bad = run("evaluate", "missing.json", cwd=tmp_path)
    assert bad.returncode == 2 and "missing.json" in bad.stderr
    assert not (tmp_path / "r").exists()


def test_cli_defaults_are_the_api_defaults() -> None:
    import tyro

    from fuzzy_agent.cli import Command, Train
    from fuzzy_agent.learner import LearnerConfig

    command = tyro.cli(Command, args=["train"])
    assert isinstance(command, Train) and command.config == LearnerConfig()
    assert command.config.eval_every == 0


@pytest.mark.slow
def test_cmaes_from_the_cli_equals_the_api_run(tmp_path: Path) -> None:
    from fuzzy_agent.learner import LearnerConfig, train

    args = ["--optimizer", "cmaes", "--population", "3", "--trials", "1", "--generations", "2"]
    args += ["--seed", "4", "--budget-steps", "None", "--init", "handcrafted", "--no-progress"]
    result = run("train", *args, "--run-dir", "cli", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    checkpoint = json.loads((tmp_path / "cli" / "checkpoint.json").read_text())
    assert checkpoint["optimizer"]["kind"] == "cmaes" and len(checkpoint["rows"]) == 2
    config = LearnerConfig(
        optimizer="cmaes", population=3, trials=1, generations=2, seed=4, budget_steps=None,
        init="handcrafted",
    )  # fmt: skip
    api = train(config, tmp_path / "api")
    assert (tmp_path / "cli" / "actor.json").read_text() == api.best_actor_path.read_text()
    assert json.loads((tmp_path / "cli" / "config.json").read_text()) == config.to_dict()


def test_the_example_trains_with_cmaes(tmp_path: Path) -> None:
    script = Path(__file__).resolve().parents[1] / "examples" / "train_fuzzy_ahc.py"
    result = subprocess.run(
        [sys.executable, str(script), str(tmp_path / "ahc"), "--optimizer", "cmaes",
         "--generations", "2"],
        cwd=tmp_path, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "cmaes: 2 generations" in result.stdout and "success_rate" in result.stdout
    checkpoint = json.loads((tmp_path / "ahc" / "checkpoint.json").read_text())
    assert checkpoint["optimizer"]["kind"] == "cmaes"


def test_the_example_trains_the_speed_variant_by_default(tmp_path: Path) -> None:
    script = Path(__file__).resolve().parents[1] / "examples" / "train_fuzzy_ahc.py"
    result = subprocess.run(
        [sys.executable, str(script), str(tmp_path / "ahc"), "--generations", "1"],
        cwd=tmp_path, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "validation: candidate" in result.stdout and "success_rate" in result.stdout
    config = json.loads((tmp_path / "ahc" / "config.json").read_text())
    assert (config["fitness"], config["selection"], config["encoding"]) == (
        "commands", "rank", "free",
    )  # fmt: skip
    assert (
        len(json.loads((tmp_path / "ahc" / "result.json").read_text())["validation"]["fitness"])
        == 3
    )


def test_the_speed_options_from_the_cli(tmp_path: Path) -> None:
    flags = ["--fitness", "commands", "--selection", "tournament", "--tournament-size", "3",
             "--encoding", "free", "--log-ball-size", "--final-candidates", "2",
             "--validation-episodes", "2", "--generations", "1", "--population", "3",
             "--trials", "1", "--budget-steps", "None", "--init", "handcrafted", "--no-progress"]  # fmt: skip
    done = run("train", *flags, "--run-dir", "run", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "validation: candidate" in done.stdout and "over 2 training episodes" in done.stdout
    config = json.loads((tmp_path / "run" / "config.json").read_text())
    assert config["tournament_size"] == 3 and config["log_ball_size"] is True
    validation = json.loads((tmp_path / "run" / "result.json").read_text())["validation"]
    assert len(validation["seeds"]) == 2 and len(validation["fitness"]) == 2
    bad = run("train", "--selection", "roulette", "--run-dir", "bad", cwd=tmp_path)
    assert bad.returncode == 2 and "selection 'roulette' needs a positive fitness" in bad.stderr


@pytest.mark.slow
def test_train_with_a_template_and_critic_from_files(tmp_path: Path) -> None:
    from fuzzy_agent import FuzzyActor, FuzzyCritic, InputVariable, load_actor

    h = handcrafted_actor()
    theta = InputVariable.from_breakpoints("theta", -1.6, 1.6, ("Right", "Left"), (-0.3, 0.3))
    rules = [[h.output.index_of("right_turn")] * 3, [h.output.index_of("left_turn")] * 3]
    template = FuzzyActor((theta, h.inputs[1]), h.output, rules)
    save(template, tmp_path / "template.json")
    save(FuzzyCritic.constant(template.inputs, 0.05), tmp_path / "critic.json")
    args = ["--population", "3", "--trials", "1", "--generations", "1", "--budget-steps", "None"]
    args += ["--template", "template.json", "--critic", "critic.json", "--no-progress"]
    result = run("train", *args, "--run-dir", "run", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    learned = load_actor(tmp_path / "run" / "actor.json")
    assert [v.n_sets for v in learned.inputs] == [2, 3] and learned.rules == template.rules


def test_the_example_trains_the_papers_learner(tmp_path: Path) -> None:
    script = Path(__file__).resolve().parents[1] / "examples" / "train_fuzzy_ahc.py"
    result = subprocess.run(
        [sys.executable, str(script), str(tmp_path / "ahc"), "--paper", "--generations", "1"],
        cwd=tmp_path, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "validation: candidate" not in result.stdout and "success_rate" in result.stdout
    config = json.loads((tmp_path / "ahc" / "config.json").read_text())
    papers = {key: value for key, value in PAPER_SETTINGS.items() if key != "trials"}
    assert {key: config[key] for key in papers} == papers  # (the example runs 1 trial)


def test_train_paper_has_the_papers_defaults(tmp_path: Path) -> None:
    done = run("train-paper", "--generations", "1", "--population", "3", "--trials", "1",
               "--budget-steps", "None", "--no-progress", "--run-dir", "run", cwd=tmp_path)  # fmt: skip
    assert done.returncode == 0, done.stderr
    config = json.loads((tmp_path / "run" / "config.json").read_text())
    assert (
        config
        == LearnerConfig.paper(generations=1, population=3, trials=1, budget_steps=None).to_dict()
    )
    assert config["fitness"] == "td" and config["selection"] == "roulette"
