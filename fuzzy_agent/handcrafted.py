r"""The handcrafted approach-the-ball controller (the paper's starting point).

**Inputs and signs.** State ``[theta, d]`` as the env observes it:

- ``theta``: head pan angle in radians on :math:`[-1.6, 1.6]`; positive means
  the ball is to the robot's *left* (counter-clockwise seen from above). When
  the ball is lost the pan angle keeps its last value. Sets, left to right on
  the axis: ``Right`` (negative), ``Zero``, ``Left`` (positive).
- ``d``: ball size in pixels on :math:`[0, 5280]` (88 x 60 image); ``d = 0``
  means not visible. Typical sizes with the head on the ball: ~2000 px at
  0.15-0.3 m, ~400 at 0.3-0.5 m, ~110 at 0.5-1 m, ~19 at 1-2 m, ~7 at 2-3 m.
  Sets: ``Small`` (the ball is not visible: a triangle on ``[0, 3]`` px),
  ``Middle`` (visible, far to medium), ``Large`` (close; the env's goal is
  1500 px). The axis is very skewed, so the breakpoints crowd near 0.

**Membership functions** (quadruples ``(a, b, c, d)``, a partition of unity):

========  ==============================  ===============================
set       theta (rad)                     set     d (px)
========  ==============================  ===============================
Right     (-1.6, -1.6, -0.465, -0.005)    Small   (0, 0, 0, 3)
Zero      (-0.465, -0.005, 0.005, 0.465)  Middle  (0, 3, 250, 1000)
Left      (0.005, 0.465, 1.6, 1.6)        Large   (250, 1000, 5280, 5280)
========  ==============================  ===============================

**Command axis.** Singletons, listed in the env's command order so the
nearest-singleton index *is* the env action: 0 ``forward`` at 0,
1 ``left_forward`` at +1, 2 ``right_forward`` at -1, 3 ``left_turn`` at +2,
4 ``right_turn`` at -2. Positive = turn left, like ``theta``. A tie
(e.g. ``a = 0.5``) picks the first listed, i.e. the gentler command.

**Rules** (rows theta, columns d):

=========  ============  ==============  ============
theta      Small         Middle          Large
=========  ============  ==============  ============
Right      right_turn    right_forward   right_turn
Zero       left_turn     forward         forward
Left       left_turn     left_forward    left_turn
=========  ============  ==============  ============

The paper's heuristic: turn in place toward the ball when the angle is large
and the ball is close (Large); otherwise move forward, arcing toward it
(Middle). A lost ball (Small) is searched for by turning in place toward the
side it was last seen (the pan angle holds), to the left when that side is
unknown (``theta`` near 0, as at the start of an episode). With ``d`` in the
Large core and ``theta`` in the ``Zero``/``Left`` overlap :math:`(0.005, 0.465)`,
:math:`a = 2 \mu_{Left}(\theta)`: forward below :math:`\theta = 0.12`, an arc
up to 0.35 and a turn beyond, the thresholds of a scripted greedy policy. In
the Middle core :math:`a = \mu_{Left}(\theta)`: forward below 0.235, else an arc.

Measured on ``AiboApproachBall-v0`` (defaults, seeds 0-99): see docs/fuzzy.md.
"""

from __future__ import annotations

from enum import IntEnum

from fuzzy_agent.actor import FuzzyActor
from fuzzy_agent.outputs import SingletonOutput
from fuzzy_agent.rules import RuleTable
from fuzzy_agent.variables import InputVariable


class Command(IntEnum):
    """The env's discrete walking commands (action indices)."""

    FORWARD = 0
    LEFT_FORWARD = 1
    RIGHT_FORWARD = 2
    LEFT_TURN = 3
    RIGHT_TURN = 4


THETA_RANGE = (-1.6, 1.6)
THETA_SETS = ("Right", "Zero", "Left")
THETA_BREAKPOINTS = (-0.465, -0.005, 0.005, 0.465)
BALL_SIZE_RANGE = (0.0, 5280.0)
BALL_SIZE_SETS = ("Small", "Middle", "Large")
BALL_SIZE_BREAKPOINTS = (0.0, 3.0, 250.0, 1000.0)
COMMAND_AXIS = (
    ("forward", 0.0),
    ("left_forward", 1.0),
    ("right_forward", -1.0),
    ("left_turn", 2.0),
    ("right_turn", -2.0),
)
RULES = (
    ("right_turn", "right_forward", "right_turn"),
    ("left_turn", "forward", "forward"),
    ("left_turn", "left_forward", "left_turn"),
)


def handcrafted_inputs() -> tuple[InputVariable, InputVariable]:
    """The handcrafted ``(theta, d)`` input partitions."""
    theta = InputVariable.from_breakpoints("theta", *THETA_RANGE, THETA_SETS, THETA_BREAKPOINTS)
    size = InputVariable.from_breakpoints(
        "d", *BALL_SIZE_RANGE, BALL_SIZE_SETS, BALL_SIZE_BREAKPOINTS
    )
    return theta, size


def command_output() -> SingletonOutput:
    """The five command singletons, in the env's command order."""
    return SingletonOutput.from_pairs("command", COMMAND_AXIS)


def handcrafted_actor() -> FuzzyActor:
    """The handcrafted approach-the-ball controller described in the module docstring."""
    theta, size = handcrafted_inputs()
    output = command_output()
    return FuzzyActor((theta, size), output, RuleTable.from_names(RULES, theta, size, output))
