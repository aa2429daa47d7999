"""Fitness formulas by hand, the TD fitness end to end, the final validation, speed learning."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401  (registers the env id)
from aibo_common import spec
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
    """Handcrafted rules, but theta is 'Zero' up to 1.55 rad: it walks on past a ball to the side."""
    h = handcrafted_actor()
    theta = InputVariable.from_breakpoints("theta", -1.6, 1.6, THETA_SETS, (-1.6, -1.55, 1.55, 1.6))
    return FuzzyActor((theta, h.inputs[1]), h.output, h.rules)


def mean_commands(actor: FuzzyActor) -> float:
    episodes = evaluate_policy(as_policy(actor), seeds=CHECK_SEEDS).episodes
    return float(np.mean([e.commands_to_ball if e.success else 200 for e in episodes]))


@pytest.mark.slow
def test_the_speed_fitness_makes_a_slow_start_faster(tmp_path: Path) -> None:
    start = save(slow_actor(), tmp_path / "slow.json")
    config = LearnerConfig(
        fitness="commands", selection="rank", encoding="free", generations=5, population=6,
        trials=1, budget_steps=None, init=str(start), p_m=0.5, sigma_fraction=0.3, elite=1,
        min_evaluations=1, seed=3,
    )  # fmt: skip
    result = train(config, tmp_path / "run")
    before, after = mean_commands(slow_actor()), mean_commands(result.best_actor)
    # deterministic (fixed seeds): 99.7 before, 27.7 after (the handcrafted controller: 26.1)
    assert before > 50
    assert after < before - 15, (before, after)
    # and the generations did it, not the mutated copies of generation 0 alone
    template = handcrafted_actor()
    initial = [mean_commands(template.with_parameters(g)) for g in initial_population(config)]
    assert after < min(initial) - 3, (initial, after)


# The tests below pin what mutation testing (docs/testing.md) found unchecked.


def test_td_fitness_of_a_short_or_empty_trial_by_hand() -> None:
    # one step with |eps| = 0.5: 1 / (0.5 / 1 + 0.001); no step at all: 1 / 0.001
    assert made_up(steps=1, abs_td_sum=0.5).fitness("td") == pytest.approx(1 / 0.501)
    assert made_up(steps=0, abs_td_sum=0.0).fitness("td") == pytest.approx(1000.0)
    assert made_up().trials == 3
    with pytest.raises(
        ValueError, match=r"^fitness kind must be one of \('td', 'return', 'commands'\), got 'x'$"
    ):
        made_up().fitness("x")


def test_archive_record_selects_the_champion_by_hand() -> None:
    archive = Archive()
    # Generation 0: [1] appears twice (counted once, with its first fitness), [2] once.
    champion = archive.record([[1.0], [2.0], [1.0]], [5.0, 3.0, 100.0], min_evaluations=2)
    assert archive.entries == [
        {"genes": [1.0], "sum": 5.0, "count": 1},
        {"genes": [2.0], "sum": 3.0, "count": 1},
    ]
    # nobody has 2 evaluations yet, so the need is capped at the most (1): mean 5 wins
    assert champion.genes.tolist() == [1.0] and champion.genes.dtype == np.float64
    assert (champion.mean_fitness, champion.evaluations) == (5.0, 1)
    # Generation 1: [2] re-evaluated (mean (3 + 7) / 2 = 5), newcomer [3] (mean 9, once).
    champion = archive.record([[2.0], [3.0]], [7.0, 9.0], min_evaluations=2)
    assert archive.entries[1] == {"genes": [2.0], "sum": 10.0, "count": 2}
    assert archive.entries[2] == {"genes": [3.0], "sum": 9.0, "count": 1}
    assert champion.genes.tolist() == [2.0]  # the only one with 2 evaluations
    assert (champion.mean_fitness, champion.evaluations) == (5.0, 2)
    # [1] (mean 5) is not in generation 2; [3] (now mean (9 + 1) / 2 = 5) ties [4] (5, once):
    # with one evaluation needed, the first in population order wins the tie.
    champion = archive.record([[4.0], [3.0]], [5.0, 1.0], min_evaluations=1)
    assert champion.genes.tolist() == [4.0] and champion.evaluations == 1
    champion = archive.record([[3.0], [4.0]], [5.0, 5.0], min_evaluations=1)
    assert champion.genes.tolist() == [3.0]  # (10 + 5) / 3 = 5 ties (5 + 5) / 2, first wins
    assert (champion.mean_fitness, champion.evaluations) == (5.0, 3)
    # a champion with a negative mean (the "commands" fitness) is still found
    negative = Archive().record([[0.0], [1.0]], [-30.0, -20.0], min_evaluations=1)
    assert negative.genes.tolist() == [1.0] and negative.mean_fitness == -20.0
    with pytest.raises(ValueError):
        Archive().record([[0.0], [1.0]], [-30.0], min_evaluations=1)  # a fitness missing
    # an archive entry with integer genes (as a hand-written or JSON archive may hold)
    # is the same individual as its float genes, and its champion's genes are float64
    resumed = Archive([{"genes": [1], "sum": 4.0, "count": 1}])
    champion = resumed.record([[1.0]], [6.0], min_evaluations=1)
    assert champion.genes.dtype == np.float64 and champion.genes.tolist() == [1.0]
    assert (champion.mean_fitness, champion.evaluations) == (5.0, 2)


def test_final_candidates_count_and_pick_final_refusals() -> None:
    archive = Archive(
        [
            {"genes": [1.0], "sum": 10.0, "count": 1},
            {"genes": [2.0], "sum": 8.0, "count": 1},
            {"genes": [3.0], "sum": 9.0, "count": 1},
        ]
    )
    only = final_candidates(archive, np.array([2.0]), 1)
    assert [c.tolist() for c in only] == [[2.0]] and only[0].dtype == np.float64
    two = final_candidates(archive, np.array([2.0]), 2)
    assert [c.tolist() for c in two] == [[2.0], [1.0]] and two[1].dtype == np.float64
    assert [c.tolist() for c in final_candidates(archive, np.array([2.0]), 0)] == [[2.0]]
    # means, not sums times counts: 30 / 3 = 10 ranks below 11 / 1 = 11; integer genes
    # (as JSON may store them) and an integer champion still give float64 gene vectors
    counted = Archive(
        [{"genes": [1], "sum": 30.0, "count": 3}, {"genes": [2], "sum": 11.0, "count": 1}]
    )
    chosen = final_candidates(counted, np.array([7]), 3)
    assert [c.tolist() for c in chosen] == [[7.0], [2.0], [1.0]]
    assert all(c.dtype == np.float64 for c in chosen)
    message = r"^scores must be a non-empty 1-D array of finite values, got array\("
    # a missing score (None) is NaN, refused like one, not a TypeError deep in NumPy
    for bad in ([], [[1.0, 2.0]], [1.0, np.inf], [-np.inf], [1.0, None]):
        with pytest.raises(ValueError, match=message):
            pick_final(bad)
    assert pick_final([-3.0]) == 0
    assert pick_final([1.0, 2.0, 3.0]) == 2


def test_trial_runner_reports_what_an_independent_replay_measures() -> None:
    """Steps, successes, commands, plain returns, |TD| and the critic's change, replayed."""
    from fuzzy_agent.learner.config import RETURN_FITNESS_GAMMA
    from fuzzy_agent.learner.trials import TrialRunner, TrialSetup, TrialTask

    actor, critic = slow_actor(), handcrafted_critic()
    # Two balls the slow actor reaches (a failed trial takes 200 commands: too slow for the
    # mutation loop; the failure's cost is checked by hand above).
    seeds = (11, 13)
    # "textbook", not the TD learner's default form: the runner must pass the setup's on.
    runner = TrialRunner(TrialSetup(actor, critic.inputs, 0.1, 0.9, 0.7, "textbook"))
    result = runner.run(TrialTask(tuple(actor.parameters), tuple(critic.consequents), seeds))
    runner.close()
    replay = FuzzyCritic(critic.inputs, critic.consequents.copy())
    td = TDLearner(replay, 0.1, 0.9, 0.7, "textbook")
    env = gym.make(spec.ENV_ID, episode_ending="absorbing", gamma=RETURN_FITNESS_GAMMA)
    lengths, totals, abs_td = [], [], 0.0
    for seed in seeds:
        observation, _ = env.reset(seed=seed)
        td.reset()
        length, total, done = 0, 0.0, False
        while not done:
            following, _, terminated, truncated, info = env.step(actor.command(observation))
            reward = info["reward_ball_size"]
            abs_td += abs(td.step(observation, reward, following, terminated))
            observation, done = following, terminated or truncated
            length, total = length + 1, total + reward
        lengths.append(length)
        totals.append(total)
    env.close()
    assert lengths[0] != lengths[1]
    assert result.steps == sum(lengths)
    assert result.successes == 2 and result.commands_to_ball == tuple(lengths)
    assert result.returns == pytest.approx(totals, rel=1e-12)
    assert result.abs_td_sum == pytest.approx(abs_td, rel=1e-12)
    delta = replay.consequents - critic.consequents
    assert np.abs(delta).max() > 0
    np.testing.assert_allclose(result.critic_delta, delta, rtol=1e-12, atol=1e-15)


def test_a_trial_out_of_commands_is_no_success_and_costs_200() -> None:
    from fuzzy_agent.learner.trials import TrialRunner, TrialSetup, TrialTask

    actor, critic = slow_actor(), handcrafted_critic()
    runner = TrialRunner(TrialSetup(actor, critic.inputs, 0.1, 0.9, 0.7, "paper"))
    # ball 12: the slow actor walks past it until its 200 commands are spent (no fall)
    result = runner.run(TrialTask(tuple(actor.parameters), tuple(critic.consequents), (12,)))
    runner.close()
    assert result.steps == spec.MAX_EPISODE_STEPS
    assert result.successes == 0 and result.commands_to_ball == ()
    assert result.fitness("commands") == -200.0
