"""Tests of baselines.sb3.periodic: the rollout-boundary schedule, driven step by step."""

from __future__ import annotations

import pytest

from baselines.sb3.periodic import RolloutBoundaryCallback


class _Recorder(RolloutBoundaryCallback):
    """Records the phase's step count at each act."""

    def __init__(self, period: int) -> None:
        super().__init__(period=period)
        self.acted: list[int] = []

    def act(self) -> None:
        self.acted.append(self.steps)


def _drive(callback: _Recorder, boundaries: list[int], end: int, offset: int = 0) -> list[int]:
    """Rollout starts at these phase steps, then the end of training at ``end``."""
    callback.step_offset = offset
    for steps in boundaries:
        callback.num_timesteps = offset + steps
        callback._on_rollout_start()
    callback.num_timesteps = offset + end
    callback._on_training_end()
    return callback.acted


@pytest.mark.parametrize(
    ("period", "first", "boundaries", "end", "acted"),
    [
        # Every period, on the boundary at or after each scheduled step, and the end.
        (100, 0, [0, 50, 100, 150, 200, 250], 300, [0, 100, 200, 300]),
        # A boundary past a scheduled step acts there; the next is one period after the
        # schedule, not after that boundary, and missed ones are not made up.
        (100, 0, [0, 130, 170, 260, 330], 400, [0, 130, 260, 330, 400]),
        # Period 1: every boundary.
        (1, 0, [0, 1, 2, 3], 4, [0, 1, 2, 3, 4]),
        # The first scheduled step later than 0.
        (100, 150, [0, 100, 200, 300], 350, [200, 300, 350]),
        # Period <= 0: the first scheduled step only, then the end.
        (0, 50, [0, 50, 100, 150], 200, [50, 200]),
        (-5, 0, [0, 10, 20], 30, [0, 30]),
    ],
)
def test_acts_on_the_first_boundary_at_or_after_each_scheduled_step(
    period: int, first: int, boundaries: list[int], end: int, acted: list[int]
) -> None:
    callback = _Recorder(period)
    callback.schedule(first)
    assert _drive(callback, boundaries, end) == acted


def test_the_end_does_not_act_twice_on_the_step_it_just_acted() -> None:
    callback = _Recorder(100)
    assert _drive(callback, [0, 100, 200], 200) == [0, 100, 200]


def test_steps_are_counted_from_the_phase_offset() -> None:
    callback = _Recorder(100)
    assert _drive(callback, [0, 100], 150, offset=1000) == [0, 100, 150]
    assert callback.steps == 150


def test_act_is_for_subclasses() -> None:
    with pytest.raises(NotImplementedError):
        RolloutBoundaryCallback(period=10).act()


def test_a_new_schedule_is_quiet_and_counts_from_step_0() -> None:
    callback = _Recorder(100)
    assert callback.verbose == 0 and callback.step_offset == 0
    callback.num_timesteps = 42
    assert callback.steps == 42
