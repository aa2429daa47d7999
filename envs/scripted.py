"""Scripted reference policies: a greedy one on ``[theta, d]``, and two privileged ones.

:func:`greedy_policy` reads only the observation ``[theta, d]``: a reference point for
learners (and the policy of the demo, the video example and the throughput benchmark):
search by turning toward the side the ball was last seen (the pan angle holds it while
the ball is out of sight), turn in place when the ball is far to the side, arc when it
is a little off, walk forward when it is ahead.

The privileged ones read ``observation_mode="privileged"``'s
``[theta, d, bearing, distance]`` (the ball's true bearing and distance, which the
robot cannot see) and measure what the observation costs: :func:`bearing_policy` steers
by the true bearing all the way; :func:`with_search_oracle` gives any ``[theta, d]``
policy the one thing it cannot observe at the start, which way to turn to find the
ball (in most starts the ball is out of sight and ``theta`` is 0).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from aibo_common.spec import FORWARD, LEFT_FORWARD, LEFT_TURN, RIGHT_FORWARD, RIGHT_TURN

TURN_ANGLE = 0.55
"""|theta| (rad) above which the robot turns in place."""
ARC_ANGLE = 0.25
"""|theta| (rad) above which it arcs toward the ball (both thresholds chosen by a grid search
on 200 training seeds of the kinematic twin, checked on 60 of the MuJoCo env, on
2026-12-17, when ``theta`` became the pan target; the earlier 0.35 / 0.12 suited the
lagging joint angle and now zig-zag: 27.4 commands instead of 25.3 on those seeds)."""


def greedy_policy(observation: NDArray[np.float32]) -> int:
    """Command index for an observation ``[theta, d]`` (see the module docstring)."""
    theta, pixels = float(observation[0]), float(observation[1])
    if pixels <= 0:
        return LEFT_TURN if theta >= 0 else RIGHT_TURN
    return _steer(theta, TURN_ANGLE, ARC_ANGLE)


BEARING_TURN_ANGLE = 0.8
"""|true bearing| (rad) above which :func:`bearing_policy` turns in place."""
BEARING_ARC_ANGLE = 0.2
"""|true bearing| (rad) above which :func:`bearing_policy` arcs (both thresholds chosen by
a grid search on 30 training seeds, in a review of the learner on 2026-12-15)."""
UNSEEN_PAN = 0.02
"""|theta| (rad) below which, with ``d = 0``, the ball counts as not yet seen: ``theta`` (the
head's pan target) is exactly 0 until the first sighting; once the head has tracked the
ball, it holds the angle where the ball was lost."""


def _steer(angle: float, turn: float, arc: float) -> int:
    if abs(angle) > turn:
        return LEFT_TURN if angle > 0 else RIGHT_TURN
    if abs(angle) > arc:
        return LEFT_FORWARD if angle > 0 else RIGHT_FORWARD
    return FORWARD


def bearing_policy(observation: NDArray[np.float32]) -> int:
    """Privileged: steer by the ball's true bearing ``observation[2]`` (mode "privileged")."""
    return _steer(float(observation[2]), BEARING_TURN_ANGLE, BEARING_ARC_ANGLE)


def with_search_oracle(
    policy: Callable[[NDArray[np.float32]], int],
) -> Callable[[NDArray[np.float32]], int]:
    """Privileged: ``policy`` on ``[theta, d]``, told which way to turn before the first sighting.

    Until the ball has been seen (``d = 0`` and ``|theta| <`` :data:`UNSEEN_PAN`) the
    robot turns in place toward the ball's true bearing ``observation[2]`` (mode
    "privileged"); from then on ``policy`` gets ``observation[:2]`` and decides.

    Args:
        policy: A policy on ``[theta, d]``, e.g. the handcrafted controller's.
    """

    def oracle(observation: NDArray[np.float32]) -> int:
        theta, pixels = float(observation[0]), float(observation[1])
        if pixels <= 0 and abs(theta) < UNSEEN_PAN:
            return LEFT_TURN if float(observation[2]) >= 0 else RIGHT_TURN
        return policy(observation[:2])

    return oracle
