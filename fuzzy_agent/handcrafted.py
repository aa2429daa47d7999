r"""The handcrafted approach-the-ball controller (the paper's starting point).

**Inputs and signs.** State ``[theta, d]`` as the env observes it:

- ``theta``: head pan angle in radians on :math:`[-1.6, 1.6]`
  (``aibo_common.spec.PAN_LIMIT``); positive means
  the ball is to the robot's *left* (counter-clockwise seen from above). When
  the ball is lost the pan angle keeps its last value. Sets, left to right on
  the axis: ``Right`` (negative), ``Zero``, ``Left`` (positive).
- ``d``: ball size in pixels on :math:`[0, 5280]` (88 x 60 image,
  ``aibo_common.spec.CAMERA_PIXELS``); ``d = 0``
  means not visible. Typical sizes with the head on the ball: ~2000 px at
  0.15-0.3 m, ~400 at 0.3-0.5 m, ~110 at 0.5-1 m, ~19 at 1-2 m, ~7 at 2-3 m.
  Sets: ``Small`` (the ball is not visible: a triangle on ``[0, 3]`` px),
  ``Middle`` (visible, far to medium), ``Large`` (close; the env's goal is
  ``aibo_common.spec.GOAL_IMAGE_SHARE`` of the image, 1500 px). The axis is very
  skewed, so the breakpoints crowd near 0.

**Membership functions** (quadruples ``(a, b, c, d)``, a partition of unity), for the
shipped 88 x 60 camera; the ball-size breakpoints are shares of the image
(:data:`BALL_SIZE_SHARES`), so a camera of ``N`` pixels gets them times ``N``
(``handcrafted_actor(camera_pixels=N)``: the same controller seeing the same ball):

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

from fractions import Fraction

import numpy as np

from aibo_common import spec
from aibo_common.spec import Command as Command  # re-exported: the controller's commands
from fuzzy_agent.actor import FuzzyActor
from fuzzy_agent.critic import FuzzyCritic
from fuzzy_agent.outputs import SingletonOutput
from fuzzy_agent.rules import RuleTable
from fuzzy_agent.variables import InputVariable

THETA_RANGE = (-spec.PAN_LIMIT, spec.PAN_LIMIT)
"""The pan angle's range (rad): the env's observation bounds."""
THETA_SETS = ("Right", "Zero", "Left")
THETA_BREAKPOINTS = (-0.465, -0.005, 0.005, 0.465)
BALL_SIZE_SETS = ("Small", "Middle", "Large")
BALL_SIZE_SHARES = tuple(Fraction(px, 88 * 60) for px in (0, 3, 250, 1000))
"""The ball-size breakpoints as shares of the image: 0, 3, 250 and 1000 of the 88 x 60
image's 5280 pixels (a ball's pixel count grows with the image's)."""


def ball_size_breakpoints(camera_pixels: int = spec.CAMERA_PIXELS) -> tuple[float, ...]:
    """The ball-size breakpoints (px) for a camera of ``camera_pixels`` pixels.

    Exactly ``(0, 3, 250, 1000)`` for the shipped 88 x 60 camera.
    """
    return tuple(float(share * camera_pixels) for share in BALL_SIZE_SHARES)


BALL_SIZE_RANGE = (0.0, float(spec.CAMERA_PIXELS))
"""The ball size's range (px) for the shipped camera: 0 to every pixel of its image."""
BALL_SIZE_BREAKPOINTS = ball_size_breakpoints()
"""The ball-size breakpoints (px) for the shipped camera."""
COMMAND_POSITIONS = {
    "forward": 0.0,
    "left_forward": 1.0,
    "right_forward": -1.0,
    "left_turn": 2.0,
    "right_turn": -2.0,
}
"""Where each command sits on the output axis (positive = turn left): a design choice."""
_unplaced = [name for name in spec.COMMAND_NAMES if name not in COMMAND_POSITIONS]
_unknown = [name for name in COMMAND_POSITIONS if name not in spec.COMMAND_NAMES]
if _unplaced or _unknown:
    raise ImportError(  # a new env command needs a place on the axis and a rule decision
        f"fuzzy_agent.handcrafted does not match the env's commands {spec.COMMAND_NAMES}: "
        + "; ".join(
            [f"give {name!r} a position in COMMAND_POSITIONS" for name in _unplaced]
            + [f"remove {name!r} from COMMAND_POSITIONS" for name in _unknown]
        )
        + " (and decide whether a rule of RULES uses it)"
    )
COMMAND_AXIS = tuple((name, COMMAND_POSITIONS[name]) for name in spec.COMMAND_NAMES)
"""The output singletons ``(name, position)`` in the env's command order."""
RULES = (
    ("right_turn", "right_forward", "right_turn"),
    ("left_turn", "forward", "forward"),
    ("left_turn", "left_forward", "left_turn"),
)


def handcrafted_inputs(
    camera_pixels: int = spec.CAMERA_PIXELS,
) -> tuple[InputVariable, InputVariable]:
    """The handcrafted ``(theta, d)`` input partitions for a camera of ``camera_pixels``."""
    theta = InputVariable.from_breakpoints("theta", *THETA_RANGE, THETA_SETS, THETA_BREAKPOINTS)
    size = InputVariable.from_breakpoints(
        "d", 0.0, float(camera_pixels), BALL_SIZE_SETS, ball_size_breakpoints(camera_pixels)
    )
    return theta, size


def command_output() -> SingletonOutput:
    """The five command singletons, in the env's command order."""
    return SingletonOutput.from_pairs("command", COMMAND_AXIS)


def handcrafted_actor(camera_pixels: int = spec.CAMERA_PIXELS) -> FuzzyActor:
    """The handcrafted approach-the-ball controller described in the module docstring.

    Args:
        camera_pixels: Pixels of the camera image the controller sees (the range of its
            ball-size input; its breakpoints scale with it).
    """
    theta, size = handcrafted_inputs(camera_pixels)
    output = command_output()
    return FuzzyActor((theta, size), output, RuleTable.from_names(RULES, theta, size, output))


HANDCRAFTED_CRITIC_BASE = (0.01, 0.05, 0.3)
"""Handcrafted critic values for ball size Small, Middle, Large (``theta`` Zero)."""
HANDCRAFTED_CRITIC_SIDE_FACTOR = 0.7
"""Factor on those values when ``theta`` is Left or Right (the ball is off to one side)."""


def handcrafted_critic(actor: FuzzyActor | None = None) -> FuzzyCritic:
    r"""The initial critic: an actor's (fixed) input partition and heuristic values.

    Rule :math:`(j, k)` (``theta`` set :math:`j` in Right, Zero, Left; ball size
    :math:`k` in Small, Middle, Large) gets
    :math:`v_{jk} = w_j\, b_k`, :math:`b = (0.01, 0.05, 0.3)`
    (:data:`HANDCRAFTED_CRITIC_BASE`: the larger the ball, the nearer the goal
    and its reward of about 0.28) and :math:`w = (0.7, 1, 0.7)`
    (:data:`HANDCRAFTED_CRITIC_SIDE_FACTOR`: a ball off to the side needs a turn first).

    Args:
        actor: Actor whose inputs to copy (default: the handcrafted one; must have 3 x 3 sets).

    Returns:
        A new critic.

    Raises:
        ValueError: If the actor does not have 3 x 3 input sets.
    """
    inputs = (actor or handcrafted_actor()).inputs
    if (inputs[0].n_sets, inputs[1].n_sets) != (3, 3):
        raise ValueError(
            f"handcrafted_critic needs 3 x 3 sets, got {inputs[0].n_sets} x {inputs[1].n_sets}"
        )
    side = HANDCRAFTED_CRITIC_SIDE_FACTOR
    values = np.outer([side, 1.0, side], HANDCRAFTED_CRITIC_BASE)
    return FuzzyCritic(inputs, values)


# --- the remembering controller (issue 26) ----------------------------------------------

REMEMBERING_SETS = ("LostLong", *BALL_SIZE_SETS)
"""The memory input's sets (:mod:`fuzzy_agent.memory`, ``d_or_lost``), left to right:
``LostLong`` (out of view for more than a full turn), then the ball-size sets."""
LOST_BREAKPOINTS = (-18.0, -14.0)
"""Where ``LostLong`` takes over from ``Small`` on the memory axis: 14 to 18 commands
without a sighting. A turn in place is 25 degrees (``envs.constants.NOMINAL_DISPLACEMENT``),
so 14.4 turns are a full circle: beyond it, turning in place has looked everywhere."""
REMEMBERING_RULES = (
    ("right_forward", *RULES[0]),
    ("forward", *RULES[1]),
    ("left_forward", *RULES[2]),
)
"""The handcrafted rules with a ``LostLong`` column in front: a full circle of turning in
place has not found the ball, so it is not in view from here (out of range, or beside
the robot below the camera): walk on, arcing toward the side it was last seen
(``theta``), to see it from elsewhere."""


def remembering_inputs(
    camera_pixels: int = spec.CAMERA_PIXELS,
) -> tuple[InputVariable, InputVariable]:
    """The remembering controller's ``(theta, d_or_lost)`` input partitions.

    ``theta`` is the handcrafted one; ``d_or_lost`` (:mod:`fuzzy_agent.memory`) has the
    handcrafted ball-size sets on its positive half, ``Small`` widened down to
    :data:`LOST_BREAKPOINTS`, and ``LostLong`` below.
    """
    from fuzzy_agent.memory import LOST_LIMIT, MEMORY_INPUT

    theta, _size = handcrafted_inputs(camera_pixels)
    memory = InputVariable.from_breakpoints(
        MEMORY_INPUT,
        -LOST_LIMIT,
        float(camera_pixels),
        REMEMBERING_SETS,
        (*LOST_BREAKPOINTS, *ball_size_breakpoints(camera_pixels)),
    )
    return theta, memory


def remembering_actor(camera_pixels: int = spec.CAMERA_PIXELS) -> FuzzyActor:
    """The handcrafted controller with a memory input: :data:`REMEMBERING_RULES`.

    While the ball is in view, or lost for up to 14 commands, it commands exactly what
    the handcrafted controller commands (the same sets and rules on that part of the
    axis); after 18 commands without a sighting it walks on, arcing toward ``theta``.
    """
    theta, memory = remembering_inputs(camera_pixels)
    output = command_output()
    return FuzzyActor(
        (theta, memory), output, RuleTable.from_names(REMEMBERING_RULES, theta, memory, output)
    )


REMEMBERING_CRITIC_LOST = 0.005
"""The remembering critic's value of ``LostLong`` (``theta`` Zero): below ``Small``'s."""


def remembering_critic(actor: FuzzyActor | None = None) -> FuzzyCritic:
    """The remembering controller's initial critic: the handcrafted critic's, and ``LostLong``.

    :func:`handcrafted_critic`'s values with a ``LostLong`` column of
    :data:`REMEMBERING_CRITIC_LOST` (times the side factor).

    Args:
        actor: Actor whose inputs to copy (default: :func:`remembering_actor`; 3 x 4 sets).

    Raises:
        ValueError: If the actor does not have 3 x 4 input sets.
    """
    inputs = (actor or remembering_actor()).inputs
    if (inputs[0].n_sets, inputs[1].n_sets) != (3, 4):
        raise ValueError(
            f"remembering_critic needs 3 x 4 sets, got {inputs[0].n_sets} x {inputs[1].n_sets}"
        )
    side = HANDCRAFTED_CRITIC_SIDE_FACTOR
    base = (REMEMBERING_CRITIC_LOST, *HANDCRAFTED_CRITIC_BASE)
    return FuzzyCritic(inputs, np.outer([side, 1.0, side], base))
