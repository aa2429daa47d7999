"""Tests of baselines.stats: the intervals of every table, against hand values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baselines.stats import (
    curves_on_grid,
    steps_to_threshold,
    t_interval,
    t_quantile_975,
    wilson_interval,
)


@pytest.mark.parametrize(
    ("successes", "trials", "low", "high"),
    [
        (8, 10, 0.4902, 0.9433),  # textbook value (Newcombe 1998's table: 0.490-0.943)
        (0, 10, 0.0, 0.2775),
        (10, 10, 0.7225, 1.0),
        (1, 2, 0.0945, 0.9055),
        (37, 50, 0.6045, 0.8413),
    ],
)
def test_wilson_interval_matches_hand_values(
    successes: int, trials: int, low: float, high: float
) -> None:
    interval = wilson_interval(successes, trials)
    assert interval.value == pytest.approx(successes / trials)
    assert interval.low == pytest.approx(low, abs=2e-4)
    assert interval.high == pytest.approx(high, abs=2e-4)
    assert 0.0 <= interval.low <= interval.value <= interval.high <= 1.0


def test_wilson_interval_rejects_impossible_counts() -> None:
    with pytest.raises(ValueError, match="0 <= successes <= trials"):
        wilson_interval(11, 10)
    assert math.isnan(wilson_interval(0, 0).value)


def test_t_interval_is_student_t_clipped_to_bounds() -> None:
    interval = t_interval([0.8, 0.9, 1.0])
    half = 4.303 * 0.1 / math.sqrt(3)
    assert interval.value == pytest.approx(0.9)
    assert (interval.low, interval.high) == pytest.approx((0.9 - half, 0.9 + half))
    # The quick preset's DQN success rates gave 74.7 % +- 100.5 %: clipped it stays in [0, 1].
    clipped = t_interval([1.0, 0.96, 0.28], lower=0.0, upper=1.0)
    assert clipped.low == 0.0 and clipped.high == 1.0
    commands = t_interval([26.0, 123.4, 110.7], lower=1.0, upper=200.0)
    assert commands.low == 1.0 and commands.high < 250
    assert not t_interval([0.5]).has_interval
    assert math.isnan(t_interval([]).value)
    assert t_interval([1.0, math.nan, 3.0]).value == pytest.approx(2.0)
    assert t_quantile_975(1) == pytest.approx(12.706)
    assert t_quantile_975(100) == pytest.approx(1.96, abs=1e-3)


def test_steps_to_threshold_is_first_crossing() -> None:
    assert steps_to_threshold([0, 2000, 4000], [0.0, 0.95, 0.5], 0.9) == 2000
    assert steps_to_threshold([0, 2000, 4000], [0.0, 0.95, 0.5], 0.99) is None


def test_curves_on_grid_keeps_every_run_over_the_whole_range() -> None:
    # Two fuzzy-like runs that share no evaluation step (the bug of the old report).
    grid, table = curves_on_grid([([1000, 3000], [0.2, 0.6]), ([2000, 4000], [0.4, 1.0])])
    np.testing.assert_array_equal(grid, [1000, 2000, 3000, 4000])
    np.testing.assert_allclose(table[0], [0.2, 0.4, 0.6, 0.6])  # holds its last value
    np.testing.assert_allclose(table[1], [0.4, 0.4, 0.7, 1.0])
    with pytest.raises(ValueError, match="at least one"):
        curves_on_grid([])
