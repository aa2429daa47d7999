"""Fitness formulas by hand, the TD fitness end to end, the final validation, speed learning."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401  (registers the env id)
from envs import spec
from envs.evaluation import EVAL_SEED_BASE, evaluate_policy
from fuzzy_agent import FuzzyActor, FuzzyCritic, InputVariable, handcrafted_actor, load_actor, save
from fuzzy_agent.handcrafted import THETA_SETS
from fuzzy_agent.learner import (
    IndividualResult,
    LearnerConfig,
    as_policy,
    handcrafted_critic,
    initial_population,
    train,
    trial_seeds,
)
from fuzzy_agent.learner.archive import Archive, final_candidates, pick_final
from fuzzy_agent.learner.trials import validation_seeds
from fuzzy_agent.td import TDLearner

CHECK_SEEDS = list(range(500, 510))  # fixed training-range seeds for before/after checks


def made_up(**changes: object) -> IndividualResult:
    """Three trials: two reached the ball in 20 and 30 commands, one failed."""
    values: dict[str, object] = {
        "steps": 50,
        "successes": 2,
        "commands_to_ball": (20, 30),
        "returns": (0.5, 0.7, 0.1),
        "fitness_returns": (1.0, 2.0, 4.5),
        "abs_td_sum": 2.0,
        "critic_delta": (0.0,),
    }
    values.update(changes)
    return IndividualResult(**values)  # type: ignore[arg-type]


def test_every_fitness_formula_by_hand() -> None:
    result = made_up()
    # commands: the failure counts as 200 commands, (20 + 30 + 200) / 3
    assert result.mean_commands == pytest.approx(250 / 3)
    assert result.fitness("commands") == pytest.approx(-250 / 3)
    # return: the mean of the trials' discounted absorbing returns, (1 + 2 + 4.5) / 3
    assert result.fitness("return") == pytest.approx(2.5)
    # td: 1 / (mean |eps| + 1e-3) over all 50 steps, 1 / (2 / 50 + 0.001) = 1 / 0.041
    assert result.fitness("td") == pytest.approx(1 / 0.041)
    # a fall or time-out costs the same 200 whatever its length: only successes count
    assert made_up(steps=500).fitness("commands") == result.fitness("commands")
    fast = made_up(successes=3, commands_to_ball=(20, 30, 25))
    assert fast.fitness("commands") == pytest.approx(-25.0)
    with pytest.raises(ValueError, match="fitness kind must be one of"):
        result.fitness("speed")


def replayed_td_fitness(actor: FuzzyActor, seeds: tuple[int, ...]) -> float:
    """The paper's fitness recomputed outside the learner: its own env loop and critic copy."""
    critic = handcrafted_critic()
    td = TDLearner(FuzzyCritic(critic.inputs, critic.consequents.copy()), 0.1, 0.9, 0.7, "paper")
    env = gym.make(spec.ENV_ID)  # the default ending: same dynamics as the learner's trials
    errors: list[float] = []
    for seed in seeds:
        observation, _ = env.reset(seed=seed)
        td.reset()
        done = False
        while not done:
            following, _, terminated, truncated, info = env.step(actor.command(observation))
            errors.append(td.step(observation, info["reward_ball_size"], following, terminated))
            observation, done = following, terminated or truncated
    env.close()
    return 1.0 / (np.mean(np.abs(errors)) + 1e-3)


def test_the_td_fitness_runs_end_to_end(tmp_path: Path) -> None:
    config = LearnerConfig(
        fitness="td", generations=1, population=3, trials=2, init="handcrafted",
        budget_steps=None, seed=4, p_m=0.6, sigma_fraction=0.3,
    )  # fmt: skip
    result = train(config, tmp_path / "run")
    population = initial_population(config)
    expected = [
        replayed_td_fitness(handcrafted_actor().with_parameters(genes), trial_seeds(config, 0, i))
        for i, genes in enumerate(population)
    ]
    row = result.rows[0]
    assert row["best_fitness"] == pytest.approx(max(expected), rel=1e-12)
    assert row["mean_fitness"] == pytest.approx(np.mean(expected), rel=1e-12)
    assert len(set(expected)) == 3  # the three actors met the balls differently


def test_final_candidates_and_the_best_controller_rule_by_hand() -> None:
    archive = Archive(
        [
            {"genes": [1.0], "sum": 30.0, "count": 3},  # mean 10 (the champion)
            {"genes": [2.0], "sum": 24.0, "count": 2},  # mean 12
            {"genes": [3.0], "sum": 11.0, "count": 1},  # mean 11
            {"genes": [4.0], "sum": 9.0, "count": 1},  # mean 9
            {"genes": [5.0], "sum": 12.0, "count": 1},  # mean 12, later than [2.0]
        ]
    )
    chosen = final_candidates(archive, np.array([1.0]), 4)
    assert [c.tolist() for c in chosen] == [[1.0], [2.0], [5.0], [3.0]]
    assert len(final_candidates(archive, np.array([1.0]), 10)) == 5
    # a champion that is not among the best means still comes first: it is never lost
    assert final_candidates(archive, np.array([4.0]), 2)[0].tolist() == [4.0]
    # the highest validation fitness wins; on a tie the earlier candidate (the champion)
    assert pick_final([-30.0, -28.5, -29.0]) == 1
    assert pick_final([-25.0, -25.0, -26.0]) == 0
    with pytest.raises(ValueError, match="finite"):
        pick_final([np.nan])


def test_final_validation_picks_the_best_on_fresh_training_seeds(tmp_path: Path) -> None:
    config = LearnerConfig(
        fitness="commands", selection="rank", encoding="free", log_ball_size=True,
        generations=2, population=4, trials=1, init="handcrafted", budget_steps=None,
        final_candidates=3, validation_episodes=4, p_m=0.5, sigma_fraction=0.2, seed=2,
    )  # fmt: skip
    result = train(config, tmp_path / "run")
    validation = result.validation
    assert validation is not None and len(validation.candidates) == 3
    checkpoint = json.loads((tmp_path / "run" / "checkpoint.json").read_text())
    np.testing.assert_array_equal(validation.candidates[0], checkpoint["best_genes"])
    used = {s for g in range(2) for s in trial_seeds(config, g, 0)}
    assert validation.seeds == validation_seeds(config, 2)
    assert len(set(validation.seeds)) == 4 and not used & set(validation.seeds)
    assert max(validation.seeds) < EVAL_SEED_BASE
    template = handcrafted_actor()
    for k, genes in enumerate(validation.candidates):  # recomputed by the evaluation module
        episodes = evaluate_policy(
            as_policy(template.with_parameters(genes)), seeds=validation.seeds
        ).episodes
        commands = [e.commands_to_ball if e.success else 200 for e in episodes]
        assert validation.mean_commands[k] == pytest.approx(np.mean(commands))
    assert validation.chosen == int(np.argmax(validation.fitness))
    best = validation.candidates[validation.chosen]
    assert load_actor(tmp_path / "run" / "actor.json") == template.with_parameters(best)
    summary = json.loads((tmp_path / "run" / "result.json").read_text())
    assert summary["validation"]["chosen"] == validation.chosen


def slow_actor() -> FuzzyActor:
    """Handcrafted rules, but theta is 'Zero' up to 1.2 rad: it walks on past a ball to the side."""
    h = handcrafted_actor()
    theta = InputVariable.from_breakpoints("theta", -1.6, 1.6, THETA_SETS, (-1.3, -1.2, 1.2, 1.3))
    return FuzzyActor((theta, h.inputs[1]), h.output, h.rules)


def mean_commands(actor: FuzzyActor) -> float:
    episodes = evaluate_policy(as_policy(actor), seeds=CHECK_SEEDS).episodes
    return float(np.mean([e.commands_to_ball if e.success else 200 for e in episodes]))


def test_the_speed_fitness_makes_a_slow_start_faster(tmp_path: Path) -> None:
    start = save(slow_actor(), tmp_path / "slow.json")
    config = LearnerConfig(
        fitness="commands", selection="rank", encoding="free", generations=5, population=6,
        trials=1, budget_steps=None, init=str(start), p_m=0.5, sigma_fraction=0.3, elite=1,
        min_evaluations=1, seed=3,
    )  # fmt: skip
    result = train(config, tmp_path / "run")
    before, after = mean_commands(slow_actor()), mean_commands(result.best_actor)
    # deterministic (fixed seeds): 53.2 before (the handcrafted controller: 26.2)
    assert before > 50
    assert after < before - 15, (before, after)
    # and the generations did it, not the mutated copies of generation 0 alone
    template = handcrafted_actor()
    initial = [mean_commands(template.with_parameters(g)) for g in initial_population(config)]
    assert after < min(initial) - 3, (initial, after)
