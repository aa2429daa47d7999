r"""The statistics of every table in this project: 95 % intervals that respect the bounds.

Two intervals, each for the kind of figure it suits:

- **Rates** (success rates): the Wilson score interval of ``k`` successes in ``n`` trials,

  .. math::

      \frac{\hat p + \frac{z^2}{2n} \pm z \sqrt{\frac{\hat p (1 - \hat p)}{n}
      + \frac{z^2}{4 n^2}}}{1 + \frac{z^2}{n}}, \qquad \hat p = k / n,\ z = 1.96,

  which always lies in ``[0, 1]`` and is sensible at ``k = 0`` or ``k = n``.
- **Means over runs** (commands to the ball, returns): Student's t interval
  :math:`\bar x \pm t_{0.975, n-1}\, s / \sqrt n` over the per-run values, clipped to the
  quantity's possible range (e.g. commands in ``[1, MAX_EPISODE_STEPS]``, returns
  ``>= 0``), so no interval claims an impossible value.

Learning curves of several runs are put on one grid by :func:`curves_on_grid`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Z_975 = 1.959963984540054
"""The standard normal 97.5 % quantile (two-sided 95 %)."""

# Two-sided 95 % Student t quantiles t(0.975, df), df = 1..30.
_T_975 = (
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
    2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
    2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042,
)  # fmt: skip


@dataclass(frozen=True)
class Interval:
    """A point estimate with a 95 % interval.

    Attributes:
        value: The estimate (NaN if there is no data).
        low: Lower end of the interval (NaN if none can be given, e.g. one run).
        high: Upper end.
        n: The number of values (runs or trials) it is based on.
    """

    value: float
    low: float
    high: float
    n: int

    @property
    def has_interval(self) -> bool:
        """Whether the interval is defined."""
        return not (math.isnan(self.low) or math.isnan(self.high))


def t_quantile_975(df: int) -> float:
    """Student's t 97.5 % quantile for ``df`` degrees of freedom (the normal's beyond 30).

    Raises:
        ValueError: If ``df < 1``.
    """
    if df < 1:
        raise ValueError(f"df must be >= 1, got {df}")
    return _T_975[df - 1] if df <= len(_T_975) else Z_975


def wilson_interval(successes: int, trials: int, z: float = Z_975) -> Interval:
    """The Wilson score interval of a rate (module docstring).

    Args:
        successes: ``k``, in ``[0, trials]``.
        trials: ``n`` (0 gives NaNs).
        z: The normal quantile (1.96 for 95 %).

    Returns:
        The rate ``k / n`` and its interval, inside ``[0, 1]``.

    Raises:
        ValueError: If ``successes`` is not in ``[0, trials]``.
    """
    if trials < 0 or not 0 <= successes <= trials:
        raise ValueError(f"need 0 <= successes <= trials, got {successes} of {trials}")
    if trials == 0:
        return Interval(math.nan, math.nan, math.nan, 0)
    rate = successes / trials
    denominator = 1.0 + z * z / trials
    centre = (rate + z * z / (2 * trials)) / denominator
    half = z * math.sqrt(rate * (1 - rate) / trials + z * z / (4 * trials * trials)) / denominator
    # At k = 0 (k = n) the lower (upper) end is exactly 0 (1); rounding can miss it.
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == trials else min(1.0, centre + half)
    return Interval(rate, low, high, trials)


def t_interval(
    values: Sequence[float], lower: float = -math.inf, upper: float = math.inf
) -> Interval:
    """Mean of ``values`` (NaNs dropped) with its Student t interval clipped to the bounds.

    Args:
        values: Per-run values.
        lower: The smallest possible value of the quantity.
        upper: The largest possible value.

    Returns:
        The mean and the interval; the interval is NaN for fewer than two values.
    """
    data = np.array([v for v in values if not math.isnan(v)], dtype=float)
    if data.size == 0:
        return Interval(math.nan, math.nan, math.nan, 0)
    mean = float(data.mean())
    if data.size == 1:
        return Interval(mean, math.nan, math.nan, 1)
    half = t_quantile_975(data.size - 1) * float(data.std(ddof=1)) / math.sqrt(data.size)
    return Interval(mean, max(lower, mean - half), min(upper, mean + half), int(data.size))


def steps_to_threshold(
    steps: Sequence[float], rates: Sequence[float], threshold: float
) -> int | None:
    """Env steps of the first curve point with a rate ``>= threshold`` (None if none)."""
    for step, rate in zip(steps, rates, strict=True):
        if rate >= threshold:
            return int(step)
    return None


def curves_on_grid(
    curves: Sequence[tuple[Sequence[float], Sequence[float]]],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Put learning curves with different x points on one grid.

    Each curve ``(steps, values)`` is linearly interpolated onto the sorted union of all
    curves' steps; beyond its last point a curve keeps its last value (the run's final
    policy), before its first point its first value. So every run counts at every grid
    point and no curve is cut short where another run's points end.

    Args:
        curves: ``(steps, values)`` pairs, steps increasing.

    Returns:
        The grid and a ``(len(curves), len(grid))`` array of values.

    Raises:
        ValueError: If there is no curve or a curve is empty.
    """
    if not curves or any(len(steps) == 0 for steps, _ in curves):
        raise ValueError("need at least one curve, each with at least one point")
    grid = np.unique(np.concatenate([np.asarray(steps, dtype=float) for steps, _ in curves]))
    table = np.array(
        [np.interp(grid, np.asarray(s, dtype=float), np.asarray(v, dtype=float)) for s, v in curves]
    )
    return grid, table
