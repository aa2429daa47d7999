"""The checks of the env API, shared by the MuJoCo env and its twin.

Actions, ``reset`` options and the error of a step without a live episode. They follow the
project's strict argument checks (:mod:`aibo_common.validation`): no silent coercion, a
wrong type raises ``TypeError``, a right type with a wrong value ``ValueError``, each
message naming the bad value and what is allowed.
"""

from __future__ import annotations

from collections.abc import Sequence

import gymnasium as gym
import numpy as np

from aibo_common import spec
from aibo_common.validation import is_bool

__all__ = [
    "ResetNeededError",
    "check_action",
    "check_ball_xy",
    "check_reset_options",
]


class ResetNeededError(gym.error.ResetNeeded, RuntimeError):
    """``step()`` was called before ``reset()``, or after the episode terminated."""


def check_action(action: object) -> int:
    """One walking command: a Python or NumPy integer (or a one-element integer array).

    Returns:
        The command index, in ``0 .. spec.N_COMMANDS - 1``.

    Raises:
        TypeError: If ``action`` is not an integer scalar (a bool is not one).
        ValueError: If it is out of range.
    """
    allowed = spec.command_range_text()
    value = action
    if isinstance(value, np.ndarray):
        if value.size != 1 or not np.issubdtype(value.dtype, np.integer):
            raise TypeError(
                f"action must be an integer scalar in {allowed}, got an array of shape "
                f"{value.shape} and dtype {value.dtype}"
            )
        value = value.reshape(()).item()
    if is_bool(value) or not isinstance(value, (int, np.integer)):
        raise TypeError(
            f"action must be an integer in {allowed}, got {action!r} ({type(action).__name__})"
        )
    if not 0 <= value < spec.N_COMMANDS:
        raise ValueError(
            f"action {value} is out of range; allowed: {allowed} ({', '.join(spec.COMMAND_NAMES)})"
        )
    return int(value)


def check_reset_options(options: object, allowed: Sequence[str]) -> dict[str, object]:
    """``reset``'s ``options``: None or a dict whose keys are among ``allowed``.

    Raises:
        TypeError: If ``options`` is neither None nor a dict.
        ValueError: For a key that is not allowed.
    """
    if options is None:
        return {}
    if not isinstance(options, dict):
        raise TypeError(f"options must be a dict or None, got {options!r}")
    unknown = set(options) - set(allowed)
    if unknown:
        raise ValueError(
            f"unknown reset options {sorted(map(str, unknown))}; allowed: {tuple(allowed)}"
        )
    return options


def _has_bool(value: object) -> bool:
    """Whether ``value`` is, or (nested in lists, tuples or arrays) holds, a bool."""
    if is_bool(value):
        return True
    if isinstance(value, np.ndarray):
        return value.dtype == np.bool_ or (
            value.dtype == object and any(map(_has_bool, value.flat))
        )
    if isinstance(value, (list, tuple)):
        return any(map(_has_bool, value))
    return False


def check_ball_xy(
    value: object,
    limit: float,
    num_envs: int | None = None,
    *,
    footprint: tuple[float, float],
) -> np.ndarray[tuple[int, ...], np.dtype[np.float64]]:
    """The ``ball_xy`` reset option: a field position ``(x, y)`` in metres, inside the walls.

    Args:
        value: The option's value.
        limit: How far from the centre the ball may be, per axis (m; the half field size
            less the ball's radius).
        num_envs: For a vector env: one position for all, or one row per env
            (``(num_envs, 2)``); None for a single env.
        footprint: The robot's half-length and half-width (m) at reset (it stands at the
            origin facing +x): the ball's centre may not lie under it.

    Returns:
        The position(s) as float64, shape ``(2,)`` or ``(num_envs, 2)``.

    Raises:
        ValueError: For another shape, a value that is not numbers (bools included: no
            silent coercion), a position outside ``[-limit, limit]`` (NaN included), or a
            ball whose centre lies inside the robot's footprint.
    """
    shapes = "(x, y)" if num_envs is None else f"(x, y) or {num_envs} rows of (x, y)"
    try:
        ball_xy = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        ball_xy = None
    allowed = {(2,)} if num_envs is None else {(2,), (num_envs, 2)}
    if isinstance(value, (str, bytes)) or ball_xy is None or ball_xy.shape not in allowed:
        raise ValueError(f"options['ball_xy'] must be {shapes} in metres, got {value!r}")
    if _has_bool(value):
        raise ValueError(
            f"options['ball_xy'] must be {shapes} in metres (numbers, not bools), got {value!r}"
        )
    if not np.all(np.abs(ball_xy) <= limit):
        raise ValueError(f"options['ball_xy'] must lie within +-{limit} m, got {ball_xy}")
    half_length, half_width = footprint
    rows = ball_xy.reshape(-1, 2)
    under = (np.abs(rows[:, 0]) <= half_length) & (np.abs(rows[:, 1]) <= half_width)
    if under.any():
        raise ValueError(
            f"options['ball_xy'] {rows[under][0].tolist()} is inside the robot: at reset it "
            f"stands at the origin facing +x, its footprint |x| <= {half_length:g} m, "
            f"|y| <= {half_width:g} m (torso half-length, half-width with the feet); place "
            "the ball's centre outside it"
        )
    return ball_xy
