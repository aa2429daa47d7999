"""``AiboApproachBallKinematic-v0`` and ``-v1``: the single env, a batch of one twin."""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from aibo_common.spec import N_COMMANDS, OBSERVATION_NAMES, RESET_OPTIONS
from aibo_common.task import BallApproachTask
from aibo_common.validation import check_choice
from envs.docfacts import fill
from envs.kinematic import model as M
from envs.kinematic.options import observation_space
from envs.kinematic.simulator import TwinBatch
from envs.options import TaskOptions
from envs.validation import ResetNeededError, check_action, check_ball_xy, check_reset_options

_ONE = np.zeros(1, dtype=np.int64)


class AiboApproachBallKinematicEnv(gym.Env[NDArray[np.float32], np.int64]):
    r"""A kinematic twin of ``AiboApproachBall-v0``, fitted to it, thousands of times faster.

    ## Description

    The same task as ``AiboApproachBall-v0`` (walk up to a ball seen only through the
    head camera's pan angle and pixel count), with the MuJoCo physics and ray-cast camera
    replaced by a model fitted to them (``python -m envs.kinematic.calibrate``; see
    :mod:`envs.kinematic.model` and ``docs/twin.md``): each command's displacement drawn
    from its measured distribution, second-order head servos driven by the same tracker,
    the ball's pixels from its projected disc clipped by the image border and the
    obstacles, walls that make the robot fall, obstacles that stop it, a ball that is
    kicked when walked into. No MuJoCo stepping and no OpenGL.

    ## Action and Observation Spaces

    As ``AiboApproachBall-v0``: ``Discrete({{n_commands}})`` commands, and
    ``Box([-{{pan_limit}}, 0], [{{pan_limit}}, {{camera_pixels}}])`` observations
    ``[theta, d]`` (the camera of the calibration, which must be the code's:
    {{camera_width}} x {{camera_height}}).

    ## Rewards, Episode End

    As ``AiboApproachBall-v0`` (the same :class:`aibo_common.task.BallApproachTask`): reward
    ``d / {{camera_pixels}}`` plus the terminal bonus under ``"absorbing"``; terminated by a
    fall (a wall, or an obstacle) or, unless ``"continue"``, by the ball filling
    ``goal_ball_pixels`` ({{goal_ball_pixels}} px by default); ``info["is_success"]`` and
    ``info["commands_to_success"]`` as there, except in v0 (see Version History).
    Truncated by the ``TimeLimit`` of ``gym.make`` ({{max_episode_steps}} commands).

    ## Starting State

    As ``AiboApproachBall-v0``, with the same draws from ``np_random`` in the same order:
    the same seed puts the ball (and the obstacles) in the same place in both envs.

    ## Info

    The MuJoCo env's keys except ``torso_tilt`` (the twin's torso is always level).

    ## Arguments

    | Parameter | Type | Default | Description |
    |-----------|------|---------|-------------|
    | `episode_ending` | str | `"absorbing"` | `"absorbing"`, `"terminate"` or `"continue"`. |
    | `gamma` | float | `{{gamma}}` | Discount of the absorbing value. |
    | `goal_ball_pixels` | int or None | `None` | Ball size (px) that counts as reaching the ball; None: {{goal_share}} of the image, {{goal_ball_pixels}} px. |
    | `ball_distance_range` | (float, float) | `{{ball_distance_range}}` | Start distance of the ball (m), within {{ball_distance_low}}-{{ball_distance_high}}. |
    | `ball_bearing_range` | (float, float) | `(-pi, pi)` | Start bearing of the ball (rad). |
    | `num_obstacles` | int | `0` | Cylinders that can hide the ball, stop the robot or topple it (0-{{max_obstacles}}). |
    | `head_updates_per_command` | int | `{{head_updates}}` | Tracker updates per command, 1-{{head_updates_high}}. |
    | `tracker_gain` | float | `1.0` | Share of the angular error corrected per update. |
    | `randomize_dynamics` | bool | `False` | Per-episode gait bias measured under MuJoCo's domain randomisation. |
    | `render_mode` | str or None | `None` | `"rgb_array"`: a top-down frame. |
    | `calibration` | Calibration or None | `None` | A fitted model (default: the shipped file); refused unless measured on the code's commands, camera and MuJoCo model (re-measure with `python -m envs.kinematic.calibrate`). |

    The task kwargs are the MuJoCo env's, one dataclass for both
    (:class:`envs.options.TaskOptions`): the same defaults, ranges and error messages.

    ## Version History
    - v1: the MuJoCo env's rule for a step that reaches the goal size and falls: it is a
      fall, not a success (``info["is_success"]`` stays false, ``commands_to_success``
      -1). Everything else as v0, step for step.
    - v0 (frozen since 0.2.0): the twin of `AiboApproachBall-v0` with calibration file
      version 1. Golden trajectories (`tests/test_v0_frozen.py`) keep it as it is. One
      deviation from ``AiboApproachBall-v0``, kept because v0 is frozen: a step that
      reaches the goal size *and* falls counts as a success (``info["is_success"]`` true,
      ``commands_to_success`` that step) although the episode ends with a fall and pays
      no terminal bonus. It is rare: none in 10,000 episodes each of the handcrafted,
      greedy and random policies, with no or three obstacles
      (``benchmarks/twin_goal_fall.py``, docs/twin.md).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 2}
    goal_fall_succeeds: ClassVar[bool] = True
    """Whether a goal step that falls is a success (v0: true; v1 and the MuJoCo env: false)."""

    def __init__(
        self,
        render_mode: str | None = None,
        calibration: M.Calibration | None = None,
        **kwargs: Any,
    ) -> None:
        self.options = TaskOptions(**kwargs)
        """The task kwargs (shared with the MuJoCo env, :class:`envs.options.TaskOptions`)."""
        if render_mode is not None:
            check_choice("render_mode", render_mode, tuple(self.metadata["render_modes"]))
        self.render_mode = render_mode
        self.batch = TwinBatch(1, self.options, calibration, self.goal_fall_succeeds)
        """The simulator (one env)."""
        self.action_space = spaces.Discrete(N_COMMANDS)
        self.observation_space = observation_space(self.batch.task.camera_pixels)  # type: ignore[assignment]
        self.observation_structure = {name: i for i, name in enumerate(OBSERVATION_NAMES)}
        """Index of each named element in the observation."""
        self._reset_needed = "step() was called before reset()"
        self._action = np.zeros(1, dtype=np.int64)

    @property
    def task(self) -> BallApproachTask:
        """Reward, termination and absorbing value (the MuJoCo env's ``task``)."""
        return self.batch.task

    @property
    def gamma(self) -> float:
        """The discount the absorbing value assumes."""
        return self.options.gamma

    @property
    def goal_ball_pixels(self) -> int:
        """Ball size that counts as having reached the ball."""
        return self.task.goal_ball_pixels

    @property
    def episode_ending(self) -> str:
        """How an episode ends at the ball."""
        return self.options.episode_ending

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Stand the robot at the centre and place the ball (and obstacles) at random.

        Args:
            seed: Seeds ``np_random`` (only the first reset needs one).
            options: ``{"ball_xy": (x, y)}`` puts the ball at a given field position.
        """
        checked = check_reset_options(options, RESET_OPTIONS)
        ball = None
        if "ball_xy" in checked:
            geometry = self.batch.geometry
            ball = check_ball_xy(
                checked["ball_xy"],
                geometry.ball_limit,
                footprint=geometry.footprint,
            ).reshape(1, 2)
        super().reset(seed=seed)
        self.batch.seed(0, self.np_random)
        self.batch.reset(_ONE, ball)
        self._reset_needed = ""
        obs, _, _, info = self.batch.outcome(0)
        return obs, info

    def step(self, action: Any) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """Execute one walking command.

        Raises:
            ResetNeededError: Before the first ``reset()`` and after a terminating step.
        """
        if self._reset_needed:
            raise ResetNeededError(f"{self._reset_needed}; call reset() to start an episode")
        self._action[0] = check_action(action)
        self.batch.step(self._action)
        obs, reward, terminated, info = self.batch.outcome(0)
        if terminated:
            why = "the robot fell" if info["fell"] else "the ball was reached"
            self._reset_needed = f"step() was called after the episode terminated ({why})"
        return obs, reward, terminated, False, info

    def render(self) -> NDArray[np.uint8] | None:
        """A top-down frame of the field (``rgb_array``)."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        from envs.kinematic.render import top_down

        return top_down(self.batch, 0)


class AiboApproachBallKinematicV1Env(AiboApproachBallKinematicEnv):
    """``AiboApproachBallKinematic-v1``: v0 with the MuJoCo env's rule for a goal step that falls.

    Such a step is a fall, not a success; everything else is v0's (the same kwargs, the
    same episodes step for step). See :class:`AiboApproachBallKinematicEnv` (its Version
    History).
    """

    goal_fall_succeeds = False


AiboApproachBallKinematicEnv.__doc__ = fill(AiboApproachBallKinematicEnv.__doc__)
