"""The twin's kwargs and inputs, checked with the project's shared validators.

The kwargs are those of ``AiboApproachBall-v0`` that a kinematic model has, with the
same defaults, ranges and error messages (:mod:`envs.validation`, :class:`aibo_common.task.BallApproachTask`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from aibo_common import spec
from aibo_common.task import DEFAULT_GOAL_BALL_PIXELS, BallApproachTask
from aibo_common.validation import check_bool, check_choice, check_float, check_int, check_range
from envs.kinematic.simulator import MAX_OBSTACLES, TaskSettings


@dataclass(frozen=True)
class TwinOptions:
    """The task kwargs of ``AiboApproachBallKinematic-v0`` (checked on construction)."""

    episode_ending: spec.EpisodeEnding = "absorbing"
    """``"absorbing"``, ``"terminate"`` or ``"continue"`` (see the MuJoCo env)."""
    gamma: float = spec.DEFAULT_GAMMA
    """Discount of the absorbing value."""
    goal_ball_pixels: int = DEFAULT_GOAL_BALL_PIXELS
    """Ball size (px) that counts as reaching the ball."""
    ball_distance_range: tuple[float, float] = (0.5, 3.0)
    """Start distance of the ball (m), within 0.2..3.5."""
    ball_bearing_range: tuple[float, float] = (-math.pi, math.pi)
    """Start bearing of the ball (rad)."""
    num_obstacles: int = 0
    """Obstacles that can hide the ball (0-3)."""
    head_updates_per_command: int = 4
    """Tracker updates per command."""
    tracker_gain: float = 1.0
    """Share of the angular error the tracker corrects per update, in (0, 1]."""
    randomize_dynamics: bool = False
    """Per-episode gait bias as measured under MuJoCo's domain randomisation."""

    def __post_init__(self) -> None:
        task = self.task()  # checks goal_ball_pixels, episode_ending, gamma
        values = {
            "episode_ending": task.episode_ending,
            "gamma": task.gamma,
            "goal_ball_pixels": task.goal_ball_pixels,
            "ball_distance_range": check_range(
                "ball_distance_range", self.ball_distance_range, 0.2, 3.5
            ),
            "ball_bearing_range": check_range(
                "ball_bearing_range", self.ball_bearing_range, -math.pi, math.pi
            ),
            "num_obstacles": check_int("num_obstacles", self.num_obstacles, 0, MAX_OBSTACLES),
            "head_updates_per_command": check_int(
                "head_updates_per_command", self.head_updates_per_command, 1, 25
            ),
            "tracker_gain": check_float("tracker_gain", self.tracker_gain, 0.0, 1.0, low_open=True),
            "randomize_dynamics": check_bool("randomize_dynamics", self.randomize_dynamics),
        }
        for name, value in values.items():
            object.__setattr__(self, name, value)

    def task(self) -> BallApproachTask:
        """The task object (reward, termination) these options describe."""
        check_choice("episode_ending", self.episode_ending, spec.EPISODE_ENDINGS)
        return BallApproachTask(self.goal_ball_pixels, self.episode_ending, self.gamma)

    def settings(self) -> TaskSettings:
        """The simulator's settings."""
        return TaskSettings(
            task=self.task(),
            ball_distance_range=self.ball_distance_range,
            ball_bearing_range=self.ball_bearing_range,
            num_obstacles=self.num_obstacles,
            randomize_dynamics=self.randomize_dynamics,
            head_updates_per_command=self.head_updates_per_command,
            tracker_gain=self.tracker_gain,
        )


def observation_space() -> spaces.Box:
    """``Box([-PAN_LIMIT, 0], [PAN_LIMIT, CAMERA_PIXELS])``, as the MuJoCo env's."""
    high = spec.observation_high()
    return spaces.Box(
        low=np.array([-spec.PAN_LIMIT, 0.0], dtype=np.float32),
        high=np.array(high, dtype=np.float32),
        dtype=np.float32,
    )


def validate_actions(actions: Any, num_envs: int) -> NDArray[np.int64]:
    """A batch of command indices: an integer array of shape ``(num_envs,)`` in range."""
    allowed = spec.command_range_text()
    array = np.asarray(actions)
    if (
        array.shape != (num_envs,)
        or not np.issubdtype(array.dtype, np.integer)
        or array.dtype == np.bool_
    ):
        raise TypeError(
            f"actions must be an integer array of shape ({num_envs},) in {allowed}, got shape "
            f"{array.shape} and dtype {array.dtype}"
        )
    bad = (array < 0) | (array >= spec.N_COMMANDS)
    if bad.any():
        raise ValueError(
            f"actions {array[bad][:5].tolist()} are out of range; allowed: {allowed} "
            f"({', '.join(spec.COMMAND_NAMES)})"
        )
    return array.astype(np.int64, copy=False)
