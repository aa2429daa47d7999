"""The task's contract: the facts every package of this project shares, stated once.

``envs``, ``fuzzy_agent`` and ``baselines`` import these names from here instead of
re-declaring them, so a sixth command, another image size or another episode length
is a change in one place. This module imports neither MuJoCo nor Gymnasium: reading
the contract costs nothing.

The physical model (``assets/aibo.xml``) is the source of truth for the camera: the
env reads the head camera's resolution from the model, so a scene with another
resolution gets matching observation bounds (through :func:`observation_high`) and
reward scale. :data:`CAMERA_WIDTH` and :data:`CAMERA_HEIGHT` are the shipped model's
(a test checks that they agree) for packages that must know them without MuJoCo.
"""

from __future__ import annotations

from enum import IntEnum
from fractions import Fraction
from typing import Final, Literal, get_args

ENV_ID: Final = "AiboApproachBall-v0"
"""The registered Gymnasium id of the MuJoCo env."""

COMMAND_NAMES: Final = ("forward", "left_forward", "right_forward", "left_turn", "right_turn")
"""The one-step walking commands, in the paper's (and the action space's) order: the one
list of commands (the enum, the indices, the action space and the gait tables follow it)."""
N_COMMANDS: Final = len(COMMAND_NAMES)
"""Size of the ``Discrete`` action space."""
# Built from COMMAND_NAMES, so a new name is a new member (mypy cannot see the members of a
# computed enum; the index names below are typed).
Command = IntEnum(  # type: ignore[misc]
    "Command", [(name.upper(), index) for index, name in enumerate(COMMAND_NAMES)]
)
"""The commands as an ``IntEnum`` (``Command.FORWARD == 0``), members in action order."""


def _command(name: str) -> int:
    """The index of the paper's command ``name`` (an ``ImportError`` naming it if it is gone)."""
    if name not in COMMAND_NAMES:  # pragma: no cover - a contract check
        raise ImportError(
            f"aibo_common.spec: the paper's command {name!r} is not in COMMAND_NAMES "
            f"{COMMAND_NAMES}; the scripted policies use it by name ({name.upper()})"
        )
    return Command[name.upper()]


FORWARD: Final = _command("forward")
LEFT_FORWARD: Final = _command("left_forward")
RIGHT_FORWARD: Final = _command("right_forward")
LEFT_TURN: Final = _command("left_turn")
RIGHT_TURN: Final = _command("right_turn")
"""The paper's command indices by name (members of :data:`Command`)."""

PAN_LIMIT: Final = 1.6
"""The head pan joint's range is [-PAN_LIMIT, PAN_LIMIT] rad; the observation's ``theta``."""

CAMERA_WIDTH: Final = 88
"""Head camera image width in pixels (the ERS-210's 88 x 60 colour-tracking image)."""
CAMERA_HEIGHT: Final = 60
"""Head camera image height in pixels."""
CAMERA_PIXELS: Final = CAMERA_WIDTH * CAMERA_HEIGHT
"""Pixels of the head camera image (5280): the largest ball size ``d`` and the reward scale."""
GOAL_IMAGE_SHARE: Final = Fraction(1500, 88 * 60)
"""The goal size as a share of the image, ``d* / N``: how much of the image the ball fills
when the robot has reached it (1500 of the 88 x 60 image's 5280 pixels, 28.4 %; with the
head at the ball, 0.15-0.3 m away, it fills ~2000). A ball's pixel count grows with the
image's, so the goal is a share: a camera of another resolution gets the same task."""
RESET_OPTIONS: Final = ("ball_xy",)
"""The ``reset(options=...)`` keys of every single env: ``ball_xy`` places the ball."""

MAX_EPISODE_STEPS: Final = 200
"""Commands per episode before the registered ``TimeLimit`` truncates it."""

DEFAULT_GAMMA: Final = 0.99
"""Discount of the env's absorbing value, and the default of every learner that uses one."""

EPISODE_ENDINGS: Final = ("absorbing", "terminate", "continue")
"""What happens when the ball fills ``goal_ball_pixels`` (see the env's Rewards section)."""
EpisodeEnding = Literal["absorbing", "terminate", "continue"]
"""The type of an episode ending (one of :data:`EPISODE_ENDINGS`)."""
if get_args(EpisodeEnding) != EPISODE_ENDINGS:  # pragma: no cover - a contract check
    raise ImportError(
        f"aibo_common.spec: EpisodeEnding {get_args(EpisodeEnding)} != EPISODE_ENDINGS "
        f"{EPISODE_ENDINGS}: list every ending in both (and give it a rule in "
        "aibo_common.task.ENDING_RULES)"
    )

EVAL_SEED_BASE: Final = 1_000_000
"""Held-out evaluation episode ``i`` is reset with seed ``EVAL_SEED_BASE + i``.

Training uses only seeds below this value."""
EVAL_EPISODES: Final = 100
"""Episodes of the standard held-out evaluation."""

OBSERVATION_NAMES: Final = ("theta", "d")
"""The observation's components, in order: head pan angle (rad), ball size (px)."""

MEMORY_OBSERVATION_NAMES: Final = (
    *OBSERVATION_NAMES,
    "seen_theta",
    "seen_d",
    *(f"since_{name}" for name in COMMAND_NAMES),
)
"""The memory observation's components (:mod:`envs.memory`), in order: ``[theta, d]``; the
pan angle (rad) and ball size (px) at the last sighting (``d > 0``; both 0 before the
first); and how many of each command (in :data:`COMMAND_NAMES` order) the robot gave since
then (since the reset before the first sighting; all 0 while the ball is in view). Only
what the robot itself senses and did: nothing privileged."""
MEMORY_COUNT_LIMIT: Final = MAX_EPISODE_STEPS
"""The memory observation's command counts saturate here (the episode's command limit)."""


def default_goal_ball_pixels(camera_pixels: int = CAMERA_PIXELS) -> int:
    """The default goal size (px) of a camera with ``camera_pixels`` pixels.

    :data:`GOAL_IMAGE_SHARE` of the image, rounded to a whole pixel (at least 1): 1500 for
    the shipped 88 x 60 camera, 375 for 44 x 30, 6000 for 176 x 120.
    """
    return max(1, round(GOAL_IMAGE_SHARE * camera_pixels))


DEFAULT_GOAL_BALL_PIXELS: Final = default_goal_ball_pixels()
"""The default goal size of the shipped camera (px): ``goal_ball_pixels``' default."""


def command_range_text() -> str:
    """How error messages name the valid actions, e.g. ``"0..4"``."""
    return f"0..{N_COMMANDS - 1}"


def observation_high(camera_pixels: int = CAMERA_PIXELS) -> tuple[float, float]:
    """Upper bounds of ``[theta, d]`` (the lower bounds are ``-PAN_LIMIT`` and 0)."""
    return (PAN_LIMIT, float(camera_pixels))
