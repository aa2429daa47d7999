"""Tests of baselines.harness.stats: the intervals of every table, against hand values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baselines.harness.stats import (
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


# The tests below pin what mutation testing (docs/testing.md) found unchecked.


def test_t_quantile_975_table_ends_at_30_degrees_of_freedom() -> None:
    # Last table entry (t(0.975, 30) = 2.042), then the normal quantile from 31 on.
    assert t_quantile_975(30) == 2.042
    assert t_quantile_975(29) == 2.045
    assert t_quantile_975(31) == pytest.approx(1.959964, abs=1e-6)
    with pytest.raises(ValueError, match=r"^df must be >= 1, got 0$"):
        t_quantile_975(0)


def test_wilson_interval_of_no_trials_is_all_nan_with_n_zero() -> None:
    interval = wilson_interval(0, 0)
    assert math.isnan(interval.value) and math.isnan(interval.low) and math.isnan(interval.high)
    assert interval.n == 0
    assert not interval.has_interval
    assert wilson_interval(3, 7).n == 7
    with pytest.raises(ValueError, match=r"^need 0 <= successes <= trials, got -1 of 4$"):
        wilson_interval(-1, 4)


def test_wilson_lower_end_is_exactly_zero_without_successes() -> None:
    # At k = 0 the formula's lower end is 0 in exact arithmetic; in floating point
    # centre - half is 5.6e-17 for n = 3 (and 2.8e-17 for n = 6), so only the explicit
    # k = 0 case gives the exact 0 a table prints as "0.0 %".
    for trials in (3, 6, 7):
        assert wilson_interval(0, trials).low == 0.0
    assert wilson_interval(3, 3).high == 1.0


def test_t_interval_of_no_value_and_of_one_value() -> None:
    empty = t_interval([math.nan])
    assert math.isnan(empty.value) and math.isnan(empty.low) and math.isnan(empty.high)
    assert empty.n == 0
    one = t_interval([math.nan, 0.25])
    assert one.value == 0.25
    assert math.isnan(one.low) and math.isnan(one.high)
    assert one.n == 1
    assert t_interval([1.0, math.nan, 2.0, 4.0]).n == 3


def test_t_interval_of_float32_values_is_computed_in_float64() -> None:
    # Per-run returns summed from float32 rewards arrive as np.float32; the mean and the
    # standard deviation must be those of the exact values (float64), not float32's.
    values = [np.float32(0.1), np.float32(0.2), np.float32(0.7)]
    exact = [float(v) for v in values]
    mean = sum(exact) / 3
    std = math.sqrt(sum((x - mean) ** 2 for x in exact) / 2)
    half = 4.303 * std / math.sqrt(3)
    interval = t_interval(values)
    assert interval.value == pytest.approx(mean, rel=1e-12, abs=0)
    assert interval.high == pytest.approx(mean + half, rel=1e-12, abs=0)
    # float32 arithmetic would give 0.33333334 (1.2e-8 off).
    assert abs(interval.value - 0.3333333432674408) > 1e-9


def test_steps_to_threshold_counts_a_rate_equal_to_the_threshold() -> None:
    assert steps_to_threshold([0, 2000, 4000], [0.5, 0.9, 1.0], 0.9) == 2000
    with pytest.raises(ValueError, match="shorter"):
        # One rate missing and the threshold never reached: not "None", an error.
        steps_to_threshold([0, 2000, 4000], [0.5, 0.6], 0.9)


def test_curves_on_grid_rejects_empty_input_by_name_and_accepts_one_point() -> None:
    message = r"^need at least one curve, each with at least one point$"
    with pytest.raises(ValueError, match=message):
        curves_on_grid([])
    with pytest.raises(ValueError, match=message):
        curves_on_grid([([1000], [0.5]), ([], [])])
    # A run evaluated once counts as that value everywhere.
    grid, table = curves_on_grid([([2000], [0.5]), ([1000, 3000], [0, 1])])
    np.testing.assert_array_equal(grid, [1000.0, 2000.0, 3000.0])
    np.testing.assert_array_equal(table, [[0.5, 0.5, 0.5], [0.0, 0.5, 1.0]])
    # Integer steps still give the documented float64 grid.
    assert grid.dtype == np.float64 and table.dtype == np.float64
