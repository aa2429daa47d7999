r"""The fixed observation scaling of the deep-RL baselines.

The env observes ``[theta, d]``: the head pan angle in rad on ``[-1.6, 1.6]`` and the
ball's size in pixels on ``[0, 5280]``, a very skewed axis (about 7 px at 2-3 m, 2000 px at
the ball). Networks see instead

.. math::

    \left[\frac{\theta}{1.6},\ \frac{\log(1 + d)}{\log(1 + 5280)}\right]
    \in [-1, 1] \times [0, 1].

A fixed transform was chosen over ``VecNormalize``: a feasibility study found both kept
PPO stable (raw observations did not), and a fixed one has no running statistics to save,
load or freeze, so a saved model alone is the policy and its evaluation is deterministic.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import ArrayLike, NDArray

PAN_LIMIT = 1.6
"""Largest head pan angle (rad) the env reports."""
IMAGE_PIXELS = 88 * 60
"""Pixels of the robot's camera image: the largest ball size."""
_LOG_PIXELS = math.log1p(IMAGE_PIXELS)


def scale_observation(observation: ArrayLike) -> NDArray[np.float32]:
    """Scale raw ``[theta, d]`` observations to ``[theta / 1.6, log1p(d) / log1p(5280)]``.

    Args:
        observation: One observation of shape ``(2,)`` or a batch of shape ``(n, 2)``.

    Returns:
        The scaled observation(s), float32, same shape, clipped to the scaled bounds.
    """
    raw = np.asarray(observation, dtype=np.float64)
    if raw.shape[-1:] != (2,):
        raise ValueError(f"expected observations [theta, d] of shape (..., 2), got {raw.shape}")
    theta = np.clip(raw[..., 0] / PAN_LIMIT, -1.0, 1.0)
    size = np.clip(np.log1p(np.maximum(raw[..., 1], 0.0)) / _LOG_PIXELS, 0.0, 1.0)
    return np.stack([theta, size], axis=-1).astype(np.float32)


class ScaleObservation(gym.ObservationWrapper[NDArray[np.float32], Any, NDArray[np.float32]]):
    """Apply :func:`scale_observation` to every observation of an ``AiboApproachBall`` env.

    The observation space becomes ``Box([-1, 0], [1, 1], float32)``. Used by
    :mod:`baselines.train` and, through ``env_wrapper`` in the hyperparameter files, by the
    RL Zoo.
    """

    def __init__(self, env: gym.Env[Any, Any]) -> None:
        """Wrap ``env``.

        Args:
            env: An env with the ``[theta, d]`` observation of ``AiboApproachBall-v0``.
        """
        super().__init__(env)
        shape = getattr(env.observation_space, "shape", None)
        if shape != (2,):
            raise ValueError(f"expected a (2,) observation space, got {env.observation_space}")
        self.observation_space = spaces.Box(
            low=np.array([-1.0, 0.0], dtype=np.float32),
            high=np.array([1.0, 1.0], dtype=np.float32),
            dtype=np.float32,
        )

    def observation(self, observation: NDArray[np.float32]) -> NDArray[np.float32]:
        """Scale one observation."""
        return scale_observation(observation)
