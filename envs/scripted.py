"""A scripted greedy policy that reads only the observation ``[theta, d]``.

A reference point for learners (and the policy of the demo, the video example and the
throughput benchmark): search by turning toward the side the ball was last seen (the
pan angle holds it while the ball is out of sight), turn in place when the ball is far
to the side, arc when it is a little off, walk forward when it is ahead.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from envs.spec import FORWARD, LEFT_FORWARD, LEFT_TURN, RIGHT_FORWARD, RIGHT_TURN

TURN_ANGLE = 0.35
"""|theta| (rad) above which the robot turns in place."""
ARC_ANGLE = 0.12
"""|theta| (rad) above which it arcs toward the ball."""


def greedy_policy(observation: NDArray[np.float32]) -> int:
    """Command index for an observation ``[theta, d]`` (see the module docstring)."""
    theta, pixels = float(observation[0]), float(observation[1])
    if pixels <= 0:
        return LEFT_TURN if theta >= 0 else RIGHT_TURN
    if abs(theta) > TURN_ANGLE:
        return LEFT_TURN if theta > 0 else RIGHT_TURN
    if abs(theta) > ARC_ANGLE:
        return LEFT_FORWARD if theta > 0 else RIGHT_FORWARD
    return FORWARD
