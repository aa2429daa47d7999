r"""The deep-RL baselines' training wrappers: a fixed observation scaling, a reward scale.

The env observes ``[theta, d]``: the head pan angle in rad on
``[-PAN_LIMIT, PAN_LIMIT]`` and the ball's size in pixels on ``[0, P]`` (``P`` the camera's
pixel count, :data:`aibo_common.spec.CAMERA_PIXELS` for the shipped model), a very skewed axis
(about 7 px at 2-3 m, 2000 px at the ball). Networks see instead

.. math::

    \left[\frac{\theta}{\theta_{\max}},\ \frac{\log(1 + d)}{\log(1 + P)}\right]
    \in [-1, 1] \times [0, 1],

where :math:`\theta_{\max}` and :math:`P` are the upper bounds of the env's observation
space (:class:`ScaleObservation` reads them from the wrapped env, so a scene with another
camera resolution scales right).

The memory observation of :mod:`envs.memory` (``[theta, d, seen_theta, seen_d]`` and a count
of each command since the last sighting) is scaled the same way: both angles as
``theta``, both sizes as ``d``, and each count :math:`n` as
:math:`\log(1 + n) / \log(1 + n_{\max})` with :math:`n_{\max}` =
:data:`aibo_common.spec.MEMORY_COUNT_LIMIT` (:func:`scale_memory_observation`).

A fixed transform was chosen over ``VecNormalize``: a feasibility study found both kept
PPO stable (raw observations did not), and a fixed one has no running statistics to save,
load or freeze, so a saved model alone is the policy and its evaluation is deterministic.

:class:`ScaleReward` divides the training reward by the goal's value (a constant), for the
value-based agents (see its docstring); evaluations always score the env's own reward.
"""

from __future__ import annotations

from functools import cache
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import ArrayLike, NDArray

from aibo_common.spec import (
    MEMORY_COUNT_LIMIT,
    MEMORY_OBSERVATION_NAMES,
    OBSERVATION_NAMES,
    PAN_LIMIT,
    observation_high,
)
from aibo_common.task import BallApproachTask
from aibo_common.validation import check_float

_N_INPUTS = len(OBSERVATION_NAMES)
_N_MEMORY = len(MEMORY_OBSERVATION_NAMES)


def scale_observation(observation: ArrayLike, high: ArrayLike | None = None) -> NDArray[np.float32]:
    """Scale raw ``[theta, d]`` observations to ``[theta / theta_max, log1p(d) / log1p(P)]``.

    Args:
        observation: One observation of shape ``(2,)`` or a batch of shape ``(n, 2)``.
        high: The observation space's upper bounds ``[theta_max, P]`` (default:
            :func:`aibo_common.spec.observation_high`, the shipped model's).

    Returns:
        The scaled observation(s), float32, same shape, clipped to the scaled bounds.

    Raises:
        ValueError: If the last axis is not of size 2, or a bound is not positive.
    """
    raw = np.asarray(observation, dtype=np.float64)
    if raw.shape[-1:] != (_N_INPUTS,):
        raise ValueError(f"expected observations [theta, d] of shape (..., 2), got {raw.shape}")
    bounds = observation_high() if high is None else tuple(np.asarray(high, dtype=np.float64))
    pan_limit, log_pixels = _scales(float(bounds[0]), float(bounds[1]))
    if raw.shape == (_N_INPUTS,):  # one observation (every env step): the same operations
        theta = min(max(raw[0] / pan_limit, -1.0), 1.0)
        size = min(max(np.log1p(np.maximum(raw[1:], 0.0))[0] / log_pixels, 0.0), 1.0)
        return np.array([theta, size], dtype=np.float32)
    theta = np.clip(raw[..., 0] / pan_limit, -1.0, 1.0)
    size = np.clip(np.log1p(np.maximum(raw[..., 1], 0.0)) / log_pixels, 0.0, 1.0)
    return np.stack([theta, size], axis=-1).astype(np.float32)


def scale_memory_observation(
    observation: ArrayLike, high: ArrayLike | None = None
) -> NDArray[np.float32]:
    """Scale memory observations (:mod:`envs.memory`) as :func:`scale_observation` scales ``[theta, d]``.

    ``theta`` and ``seen_theta`` by ``theta_max``, ``d`` and ``seen_d`` by ``log1p(P)``,
    each command count by ``log1p(MEMORY_COUNT_LIMIT)``; the first two components are
    exactly :func:`scale_observation` of ``[theta, d]``.

    Args:
        observation: One memory observation or a batch of them (last axis of size
            ``len(MEMORY_OBSERVATION_NAMES)``).
        high: The raw bounds ``[theta_max, P]`` (default: the shipped model's).

    Returns:
        The scaled observation(s), float32, same shape, each component in ``[-1, 1]``
        (angles) or ``[0, 1]``.

    Raises:
        ValueError: If the last axis has another size, or a bound is not positive.
    """
    raw = np.asarray(observation, dtype=np.float64)
    if raw.shape[-1:] != (_N_MEMORY,):
        raise ValueError(
            f"expected memory observations {list(MEMORY_OBSERVATION_NAMES)} of shape "
            f"(..., {_N_MEMORY}), got {raw.shape}"
        )
    bounds = observation_high() if high is None else tuple(np.asarray(high, dtype=np.float64))
    pan_limit, log_pixels = _scales(float(bounds[0]), float(bounds[1]))
    scaled = np.empty(raw.shape, dtype=np.float64)
    scaled[..., 0:2] = scale_observation(raw[..., 0:2], bounds[:2])
    scaled[..., 2] = np.clip(raw[..., 2] / pan_limit, -1.0, 1.0)
    scaled[..., 3] = np.clip(np.log1p(np.maximum(raw[..., 3], 0.0)) / log_pixels, 0.0, 1.0)
    counts = np.log1p(np.maximum(raw[..., 4:], 0.0)) / np.log1p(MEMORY_COUNT_LIMIT)
    scaled[..., 4:] = np.clip(counts, 0.0, 1.0)
    return scaled.astype(np.float32)


@cache
def _scales(pan_limit: float, pixels: float) -> tuple[np.float64, np.float64]:
    """``theta_max`` and ``log1p(P)`` of the bounds ``[theta_max, P]``, checked."""
    theta_max, size = np.asarray([pan_limit, pixels], dtype=np.float64)
    if not (theta_max > 0 and size > 0):
        raise ValueError(f"observation bounds must be positive, got {[pan_limit, pixels]}")
    return theta_max, np.log1p(size)


class ScaleObservation(gym.ObservationWrapper[NDArray[np.float32], Any, NDArray[np.float32]]):
    """Apply :func:`scale_observation` to every observation of an ``AiboApproachBall`` env.

    The scale comes from the wrapped env's observation space (its upper bounds), and the
    observation space becomes ``Box([-1, 0], [1, 1], float32)``. Used by
    :mod:`baselines.train` and, through ``env_wrapper`` in the hyperparameter files, by the
    RL Zoo. On an env wrapped in :class:`envs.memory.MemoryObservation` it applies
    :func:`scale_memory_observation` instead.
    """

    def __init__(self, env: gym.Env[Any, Any]) -> None:
        """Wrap ``env``.

        Args:
            env: An env with the ``[theta, d]`` ``Box`` observation of
                ``AiboApproachBall-v0``, or its memory observation (:mod:`envs.memory`).

        Raises:
            ValueError: If the observation space is not a ``(2,)`` box or a memory box.
        """
        super().__init__(env)
        space = env.observation_space
        if not isinstance(space, spaces.Box) or space.shape not in ((_N_INPUTS,), (_N_MEMORY,)):
            raise ValueError(
                f"expected a (2,) Box observation space or the ({_N_MEMORY},) memory "
                f"observation, got {space}"
            )
        self.memory = space.shape == (_N_MEMORY,)
        """Whether the observation is the memory observation (:mod:`envs.memory`)."""
        pan_limit, pixels = (float(bound) for bound in space.high[:_N_INPUTS])
        # The space is float32, and 1.6 is not a float32: scale by the task's exact pan
        # limit when the space holds it, so training and evaluation (which scales by
        # aibo_common.spec) see bit-identical inputs.
        if np.float32(pan_limit) == np.float32(PAN_LIMIT):
            pan_limit = PAN_LIMIT
        self.high = np.array([pan_limit, pixels])
        """The raw observation space's upper bounds ``[theta_max, P]`` used for scaling."""
        self._bounds = (pan_limit, pixels)
        low = [-1.0, 0.0, -1.0, 0.0] + [0.0] * (_N_MEMORY - 4) if self.memory else [-1.0, 0.0]
        self.observation_space = spaces.Box(
            low=np.array(low, dtype=np.float32),
            high=np.ones(len(low), dtype=np.float32),
            dtype=np.float32,
        )

    def observation(self, observation: NDArray[np.float32]) -> NDArray[np.float32]:
        """Scale one observation."""
        if self.memory:
            return scale_memory_observation(observation, self._bounds)
        return scale_observation(observation, self._bounds)


class ScaleReward(gym.RewardWrapper[Any, Any]):
    r"""Train on rewards in units of the goal's value: :math:`r' = r / G`.

    :math:`G = (d^\ast / N) / (1 - \gamma)` is the goal value of the wrapped env's task
    (:attr:`aibo_common.task.BallApproachTask.goal_value`, 28.4 with the defaults), so the
    absorbing goal step pays 1 and a step's ball-size term :math:`d / (N G)`. Scaling by a constant changes no optimal
    policy; it changes what the learner's loss sees.

    Why: SB3's DQN and QR-DQN regress Q-values with a Huber loss, whose gradient is the same
    for every TD error beyond 1. Q-values start near 0 and the goal step's target is 28.4,
    so the goal's errors stay beyond 1 for a whole 30k-step run: measured, DQN's final
    policies were identical, command for command, with the goal paying 28.4 or 100
    (docs/baselines.md). In units of :math:`G` the goal's target is 1, inside the loss's
    quadratic zone. ``info``'s reward terms stay the env's (unscaled).
    """

    def __init__(self, env: gym.Env[Any, Any], scale: float | None = None) -> None:
        """Wrap ``env``.

        Args:
            env: An ``AiboApproachBall`` env, MuJoCo or the twin (its ``unwrapped.task``,
                an :class:`aibo_common.task.BallApproachTask`, gives :math:`G`).
            scale: The factor instead of :math:`1 / G`; a finite number > 0.

        Raises:
            TypeError: If ``scale`` is not a number.
            ValueError: If ``scale`` is not finite and > 0, or it is None and the env has
                no ``task``.
        """
        super().__init__(env)
        if scale is None:
            task = getattr(env.unwrapped, "task", None)
            if not isinstance(task, BallApproachTask):
                raise ValueError(
                    f"ScaleReward without a scale needs an env with a BallApproachTask "
                    f"`task` (AiboApproachBall-v0 or its twin), got {env.unwrapped!r}"
                )
            scale = 1.0 / task.goal_value
        self.scale = check_float("scale", scale, 0.0, low_open=True)
        """The factor every reward is multiplied by."""

    def reward(self, reward: Any) -> float:
        """Scale one reward."""
        return self.scale * float(reward)
