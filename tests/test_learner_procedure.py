"""The AHC + GA procedure on the real env: learning, determinism, workers, resume, errors."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from envs.evaluation import EVAL_SEED_BASE, evaluate_policy
from fuzzy_agent import FuzzyActor, FuzzyCritic, InputVariable, handcrafted_actor, load_actor, save
from fuzzy_agent.handcrafted import THETA_SETS
from fuzzy_agent.learner import (
    ADDED_FIELDS,
    OPTIMIZER_KINDS,
    CheckpointError,
    LearnerConfig,
    as_policy,
    handcrafted_critic,
    train,
    trial_seeds,
)

TINY = {"population": 4, "trials": 1, "budget_steps": None, "init": "handcrafted"}
CHECK_SEEDS = list(range(500, 510))  # fixed training-range seeds for before/after checks


def bad_actor() -> FuzzyActor:
    """Handcrafted rules, but theta is 'Right' almost everywhere: it always veers right."""
    h = handcrafted_actor()
    theta = InputVariable.from_breakpoints("theta", -1.6, 1.6, THETA_SETS, (1.58, 1.59, 1.595, 1.6))
    return FuzzyActor((theta, h.inputs[1]), h.output, h.rules)


def without_wall_time(rows: Any) -> list[dict[str, Any]]:
    return [{k: v for k, v in row.items() if k != "wall_time"} for row in rows]


def checkpoint_core(run_dir: Path) -> dict[str, Any]:
    data = json.loads((run_dir / "checkpoint.json").read_text())
    data.pop("wall_time")
    data.pop("checksum")  # it covers the wall time (and is checked on reading)
    data["rows"] = without_wall_time(data["rows"])
    for key in ("generations", "budget_steps", "patience", "workers"):
        data["config"].pop(key)
    return data


@pytest.mark.slow
def test_learning_improves_a_bad_start(tmp_path: Path) -> None:
    start = save(bad_actor(), tmp_path / "bad.json")
    config = LearnerConfig(
        generations=5,
        population=6,
        trials=1,
        budget_steps=None,
        init=str(start),
        p_m=0.5,
        sigma_fraction=0.3,
        elite=1,
        min_evaluations=1,
        seed=3,
    )
    result = train(config, tmp_path / "run")
    first, last = result.rows[0], result.rows[-1]
    before = evaluate_policy(as_policy(bad_actor()), seeds=CHECK_SEEDS)
    after = evaluate_policy(as_policy(result.best_actor), seeds=CHECK_SEEDS)
    # deterministic (fixed seeds); margins far beyond the noise of 10 episodes
    assert before.success_rate <= 0.3
    assert after.success_rate >= before.success_rate + 0.4
    # the population as a whole got better: mean trial fitness more than doubled
    assert min(row["mean_fitness"] for row in result.rows[-2:]) > 2 * first["mean_fitness"]
    assert last["best_so_far_fitness"] > first["best_fitness"]
    assert result.best_actor != bad_actor()


@pytest.mark.parametrize("optimizer", OPTIMIZER_KINDS)
@pytest.mark.slow
def test_same_seed_same_run_and_workers_do_not_matter(tmp_path: Path, optimizer: str) -> None:
    tiny = {**TINY, "optimizer": optimizer}
    one = train(LearnerConfig(generations=2, seed=5, workers=1, **tiny), tmp_path / "w1")
    two = train(LearnerConfig(generations=2, seed=5, workers=2, **tiny), tmp_path / "w2")
    assert without_wall_time(one.rows) == without_wall_time(two.rows)
    assert checkpoint_core(tmp_path / "w1") == checkpoint_core(tmp_path / "w2")
    # The run is the optimiser it was configured with (the table's, not a default).
    core = checkpoint_core(tmp_path / "w1")
    assert core["optimizer"]["kind"] == core["config"]["optimizer"] == optimizer
    assert one.best_actor == two.best_actor and one.critic == two.critic
    other = train(LearnerConfig(generations=2, seed=6, workers=1, **tiny), tmp_path / "s6")
    evaluated = [
        [e["genes"] for e in checkpoint_core(tmp_path / d)["archive"]] for d in ("s6", "w1")
    ]
    assert evaluated[0] != evaluated[1]
    assert without_wall_time(other.rows) != without_wall_time(one.rows)
    # the critic learned from the trials
    assert not np.array_equal(one.critic.consequents, handcrafted_critic().consequents)


class Stop(Exception):
    pass


@pytest.mark.parametrize("optimizer", OPTIMIZER_KINDS)
@pytest.mark.slow
def test_resume_equals_uninterrupted_run(tmp_path: Path, optimizer: str) -> None:
    tiny = {**TINY, "optimizer": optimizer}
    full = train(LearnerConfig(generations=4, seed=2, **tiny), tmp_path / "full")
    # (a) a shorter run extended: 2 generations, then resume to 4
    train(LearnerConfig(generations=2, seed=2, **tiny), tmp_path / "extended")
    extended = train(
        LearnerConfig(generations=4, seed=2, **tiny), tmp_path / "extended", resume=True
    )
    # (b) a killed run: stopped after its second generation's checkpoint, then resumed

    def kill_after_two(row: dict[str, Any], best: FuzzyActor) -> None:
        assert isinstance(best, FuzzyActor)
        if row["generation"] == 1:
            raise Stop

    with pytest.raises(Stop):
        train(
            LearnerConfig(generations=4, seed=2, **tiny),
            tmp_path / "killed",
            callback=kill_after_two,
        )
    assert len(json.loads((tmp_path / "killed" / "checkpoint.json").read_text())["rows"]) == 2
    killed = train(LearnerConfig(generations=4, seed=2, **tiny), tmp_path / "killed", resume=True)
    for other, name in ((extended, "extended"), (killed, "killed")):
        assert without_wall_time(other.rows) == without_wall_time(full.rows)
        assert checkpoint_core(tmp_path / name) == checkpoint_core(tmp_path / "full")
        assert other.best_actor == full.best_actor and other.critic == full.critic
        assert other.env_steps == full.env_steps
        assert (tmp_path / name / "actor.json").read_text() == (
            tmp_path / "full" / "actor.json"
        ).read_text()


@pytest.mark.slow
def test_checkpoint_errors_are_clear(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    config = LearnerConfig(generations=1, seed=0, **TINY)
    with pytest.raises(CheckpointError, match="no checkpoint"):
        train(config, run_dir, resume=True)
    train(config, run_dir)
    with pytest.raises(CheckpointError, match="already holds a run"):
        train(config, run_dir)
    with pytest.raises(CheckpointError, match=r"different run \(seed: checkpoint 0 vs now 1"):
        train(LearnerConfig(generations=2, seed=1, **TINY), run_dir, resume=True)
    saved = json.loads((run_dir / "checkpoint.json").read_text())
    (run_dir / "checkpoint.json").write_text(json.dumps({**saved, "version": 1}))
    with pytest.raises(CheckpointError, match="has version 1; this code reads version 2"):
        train(config, run_dir, resume=True)
    (run_dir / "checkpoint.json").write_text('{"format": "fuzzy_agent.ahc_checkpoint", "vers')
    with pytest.raises(CheckpointError, match="corrupted"):
        train(config, run_dir, resume=True)
    data = json.loads((tmp_path / "run" / "config.json").read_text())
    assert data["seed"] == 0


def test_a_checkpoint_from_before_the_speed_options_resumes(tmp_path: Path) -> None:
    """Version-2 checkpoints written before the selection/encoding/validation fields."""
    # What those runs were: the fields' values before they existed (not today's defaults).
    legacy = {**TINY, **ADDED_FIELDS, "fitness": "return"}
    config = LearnerConfig(generations=1, seed=0, **legacy)
    train(config, tmp_path / "old")
    path = tmp_path / "old" / "checkpoint.json"
    data = json.loads(path.read_text())
    for key in ADDED_FIELDS:
        del data["config"][key]
    for key in ("selection", "tournament_size", "encoding"):
        del data["optimizer"]["settings"][key]
    del data["checksum"]  # such checkpoints had none either
    path.write_text(json.dumps(data))
    resumed = train(LearnerConfig(generations=2, seed=0, **legacy), tmp_path / "old", resume=True)
    fresh = train(LearnerConfig(generations=2, seed=0, **legacy), tmp_path / "new")
    assert without_wall_time(resumed.rows) == without_wall_time(fresh.rows)
    with pytest.raises(CheckpointError, match="selection: checkpoint 'roulette' vs now 'rank'"):
        train(
            LearnerConfig(generations=3, seed=0, **{**legacy, "selection": "rank"}),
            tmp_path / "old",
            resume=True,
        )


@pytest.mark.slow
def test_budget_is_never_exceeded(tmp_path: Path) -> None:
    config = LearnerConfig(
        generations=50, seed=0, population=2, elite=1, trials=1, budget_steps=1000
    )
    result = train(config, tmp_path / "run")
    assert result.stop_reason == "budget"
    assert 0 < result.env_steps <= 1000
    assert result.env_steps + config.generation_worst_case > 1000


def test_training_seeds_are_below_the_evaluation_seeds() -> None:
    shared = LearnerConfig(seed=9, trials=3)
    own = LearnerConfig(seed=9, trials=3, shared_trials=False)
    seeds = [s for g in range(5) for i in range(4) for s in trial_seeds(own, g, i)]
    # 60 distinct seeds spread over the whole training range, none an evaluation seed
    assert len(set(seeds)) == len(seeds) == 60
    assert max(seeds) < EVAL_SEED_BASE and max(seeds) > EVAL_SEED_BASE // 2
    assert trial_seeds(shared, 0, 0) == trial_seeds(shared, 0, 3) != trial_seeds(shared, 1, 0)
    assert trial_seeds(own, 0, 0) != trial_seeds(own, 0, 3)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"population": 1}, "population must be >= 2, got 1"),
        ({"p_c": 1.5}, r"p_c must be a probability in \[0, 1\], got 1.5"),
        ({"p_m": -0.1}, "p_m must be a probability"),
        ({"budget_steps": -5}, "budget_steps must be >= 1, got -5"),
        ({"budget_steps": 100}, "cannot fit one generation"),
        ({"fitness": "reward"}, r"fitness must be one of \('td', 'return', 'commands'\), got"),
        ({"selection": "best"}, r"selection must be one of \('roulette', 'rank', 'tournament'\)"),
        ({"encoding": "binary"}, r"encoding must be one of \('paper', 'free'\), got 'binary'"),
        ({"encoding": "paper"}, "log_ball_size needs encoding 'free'"),
        ({"selection": "roulette"}, "selection 'roulette' needs a positive fitness"),
        ({"tournament_size": 0}, "tournament_size must be >= 1, got 0"),
        ({"final_candidates": -1}, "final_candidates must be >= 0, got -1"),
        ({"validation_episodes": 0}, "validation_episodes must be >= 1, got 0"),
        ({"td_form": "sutton"}, "td_form must be one of"),
        ({"init": "nowhere.json"}, "init must be one of"),
        ({"elite": 10}, "elite must be < population"),
        ({"gamma": 2.0}, "gamma"),
        ({"generations": 0}, "generations must be >= 1"),
        ({"workers": 0}, "workers must be >= 1"),
        ({"trials": 1.5}, "trials must be an integer"),
        ({"optimizer": "pso"}, r"optimizer must be one of \('ga', 'cmaes'\), got 'pso'"),
        ({"optimizer": "cmaes", "population": 2}, "population must be >= 3 with CMA-ES, got 2"),
        ({"cmaes_sigma0": 0.0}, r"cmaes_sigma0 must be in \(0, 1\], got 0.0"),
    ],
)
def test_bad_config_values_are_named(kwargs: dict[str, Any], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        LearnerConfig(**kwargs)


def test_init_from_a_file_keeps_it_and_rejects_other_rules(tmp_path: Path) -> None:
    from fuzzy_agent.learner import initial_population

    start = save(bad_actor(), tmp_path / "bad.json")
    population = initial_population(LearnerConfig.paper(init=str(start), population=5, seed=1))
    np.testing.assert_array_equal(population[0], bad_actor().parameters)
    assert population.shape == (5, 24) and not np.array_equal(population[1], population[0])
    other = handcrafted_actor().with_rules(np.zeros((3, 3), dtype=int))
    path = save(other, tmp_path / "other.json")
    with pytest.raises(ValueError, match="must have the template's rules"):
        initial_population(LearnerConfig(init=str(path)))


@pytest.mark.slow
def test_a_template_with_other_set_counts_is_learned(tmp_path: Path) -> None:
    h = handcrafted_actor()
    theta = InputVariable.from_breakpoints("theta", -1.6, 1.6, ("Right", "Left"), (-0.3, 0.3))
    output = h.output
    rules = np.array([[output.index_of("right_turn")] * 3, [output.index_of("left_turn")] * 3])
    template = FuzzyActor((theta, h.inputs[1]), output, rules)
    with pytest.raises(ValueError, match="handcrafted_critic needs 3 x 3 sets, got 2 x 3"):
        train(
            LearnerConfig(generations=1, seed=0, **TINY), tmp_path / "no_critic", template=template
        )
    critic = FuzzyCritic.constant(template.inputs, 0.05)
    config = LearnerConfig(generations=2, seed=0, **TINY)
    result = train(config, tmp_path / "run", template=template, critic=critic)
    saved = load_actor(result.best_actor_path)
    assert [v.n_sets for v in saved.inputs] == [2, 3] and saved.rules == template.rules
    assert result.critic.n_rules == 6
    with pytest.raises(CheckpointError, match="its template differs"):
        train(config, tmp_path / "run", resume=True)  # the default template is another run


def test_return_fitness_is_the_envs_absorbing_return() -> None:
    """The fitness equals the absorbing return re-derived on the "terminate" env."""
    import gymnasium as gym

    from aibo_common import spec
    from fuzzy_agent.learner.trials import TrialRunner, TrialSetup, TrialTask

    actor, critic = handcrafted_actor(), handcrafted_critic()
    setup = TrialSetup(actor, critic.inputs, 0.1, 0.9, 0.7, "paper")
    seeds = (11, 12, 13, 14)
    runner = TrialRunner(setup)
    result = runner.run(TrialTask(tuple(actor.parameters), tuple(critic.consequents), seeds))
    runner.close()
    env = gym.make(spec.ENV_ID, episode_ending="terminate")
    gamma = spec.DEFAULT_GAMMA
    for seed, fitness in zip(seeds, result.fitness_returns, strict=True):
        observation, _ = env.reset(seed=seed)
        score, discount, done = 0.0, 1.0, False
        while not done:
            observation, reward, terminated, truncated, info = env.step(actor.command(observation))
            score += discount * float(reward)
            discount *= gamma
            done = terminated or truncated
        assert info["is_success"] and not info["fell"]  # every trial pays the bonus
        # The goal step pays the goal size's absorbing value instead of its own reward.
        goal_value = env.unwrapped.goal_ball_pixels / spec.CAMERA_PIXELS / (1.0 - gamma)
        score += discount / gamma * (goal_value - float(reward))
        assert fitness == pytest.approx(score, rel=1e-15, abs=0.0)
    env.close()
    assert result.successes == len(seeds)
