"""The task kwargs of ``AiboApproachBall-v0`` and its twin: one dataclass, one set of checks.

Both envs take these keyword arguments with the same defaults, ranges and error messages
(the project's strict checks, :mod:`aibo_common.validation`); each env adds its own (the
MuJoCo env its model file, timestep, fall thresholds and rendering). The limits that
depend on the model are checked where the model is known: ``goal_ball_pixels`` against
the camera's pixels (:meth:`TaskOptions.task`) and, for the MuJoCo env, ``num_obstacles``
against the scene's obstacle bodies.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

from aibo_common import spec
from aibo_common.task import BallApproachTask
from aibo_common.validation import check_bool, check_choice, check_float, check_int, check_range
from envs import constants as C

BALL_DISTANCE_LIMITS = (0.2, 3.5)
"""Bounds of ``ball_distance_range`` (m): clear of the robot, inside the field."""
MAX_OBSTACLES = len(C.OBSTACLE_BODIES)
"""Obstacle bodies in the shipped scene: the largest ``num_obstacles``."""
HEAD_UPDATES_LIMITS = (1, 25)
"""Bounds of ``head_updates_per_command`` (at most one update every other control tick)."""


@dataclass(frozen=True)
class TaskOptions:
    """The task kwargs both envs share (checked on construction, stored in plain types).

    Raises:
        TypeError, ValueError: If a value is of the wrong type or out of range, naming
            the argument, the value and what is allowed.
    """

    episode_ending: spec.EpisodeEnding = "absorbing"
    """``"absorbing"``, ``"terminate"`` or ``"continue"``: what reaching the ball does."""
    gamma: float = spec.DEFAULT_GAMMA
    """Discount of the absorbing value, in [0, 1)."""
    goal_ball_pixels: int | None = None
    """Ball size (px) that counts as reaching the ball, in 1..the camera's pixels; None:
    ``aibo_common.spec.GOAL_IMAGE_SHARE`` of the camera's image (1500 px for 88 x 60)."""
    ball_distance_range: tuple[float, float] = (0.5, 3.0)
    """Start distance of the ball from the torso (m), within :data:`BALL_DISTANCE_LIMITS`."""
    ball_bearing_range: tuple[float, float] = (-math.pi, math.pi)
    """Start bearing of the ball (rad, positive left), within [-pi, pi]."""
    num_obstacles: int = 0
    """Robot-sized cylinders that can hide the ball, stop or topple the robot (0..3)."""
    head_updates_per_command: int = 4
    """Tracker updates per command (the last one at the command's end), 1..25."""
    tracker_gain: float = 1.0
    """Share of the ball's angular offset the tracker corrects per update, in (0, 1]."""
    randomize_dynamics: bool = False
    """Draw friction, torso mass and servo gains at each reset (the twin: their measured
    per-episode gait bias)."""

    def __post_init__(self) -> None:
        check_choice("episode_ending", self.episode_ending, spec.EPISODE_ENDINGS)
        goal = self.goal_ball_pixels
        values = {
            "gamma": check_float("gamma", self.gamma, 0.0, 1.0, high_open=True),
            "goal_ball_pixels": None if goal is None else check_int("goal_ball_pixels", goal),
            "ball_distance_range": check_range(
                "ball_distance_range", self.ball_distance_range, *BALL_DISTANCE_LIMITS
            ),
            "ball_bearing_range": check_range(
                "ball_bearing_range", self.ball_bearing_range, -math.pi, math.pi
            ),
            "num_obstacles": check_int("num_obstacles", self.num_obstacles, 0, MAX_OBSTACLES),
            "head_updates_per_command": check_int(
                "head_updates_per_command", self.head_updates_per_command, *HEAD_UPDATES_LIMITS
            ),
            "tracker_gain": check_float("tracker_gain", self.tracker_gain, 0.0, 1.0, low_open=True),
            "randomize_dynamics": check_bool("randomize_dynamics", self.randomize_dynamics),
        }
        for name, value in values.items():
            object.__setattr__(self, name, value)

    def task(self, camera_pixels: int = spec.CAMERA_PIXELS) -> BallApproachTask:
        """The task object (reward, termination) for a camera of ``camera_pixels`` pixels.

        Raises:
            ValueError: If ``goal_ball_pixels`` exceeds ``camera_pixels``.
        """
        return BallApproachTask(
            self.goal_ball_pixels, self.episode_ending, self.gamma, camera_pixels=camera_pixels
        )

    def to_dict(self) -> dict[str, Any]:
        """The options as keyword arguments."""
        return asdict(self)
