r"""Recorded episodes for critic learning (assignment 2): states, rewards, and how each ended.

A :class:`Trajectory` holds the states :math:`S_0 .. S_T` of one episode, the rewards
:math:`r_0 .. r_{T-1}` and whether :math:`S_T` is a true termination (the ball reached,
the robot fell) or a time-limit truncation. :func:`discounted_returns` gives the
returns :math:`G_t = \sum_{k \ge t} \gamma^{k-t} r_k` a critic should predict (exact for a
terminated episode; a truncated one is cut short, so the grader does not score it).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

import envs

__all__ = ["Trajectory", "collect_trajectories", "discounted_returns"]


@dataclass(frozen=True)
class Trajectory:
    """One recorded episode.

    Attributes:
        states: ``(T + 1, 2)`` float64, the observations ``[theta, d]`` from reset on.
        rewards: ``(T,)`` float64, the reward of each command.
        terminated: Whether ``states[-1]`` is a true termination (else a truncation).
    """

    states: NDArray[np.float64]
    rewards: NDArray[np.float64]
    terminated: bool

    def __post_init__(self) -> None:
        if self.states.ndim != 2 or self.states.shape[1] != 2:
            raise ValueError(f"states must have shape (T + 1, 2), got {self.states.shape}")
        if self.rewards.shape != (self.states.shape[0] - 1,):
            raise ValueError(
                f"{self.states.shape[0]} states need {self.states.shape[0] - 1} rewards, "
                f"got shape {self.rewards.shape}"
            )

    @property
    def length(self) -> int:
        """Commands ``T`` in the episode."""
        return int(self.rewards.size)


def collect_trajectories(
    policy: Callable[[NDArray[np.float32]], Any],
    seeds: Sequence[int],
    env_kwargs: dict[str, Any] | None = None,
) -> list[Trajectory]:
    """Record one episode of ``policy`` per reset seed.

    Args:
        policy: Observation -> command index.
        seeds: One reset seed per episode.
        env_kwargs: ``gym.make`` keyword arguments.

    Returns:
        The trajectories, in seed order.
    """
    env = gym.make(envs.ENV_ID, **(env_kwargs or {}))
    trajectories = []
    try:
        for seed in seeds:
            observation, _ = env.reset(seed=int(seed))
            states, rewards = [observation], []
            while True:
                observation, reward, terminated, truncated, _ = env.step(policy(observation))
                states.append(observation)
                rewards.append(float(reward))
                if terminated or truncated:
                    break
            trajectories.append(
                Trajectory(np.array(states, dtype=np.float64), np.array(rewards), bool(terminated))
            )
    finally:
        env.close()
    return trajectories


def discounted_returns(trajectory: Trajectory, gamma: float) -> NDArray[np.float64]:
    r"""The returns :math:`G_t = r_t + \gamma G_{t+1}` of ``states[:-1]`` (:math:`G_T = 0`).

    Args:
        trajectory: A recorded episode.
        gamma: Discount in ``[0, 1]``.

    Returns:
        ``(T,)`` float64.
    """
    if not 0.0 <= gamma <= 1.0:
        raise ValueError(f"gamma must be in [0, 1], got {gamma!r}")
    returns = np.zeros(trajectory.length)
    following = 0.0
    for t in range(trajectory.length - 1, -1, -1):
        following = trajectory.rewards[t] + gamma * following
        returns[t] = following
    return returns
