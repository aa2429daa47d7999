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

from typing import Final, Literal

ENV_ID: Final = "AiboApproachBall-v0"
"""The registered Gymnasium id of the MuJoCo env."""

COMMAND_NAMES: Final = ("forward", "left_forward", "right_forward", "left_turn", "right_turn")
"""The one-step walking commands, in the paper's (and the action space's) order."""
N_COMMANDS: Final = len(COMMAND_NAMES)
"""Size of the ``Discrete`` action space."""
FORWARD, LEFT_FORWARD, RIGHT_FORWARD, LEFT_TURN, RIGHT_TURN = range(N_COMMANDS)
"""Command indices by name (the order of :data:`COMMAND_NAMES`)."""

PAN_LIMIT: Final = 1.6
"""The head pan joint's range is [-PAN_LIMIT, PAN_LIMIT] rad; the observation's ``theta``."""

CAMERA_WIDTH: Final = 88
"""Head camera image width in pixels (the ERS-210's 88 x 60 colour-tracking image)."""
CAMERA_HEIGHT: Final = 60
"""Head camera image height in pixels."""
CAMERA_PIXELS: Final = CAMERA_WIDTH * CAMERA_HEIGHT
"""Pixels of the head camera image (5280): the largest ball size ``d`` and the reward scale."""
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

EVAL_SEED_BASE: Final = 1_000_000
"""Held-out evaluation episode ``i`` is reset with seed ``EVAL_SEED_BASE + i``.

Training uses only seeds below this value."""
EVAL_EPISODES: Final = 100
"""Episodes of the standard held-out evaluation."""

OBSERVATION_NAMES: Final = ("theta", "d")
"""The observation's components, in order: head pan angle (rad), ball size (px)."""


def command_range_text() -> str:
    """How error messages name the valid actions, e.g. ``"0..4"``."""
    return f"0..{N_COMMANDS - 1}"


def observation_high(camera_pixels: int = CAMERA_PIXELS) -> tuple[float, float]:
    """Upper bounds of ``[theta, d]`` (the lower bounds are ``-PAN_LIMIT`` and 0)."""
    return (PAN_LIMIT, float(camera_pixels))
