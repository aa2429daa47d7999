"""Assignment 1 reference solution: the ball-size reward and a hand-written fuzzy controller."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from aibo_common.spec import CAMERA_PIXELS, COMMAND_NAMES, OBSERVATION_NAMES, PAN_LIMIT
from fuzzy_agent import FuzzyActor, InputVariable, RuleTable, SingletonOutput


def reward_from_observation(observation: NDArray[np.float32]) -> float:
    """The paper's reward ``d / (88 * 60)``: the share of the image the ball fills."""
    return float(observation[OBSERVATION_NAMES.index("d")]) / CAMERA_PIXELS


def make_actor() -> FuzzyActor:
    """Three pan-angle sets x four ball-size sets, twelve rules.

    A lost ball (``d`` below 2 px) is searched for by turning toward the side it was last
    seen on; a far or middle ball is approached on an arc toward it; a near ball that is
    off to one side is turned to in place, straight ahead it is walked onto.
    """
    theta = InputVariable.from_breakpoints(
        "theta", -PAN_LIMIT, PAN_LIMIT, ("Right", "Zero", "Left"), (-0.4, -0.02, 0.02, 0.4)
    )
    size = InputVariable.from_breakpoints(
        "d", 0.0, float(CAMERA_PIXELS), ("Lost", "Far", "Middle", "Near"),
        (0.0, 2.0, 30.0, 120.0, 400.0, 1200.0),
    )  # fmt: skip
    # The command axis: positive turns left, like theta; singletons in the env's order.
    axis = dict(zip(COMMAND_NAMES, (0.0, 1.0, -1.0, 2.0, -2.0), strict=True))
    output = SingletonOutput.from_pairs("command", list(axis.items()))
    rows = (
        ("right_turn", "right_forward", "right_forward", "right_turn"),  # Right
        ("left_turn", "forward", "forward", "forward"),  # Zero
        ("left_turn", "left_forward", "left_forward", "left_turn"),  # Left
    )
    return FuzzyActor((theta, size), output, RuleTable.from_names(rows, theta, size, output))


if __name__ == "__main__":
    from course.grade import main

    sys.exit(main(["a1", str(Path(__file__).resolve().parent), *sys.argv[1:]]))
