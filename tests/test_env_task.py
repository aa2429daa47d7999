"""The task works: the gait does what it claims, never falls, and the ball can be reached."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import envs
from envs import constants as C
from envs.gait_table import measure_gait

FORWARD_TOLERANCE_M = 0.01
YAW_TOLERANCE_DEG = 1.5
"""Documented tolerance of the gait table: mean effect within these of the nominal."""


@pytest.fixture(scope="module")
def gait_table():  # noqa: ANN201
    return measure_gait(n_commands=2000, seed=0)


def test_gait_table_holds(gait_table) -> None:  # noqa: ANN001
    assert gait_table.counts.min() > 300
    np.testing.assert_allclose(
        gait_table.mean[:, 0], C.NOMINAL_DISPLACEMENT[:, 0], atol=FORWARD_TOLERANCE_M
    )
    np.testing.assert_allclose(
        gait_table.mean[:, 2], C.NOMINAL_DISPLACEMENT[:, 2], atol=YAW_TOLERANCE_DEG
    )
    assert np.all(np.abs(gait_table.mean[:, 1]) < 0.012)  # no command walks sideways
    assert np.all(gait_table.std[:, 2] < 2.0)  # repeatable, start-stop cycles


def test_no_falls_in_2000_random_commands(gait_table) -> None:  # noqa: ANN001
    assert gait_table.falls == 0
    assert gait_table.max_tilt_deg < 15.0


def test_no_falls_under_domain_randomisation() -> None:
    table = measure_gait(n_commands=2000, seed=1, randomize_dynamics=True)
    assert table.falls == 0
    np.testing.assert_allclose(table.mean[:, 2], C.NOMINAL_DISPLACEMENT[:, 2], atol=3.0)


def test_no_falls_at_the_fine_timestep() -> None:
    table = measure_gait(n_commands=500, seed=2, physics_timestep=0.0025)
    assert table.falls == 0
    np.testing.assert_allclose(table.mean[:, 2], C.NOMINAL_DISPLACEMENT[:, 2], atol=2.0)


def greedy_action(observation: np.ndarray, last_side: float) -> int:
    """Turn toward theta when large, arc when medium, forward when small; search when lost."""
    theta, pixels = float(observation[0]), float(observation[1])
    if pixels <= 0:
        return 3 if last_side >= 0 else 4
    if abs(theta) > 0.35:
        return 3 if theta > 0 else 4
    if abs(theta) > 0.12:
        return 1 if theta > 0 else 2
    return 0


def test_greedy_policy_on_observation_alone_reaches_the_ball() -> None:
    env = gym.make(envs.ENV_ID)
    successes, commands = 0, []
    for episode in range(50):
        obs, _ = env.reset(seed=episode)
        while True:
            # The pan angle holds where the ball was last seen: its sign is the side.
            obs, _, terminated, truncated, info = env.step(greedy_action(obs, obs[0]))
            if terminated or truncated:
                break
        successes += info["is_success"]
        if info["is_success"]:
            commands.append(info["commands_to_success"])
    assert successes >= 48  # >= 95 % of 50
    assert 10 < np.mean(commands) < 60
