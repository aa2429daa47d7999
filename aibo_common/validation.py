"""One set of strict argument checks, shared by every package of this project.

Each check returns the value converted to its plain Python type, or raises with a message
that names the parameter, the bad value and what is allowed. They are strict on purpose:
no silent coercion, so ``goal_ball_pixels=1.5`` or ``True`` is refused rather than read
as 1, a string is never taken as a pair (``"12"`` is not ``(1.0, 2.0)``) and
``randomize_dynamics="no"`` is not true. A wrong type raises ``TypeError``, a right type
with a wrong value ``ValueError`` (Python's convention).

Neither MuJoCo nor Gymnasium: the envs, the twin, the learner and the harness share these
checks. The checks of the env API (actions, reset options, ``ResetNeededError``) are in
:mod:`envs.validation`.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from typing import TypeVar

import numpy as np

__all__ = [
    "check_bool",
    "check_choice",
    "check_float",
    "check_int",
    "check_range",
    "is_bool",
]

T = TypeVar("T")


def is_bool(value: object) -> bool:
    """Whether ``value`` is a bool, Python's or NumPy's."""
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
    if is_bool(value) or not isinstance(value, (int, np.integer)):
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
    if is_bool(value) or not isinstance(value, numbers.Real):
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
    if not is_bool(value):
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
    if isinstance(value, (str, numbers.Real)) and not is_bool(value) and value in allowed:
        return value
    raise ValueError(f"{name} must be one of {tuple(allowed)}, got {value!r}")
