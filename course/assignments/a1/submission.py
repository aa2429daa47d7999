"""Assignment 1: meet the env and write a fuzzy controller by hand.

Fill in the two TODOs, then grade yourself on the public seeds::

    python -m course.grade a1 path/to/this/folder      # or: python submission.py

The handout is README.md beside this file.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from aibo_common.spec import CAMERA_PIXELS, COMMAND_NAMES, OBSERVATION_NAMES, PAN_LIMIT  # noqa: F401
from fuzzy_agent import FuzzyActor, InputVariable, RuleTable, SingletonOutput  # noqa: F401


def reward_from_observation(observation: NDArray[np.float32]) -> float:
    """The paper's reward after a command, computed from the observation ``[theta, d]``.

    Args:
        observation: ``[theta, d]`` as ``env.step`` returns it.

    Returns:
        The reward the env pays for the ball's size (``info["reward_ball_size"]``).
    """
    # TODO(1a): the reward is the share of the camera image the ball fills.
    raise NotImplementedError(
        "TODO(1a) in reward_from_observation: return the share of the camera image the "
        "ball fills, from the observation [theta, d] (see aibo_common.spec.CAMERA_PIXELS)"
    )


def make_actor() -> FuzzyActor:
    """Your fuzzy controller: input partitions for theta and d, command singletons, rules.

    Returns:
        A ``fuzzy_agent.FuzzyActor`` whose command for an observation is the env action.
    """
    # TODO(1b): build it with the fuzzy_agent core, for example
    #   theta = InputVariable.from_breakpoints("theta", -PAN_LIMIT, PAN_LIMIT,
    #                                          ("Right", "Zero", "Left"), (c1, d1, c2, d2))
    #   size = InputVariable.from_breakpoints("d", 0.0, CAMERA_PIXELS, (...), (...))
    #   output = SingletonOutput.from_pairs("command", [(name, position), ...])
    #   rules = RuleTable.from_names(rows, theta, size, output)
    #   return FuzzyActor((theta, size), output, rules)
    # Not the shipped fuzzy_agent.handcrafted_actor(): the grader refuses it.
    raise NotImplementedError(
        "TODO(1b) in make_actor: build your fuzzy controller (input partitions for theta "
        "and d, five command singletons in the env's order, one rule per pair of sets)"
    )


if __name__ == "__main__":
    from course.grade import main

    sys.exit(main(["a1", str(Path(__file__).resolve().parent), *sys.argv[1:]]))
