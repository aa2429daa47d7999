"""The remembering fuzzy controller (fuzzy_agent.memory, issue 26): rules, FLL, policy, learning."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import envs
from aibo_common.spec import FORWARD, LEFT_FORWARD, LEFT_TURN, RIGHT_FORWARD, RIGHT_TURN
from envs.evaluation import evaluate_policy, evaluation_seeds
from envs.memory import MemoryPolicy, SightingMemory
from fuzzy_agent import handcrafted_actor, to_fll
from fuzzy_agent.handcrafted import (
    LOST_BREAKPOINTS,
    REMEMBERING_RULES,
    RULES,
    remembering_actor,
    remembering_critic,
)
from fuzzy_agent.io import load_actor
from fuzzy_agent.learner import LearnerConfig, train
from fuzzy_agent.memory import LOST_LIMIT, MEMORY_INPUT, memory_state, remembers
from fuzzy_agent.policy import as_policy, load_policy

TWIN = envs.KINEMATIC_ENV_ID


def test_the_rules_are_the_handcrafted_ones_plus_a_lost_long_column() -> None:
    actor = remembering_actor()
    assert remembers(actor) and not remembers(handcrafted_actor())
    assert [v.name for v in actor.inputs] == ["theta", MEMORY_INPUT]
    assert actor.inputs[1].set_names == ("LostLong", "Small", "Middle", "Large")
    assert tuple(row[1:] for row in REMEMBERING_RULES) == RULES
    lines = actor.describe_rules()
    assert "if theta is Zero and d_or_lost is LostLong then command is forward" in lines
    assert "if theta is Left and d_or_lost is LostLong then command is left_forward" in lines
    assert "if theta is Right and d_or_lost is LostLong then command is right_forward" in lines
    assert actor.inputs[1].minimum == -LOST_LIMIT
    np.testing.assert_array_equal(actor.inputs[1].quadruples[0], [-LOST_LIMIT, -LOST_LIMIT,
                                                                  *LOST_BREAKPOINTS])  # fmt: skip
    critic = remembering_critic()
    assert critic.consequents.shape == (12,) and critic.consequents[4] < critic.consequents[5]


def test_it_commands_what_the_handcrafted_controller_does_while_the_ball_is_seen() -> None:
    actor, handcrafted = remembering_actor(), handcrafted_actor()
    rng = np.random.default_rng(26)
    theta = rng.uniform(-1.6, 1.6, 4000)
    size = np.concatenate([np.zeros(1000), rng.uniform(0, 5, 1000), rng.uniform(0, 5280, 2000)])
    states = np.stack([theta, size], axis=1)
    np.testing.assert_array_equal(actor.command_batch(states), handcrafted.command_batch(states))


def test_lost_for_long_it_walks_on_toward_the_side_last_seen() -> None:
    policy = as_policy(remembering_actor())
    assert isinstance(policy, MemoryPolicy)
    for theta, walk in ((0.0, FORWARD), (0.8, LEFT_FORWARD), (-0.8, RIGHT_FORWARD)):
        policy.reset()
        commands = [policy(np.array([theta, 0.0], dtype=np.float32)) for _ in range(25)]
        search = LEFT_TURN if theta >= 0 else RIGHT_TURN
        assert set(commands[:15]) == {search}  # up to a full turn: the handcrafted search
        assert set(commands[19:]) == {walk}, commands  # then it walks on, arcing toward theta


def test_memory_state_is_the_ball_size_or_minus_the_commands_since_the_sighting() -> None:
    memory = SightingMemory()
    assert memory_state(memory.reset([0.0, 0.0])) == (0.0, 0.0)
    assert memory_state(memory.step(LEFT_TURN, [0.0, 0.0])) == (0.0, -1.0)
    assert memory_state(memory.step(LEFT_TURN, [0.4, 12.0])) == pytest.approx((0.4, 12.0))
    for _ in range(40):
        state = memory_state(memory.step(FORWARD, [0.4, 0.0]))
    assert state == pytest.approx((0.4, -LOST_LIMIT))  # clamped at the axis' end


def test_its_fll_export_matches_fuzzylite() -> None:
    saved = np.geterr()
    fl = pytest.importorskip("fuzzylite")
    np.seterr(**saved)
    actor = remembering_actor()
    theta = np.concatenate([actor.inputs[0].quadruples.ravel(), np.linspace(-1.7, 1.7, 41)])
    size = np.concatenate([actor.inputs[1].quadruples.ravel(), [-40, -16, -1, 1, 2, 500, 6000],
                           np.linspace(-30, 5280, 37)])  # fmt: skip
    states = np.stack(np.meshgrid(theta, size), axis=-1).reshape(-1, 2)
    engine = fl.FllImporter().from_string(to_fll(actor))
    engine.input_values = states
    with np.errstate(divide="ignore", invalid="ignore"):
        engine.process()
    np.testing.assert_allclose(actor.crisp_batch(states), engine.output_values[:, 0],
                               rtol=0, atol=1e-12)  # fmt: skip


def test_on_the_twin_it_plays_the_handcrafted_episodes() -> None:
    """The handcrafted controller never loses the ball for a full turn, so the two agree."""
    seeds = evaluation_seeds(15)
    remembering = evaluate_policy(as_policy(remembering_actor()), seeds=seeds, env_id=TWIN)
    handcrafted = evaluate_policy(as_policy(handcrafted_actor()), seeds=seeds, env_id=TWIN)
    assert remembering.episodes == handcrafted.episodes


@pytest.mark.parametrize("optimizer", ["ga", "cmaes"])
def test_the_ga_and_cma_es_learn_its_breakpoints(optimizer: str, tmp_path: Path) -> None:
    config = LearnerConfig(controller="remembering", optimizer=optimizer, population=4,
                           trials=2, generations=2, budget_steps=None, env_id=TWIN,
                           final_candidates=2, validation_episodes=2, min_evaluations=1,
                           elite=1)  # fmt: skip
    result = train(config, tmp_path)
    learned = load_actor(result.best_actor_path)
    assert remembers(learned) and learned.rules == remembering_actor().rules
    assert not np.array_equal(learned.parameters, remembering_actor().parameters)  # from random
    policy = load_policy(result.best_actor_path)
    assert isinstance(policy, MemoryPolicy)
    env = gym.make(TWIN)
    observation, _ = env.reset(seed=0)
    assert 0 <= policy(observation) < 5
    env.close()


def test_a_bad_controller_name_is_refused() -> None:
    with pytest.raises(ValueError, match=r"controller must be one of \('handcrafted', "
                       r"'remembering'\), got 'forgetful'"):  # fmt: skip
        LearnerConfig(controller="forgetful")  # type: ignore[arg-type]


def test_a_checkpoint_from_before_the_controller_field_resumes_as_handcrafted(
    tmp_path: Path,
) -> None:
    import json
    import warnings

    from fuzzy_agent.learner import ADDED_FIELDS, CheckpointError

    assert ADDED_FIELDS["controller"] == "handcrafted"
    tiny = dict(population=3, trials=1, budget_steps=None, env_id=TWIN, final_candidates=0,
                min_evaluations=1, elite=1)  # fmt: skip
    train(LearnerConfig(generations=1, **tiny), tmp_path / "old")
    path = tmp_path / "old" / "checkpoint.json"
    data = json.loads(path.read_text())
    del data["config"]["controller"], data["checksum"]  # as written before the field
    path.write_text(json.dumps(data))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the edited file has no checksum to verify
        resumed = train(LearnerConfig(generations=2, **tiny), tmp_path / "old", resume=True)
    assert len(resumed.rows) == 2
    with pytest.raises(CheckpointError, match="controller: checkpoint 'handcrafted' vs now"):
        train(LearnerConfig(generations=3, controller="remembering", **tiny), tmp_path / "old",
              resume=True)  # fmt: skip
