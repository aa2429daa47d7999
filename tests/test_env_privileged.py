"""The privileged observation mode and the privileged reference controllers."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
from gymnasium.utils.env_checker import check_env

import envs
from aibo_common import spec
from envs import AiboApproachBallEnv
from envs.evaluation import evaluate_policy
from envs.scripted import (
    BEARING_ARC_ANGLE,
    BEARING_TURN_ANGLE,
    UNSEEN_PAN,
    bearing_policy,
    with_search_oracle,
)


def test_privileged_mode_shows_the_true_bearing_and_distance() -> None:
    env = gym.make(envs.ENV_ID, observation_mode="privileged")
    check_env(env.unwrapped, skip_render_check=True)
    observation, info = env.reset(seed=3)
    for _ in range(5):
        assert observation.shape == (4,) and observation.dtype == np.float32
        assert env.observation_space.contains(observation)
        assert observation[2] == np.float32(info["ball_bearing"])
        assert observation[3] == np.float32(info["ball_distance"])
        assert observation[1] == info["ball_pixels"]  # the state part is the state mode's
        observation, *_, info = env.step(spec.LEFT_TURN)
    assert env.observation_space.high[2] == np.float32(math.pi)


def test_bearing_policy_turns_arcs_and_walks_by_the_true_bearing() -> None:
    def command(bearing: float) -> int:
        return bearing_policy(np.array([0.0, 0.0, bearing, 1.0], dtype=np.float32))

    assert command(BEARING_TURN_ANGLE + 0.01) == spec.LEFT_TURN
    assert command(-(BEARING_TURN_ANGLE + 0.01)) == spec.RIGHT_TURN
    assert command(BEARING_ARC_ANGLE + 0.01) == spec.LEFT_FORWARD
    assert command(-(BEARING_ARC_ANGLE + 0.01)) == spec.RIGHT_FORWARD
    assert command(0.0) == spec.FORWARD


def test_search_oracle_turns_toward_the_ball_until_it_is_seen() -> None:
    calls: list[tuple[float, ...]] = []

    def base(observation: np.ndarray) -> int:
        calls.append(tuple(observation))
        return spec.FORWARD

    oracle = with_search_oracle(base)
    unseen_right = np.array([0.0, 0.0, -2.0, 1.0], dtype=np.float32)
    assert oracle(unseen_right) == spec.RIGHT_TURN and not calls
    assert oracle(np.array([UNSEEN_PAN / 2, 0, 2.0, 1], dtype=np.float32)) == spec.LEFT_TURN
    # Seen once (the head holds a pan angle) or in view: the base policy on [theta, d].
    assert oracle(np.array([0.3, 0.0, -2.0, 1.0], dtype=np.float32)) == spec.FORWARD
    assert oracle(np.array([0.0, 40.0, -2.0, 1.0], dtype=np.float32)) == spec.FORWARD
    assert calls == [(np.float32(0.3), 0.0), (0.0, 40.0)]
    # The edges: one pixel is a sighting; |theta| = UNSEEN_PAN is a held angle; a bearing
    # of exactly 0 turns left.
    calls.clear()
    assert oracle(np.array([0.0, 1.0, -2.0, 1.0], dtype=np.float32)) == spec.FORWARD
    assert oracle(np.array([UNSEEN_PAN, 0.0, -2.0, 1.0], dtype=np.float64)) == spec.FORWARD
    assert len(calls) == 2
    assert oracle(np.array([0.0, 0.0, 0.0, 1.0], dtype=np.float32)) == spec.LEFT_TURN


def test_the_privileged_references_beat_what_the_observation_allows() -> None:
    from fuzzy_agent import handcrafted_actor
    from fuzzy_agent.learner import as_policy

    kwargs = {"observation_mode": "privileged"}
    handcrafted = evaluate_policy(as_policy(handcrafted_actor()), n_episodes=20)
    oracle = evaluate_policy(
        with_search_oracle(as_policy(handcrafted_actor())), n_episodes=20, env_kwargs=kwargs
    )
    bearing = evaluate_policy(bearing_policy, n_episodes=20, env_kwargs=kwargs)
    assert handcrafted.success_rate == oracle.success_rate == bearing.success_rate == 1.0
    # Same episodes: knowing the search direction saves commands, full state saves more.
    assert bearing.mean_commands_to_ball < oracle.mean_commands_to_ball
    assert oracle.mean_commands_to_ball < handcrafted.mean_commands_to_ball - 1.5


def test_the_true_distance_is_bounded_by_the_fields_diagonal() -> None:
    env = AiboApproachBallEnv(observation_mode="privileged")
    half = env.field.half_size
    np.testing.assert_allclose(env.observation_space.low[2:], [-np.pi, 0.0], rtol=1e-7)
    np.testing.assert_allclose(env.observation_space.high[2:], [np.pi, 2.0 * np.sqrt(2.0) * half],
                               rtol=1e-7)  # fmt: skip
    assert env.observation_space.dtype == np.float32
