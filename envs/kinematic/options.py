"""The twin's spaces and its batch of actions, checked as the MuJoCo env checks them.

The twin's kwargs are the MuJoCo env's task kwargs, one dataclass for both:
:class:`envs.options.TaskOptions`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from aibo_common import spec


def observation_space(camera_pixels: int = spec.CAMERA_PIXELS) -> spaces.Box:
    """``Box([-PAN_LIMIT, 0], [PAN_LIMIT, camera_pixels])``, as the MuJoCo env's."""
    high = spec.observation_high(camera_pixels)
    return spaces.Box(
        low=np.array([-spec.PAN_LIMIT, 0.0], dtype=np.float32),
        high=np.array(high, dtype=np.float32),
        dtype=np.float32,
    )


def validate_actions(actions: Any, num_envs: int) -> NDArray[np.int64]:
    """A batch of command indices: an integer array of shape ``(num_envs,)`` in range."""
    allowed = spec.command_range_text()
    array = np.asarray(actions)
    if (
        array.shape != (num_envs,)
        or not np.issubdtype(array.dtype, np.integer)
        or array.dtype == np.bool_
    ):
        raise TypeError(
            f"actions must be an integer array of shape ({num_envs},) in {allowed}, got shape "
            f"{array.shape} and dtype {array.dtype}"
        )
    bad = (array < 0) | (array >= spec.N_COMMANDS)
    if bad.any():
        raise ValueError(
            f"actions {array[bad][:5].tolist()} are out of range; allowed: {allowed} "
            f"({', '.join(spec.COMMAND_NAMES)})"
        )
    return array.astype(np.int64, copy=False)
