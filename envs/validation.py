"""One set of strict argument checks, shared by every env of this project.

Each check returns the value converted to its plain Python type, or raises with a message
that names the parameter, the bad value and what is allowed. They are strict on purpose:
no silent coercion, so ``goal_ball_pixels=1.5`` or ``True`` is refused rather than read
as 1, a string is never taken as a pair (``"12"`` is not ``(1.0, 2.0)``) and
``randomize_dynamics="no"`` is not true. A wrong type raises ``TypeError``, a right type
with a wrong value ``ValueError`` (Python's convention).

No MuJoCo: the kinematic twin shares these checks without loading the physics.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from typing import TypeVar

import gymnasium as gym
import numpy as np

from envs import spec

__all__ = [
    "ResetNeededError",
    "check_action",
    "check_ball_xy",
    "check_bool",
    "check_choice",
    "check_float",
    "check_int",
    "check_range",
    "check_reset_options",
]

T = TypeVar("T")


def _is_bool(value: object) -> bool:
    return isinstance(value, (bool, np.bool_))


def _interval(low: float | None, high: float | None, low_open: bool, high_open: bool) -> str:
    """Interval notation, e.g. ``[0, 1)``, ``(0, inf)``."""
    left = "(" if low_open or low is None else "["
    right = ")" if high_open or high is None else "]"
    low_text = "-inf" if low is None else f"{low:g}"
    high_text = "inf" if high is None else f"{high:g}"
    return f"{left}{low_text}, {high_text}{right}"


def check_int(name: str, value: object, low: int | None = None, high: int | None = None) -> int:
    """An integer (Python or NumPy, not bool) in ``low..high`` (inclusive; None: unbounded).

    Raises:
        TypeError: If ``value`` is not an integer (floats such as 1.0 and bools included).
        ValueError: If it is outside ``low..high``.
    """
    if _is_bool(value) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, got {value!r} ({type(value).__name__})")
    number = int(value)
    if (low is not None and number < low) or (high is not None and number > high):
        allowed = f"{'-inf' if low is None else low}..{'inf' if high is None else high}"
        raise ValueError(f"{name} must be in {allowed}, got {value!r}")
    return number


def check_float(
    name: str,
    value: object,
    low: float | None = None,
    high: float | None = None,
    *,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """A finite real number (int or float, Python or NumPy; not bool, not str) in a range.

    Args:
        name: Parameter name, for the message.
        value: The value to check.
        low: Lower bound (None: unbounded).
        high: Upper bound (None: unbounded).
        low_open: Whether ``low`` itself is excluded.
        high_open: Whether ``high`` itself is excluded.

    Raises:
        TypeError: If ``value`` is not a real number.
        ValueError: If it is NaN, infinite or outside the range.
    """
    if _is_bool(value) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a number, got {value!r} ({type(value).__name__})")
    number = float(value)
    allowed = _interval(low, high, low_open, high_open)
    if not math.isfinite(number):
        raise ValueError(f"{name} must be a finite number in {allowed}, got {value!r}")
    below = low is not None and (number <= low if low_open else number < low)
    above = high is not None and (number >= high if high_open else number > high)
    if below or above:
        raise ValueError(f"{name} must be in {allowed}, got {value!r}")
    return number


def check_bool(name: str, value: object) -> bool:
    """A bool (Python or NumPy); 0, 1, "no" and None are refused.

    Raises:
        TypeError: If ``value`` is not a bool.
    """
    if not _is_bool(value):
        raise TypeError(f"{name} must be True or False, got {value!r} ({type(value).__name__})")
    return bool(value)


def check_range(name: str, value: object, lowest: float, highest: float) -> tuple[float, float]:
    """A pair ``(low, high)`` of numbers with ``lowest <= low <= high <= highest``.

    A tuple, list or 1-D array of two numbers; a string is never taken as a pair.

    Raises:
        TypeError: If ``value`` is not a sequence of two numbers.
        ValueError: If the numbers are not finite, not ordered or outside the bounds.
    """
    if isinstance(value, np.ndarray) and value.ndim == 1:
        value = value.tolist()
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence) or len(value) != 2:
        raise TypeError(f"{name} must be a pair (low, high) of numbers, got {value!r}")
    low = check_float(f"{name}[0]", value[0], lowest, highest)
    high = check_float(f"{name}[1]", value[1], lowest, highest)
    if low > high:
        raise ValueError(f"{name} must satisfy low <= high, got {value!r}")
    return low, high


def check_choice(name: str, value: T, allowed: Sequence[T]) -> T:
    """One of ``allowed``, a sequence of strings or numbers (a bool never matches 1).

    Raises:
        ValueError: If ``value`` is not one of them.
    """
    # Only strings and plain numbers can be choices (an array's == is elementwise).
    if isinstance(value, (str, numbers.Real)) and not _is_bool(value) and value in allowed:
        return value
    raise ValueError(f"{name} must be one of {tuple(allowed)}, got {value!r}")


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
    if _is_bool(value) or not isinstance(value, (int, np.integer)):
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


def check_ball_xy(
    value: object, limit: float, num_envs: int | None = None
) -> np.ndarray[tuple[int, ...], np.dtype[np.float64]]:
    """The ``ball_xy`` reset option: a field position ``(x, y)`` in metres, inside the walls.

    Args:
        value: The option's value.
        limit: How far from the centre the ball may be, per axis (m; the half field size
            less the ball's radius).
        num_envs: For a vector env: one position for all, or one row per env
            (``(num_envs, 2)``); None for a single env.

    Returns:
        The position(s) as float64, shape ``(2,)`` or ``(num_envs, 2)``.

    Raises:
        ValueError: For another shape, a value that is not numbers, or a position outside
            ``[-limit, limit]`` (NaN included).
    """
    shapes = "(x, y)" if num_envs is None else f"(x, y) or {num_envs} rows of (x, y)"
    try:
        ball_xy = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        ball_xy = None
    allowed = {(2,)} if num_envs is None else {(2,), (num_envs, 2)}
    if isinstance(value, (str, bytes)) or ball_xy is None or ball_xy.shape not in allowed:
        raise ValueError(f"options['ball_xy'] must be {shapes} in metres, got {value!r}")
    if not np.all(np.abs(ball_xy) <= limit):
        raise ValueError(f"options['ball_xy'] must lie within +-{limit} m, got {ball_xy}")
    return ball_xy
