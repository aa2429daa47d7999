"""``AiboApproachBall-v0``: an AIBO-sized quadruped walks up to a ball it sees with its camera."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any, Literal

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle
from numpy.typing import NDArray

from assets import SCENE_XML, asset_path
from envs import constants as C
from envs.arena import Field
from envs.camera import NOT_VISIBLE, BallCamera, BallView, HeadTracker
from envs.walker import AiboWalker

EpisodeEnding = Literal["absorbing", "terminate", "continue"]
EPISODE_ENDINGS: tuple[str, ...] = ("absorbing", "terminate", "continue")
RENDER_CAMERAS: tuple[str, ...] = ("overview", "field", "robot", "side_by_side")
RESET_OPTIONS: tuple[str, ...] = ("ball_xy",)
PHYSICS_TIMESTEPS: tuple[float, ...] = (0.0025, 0.005)
"""Timesteps the gait is calibrated and fall-tested for (the control period is 10 ms)."""

DEFAULT_GOAL_BALL_PIXELS = 1500
"""About the ball's size when the robot's head is at it (0.15-0.3 m away: ~2000 px)."""


class AiboApproachBallEnv(gym.Env[NDArray[np.float32], np.int64], EzPickle):
    r"""An AIBO-sized quadruped walks up to a ball it sees with its own camera.

    ## Description

    The task of Gu & Hu, "Reinforcement learning of fuzzy logic controllers for quadruped
    walking robots" (IFAC 2002): a Sony AIBO (ERS-210 scale, 1.5 kg, simulated in MuJoCo)
    walks up to a ball guided only by its own 88 x 60 pixel camera. The head pans and tilts
    to keep the ball centred, like the AIBO's colour tracker; the agent sees only the pan
    angle and how many pixels the ball fills, and picks one of five one-step walking
    commands, each executed by a real gait controller (a start-stop trot: leg trajectories
    and inverse kinematics to the 12 position-servoed leg joints, 0.5 s a command).

    ## Action Space

    `Discrete(5)`, the paper's commands, each one gait cycle (calibrated mean effect over
    random command sequences; see the gait table in the README):

    | Num | Command | Forward (m) | Yaw (deg) |
    |-----|---------|-------------|-----------|
    | 0 | MOVE FORWARD | 0.080 | 0 |
    | 1 | LEFT FORWARD (arc to the left) | 0.060 | +15 |
    | 2 | RIGHT FORWARD (arc to the right) | 0.060 | -15 |
    | 3 | LEFT TURN (in place) | 0 | +25 |
    | 4 | RIGHT TURN (in place) | 0 | -25 |

    Actions must be integers (Python or NumPy, or a one-element integer array).

    ## Observation Space

    `Box(low=[-1.6, 0], high=[1.6, 5280], dtype=float32)`, `observation_structure`:

    | Num | Observation | Min | Max | Unit |
    |-----|-------------|-----|-----|------|
    | 0 | `theta`: head pan angle, positive = ball to the robot's left (counter-clockwise seen from above) | -1.6 | 1.6 | rad |
    | 1 | `d`: pixels of the 88 x 60 image in which the ball is the first thing seen | 0 | 5280 | px |

    When the ball is out of sight the head holds its last angles, so `theta` keeps saying
    where the ball was last seen; `d` is then 0. The pixel count is exact for the simulated
    pinhole camera (one ray through each pixel centre, occlusion by the robot's own legs
    and by obstacles included) and needs no OpenGL.

    ## Rewards

    $r = d / (88 \cdot 60)$ after each command, 0 when the ball is not visible: the paper's
    reward. `info["reward_ball_size"]` holds it. With `episode_ending="absorbing"` the step
    that reaches the ball also earns `info["reward_terminal_bonus"]`
    $= \frac{d/5280}{1-\gamma} - d/5280$, so that the whole reward of that step,
    $\frac{d/5280}{1-\gamma}$, is what staying at the ball for ever would pay. The reward
    is the sum of the two terms.

    ## Starting State

    The robot stands at the field's centre facing +x (home keyframe, head 0.2 rad down),
    then stands still for 0.1 s while its head tracks. The ball rests at a distance drawn
    uniformly from `ball_distance_range` and a bearing from `ball_bearing_range` (default
    0.5-3 m, any bearing, so it often starts out of sight). Optional obstacles: the first
    between the robot and the ball, the others anywhere. With `randomize_dynamics`, foot
    friction ~ U(0.4, 1.2), torso mass x U(0.8, 1.2) and leg servo gains x U(0.7, 1.3).

    ## Episode End

    ### Termination
    - The robot falls: torso tilt above `fall_tilt` or torso height outside
      `healthy_height_range` (not a success).
    - The ball fills at least `goal_ball_pixels`, when `episode_ending` is "absorbing"
      (default) or "terminate". With "continue" the episode never ends at the ball.

    Why three modes: the reward is positive at every step, so with "terminate" (the
    paper's trial exactly) a return-maximising agent can earn more by hovering just below
    the goal size than by reaching it (a prototype study measured DQN and PPO doing exactly
    that). "absorbing" makes reaching never worse than hovering; "continue" removes the
    goal and lets the time limit end the episode.

    In every mode `info["is_success"]` becomes true, and stays true, once the ball has
    filled `goal_ball_pixels`; `info["commands_to_success"]` says after how many commands
    that first happened (-1 before).

    ### Truncation
    By the `TimeLimit` that `gym.make` adds: 200 commands by default.

    ## Arguments

    | Parameter | Type | Default | Description |
    |-----------|------|---------|-------------|
    | `xml_file` | str | `"scene.xml"` | A shipped model name or a path to an MJCF scene with the same element names. |
    | `episode_ending` | str | `"absorbing"` | `"absorbing"`, `"terminate"` or `"continue"`, see Episode End. |
    | `gamma` | float | `0.99` | Discount of the absorbing value; use the same discount in the agent. |
    | `goal_ball_pixels` | int | `1500` | Ball size (px) that counts as reaching the ball. |
    | `ball_distance_range` | (float, float) | `(0.5, 3.0)` | Start distance of the ball from the torso (m), at most 3.5. |
    | `ball_bearing_range` | (float, float) | `(-pi, pi)` | Start bearing of the ball (rad, positive left). |
    | `num_obstacles` | int | `0` | Robot-sized cylinders that can hide the ball (0-3). |
    | `head_updates_per_command` | int | `4` | Tracker updates per command (the last one at the command's end). |
    | `tracker_gain` | float | `1.0` | Fraction of the ball's angular offset the tracker corrects per update. |
    | `physics_timestep` | float | `0.005` | MuJoCo timestep (s), one of 0.0025, 0.005. |
    | `randomize_dynamics` | bool | `False` | Draw friction, torso mass and servo gains at each reset. |
    | `fall_tilt` | float | `0.7` | Torso tilt (rad) beyond which the robot has fallen. |
    | `healthy_height_range` | (float, float) | `(0.06, 0.2)` | Torso height (m) outside which the robot has fallen. |
    | `render_mode` | str or None | `None` | `"rgb_array"` or `"human"`. |
    | `render_camera` | str | `"side_by_side"` | `"overview"`, `"field"`, `"robot"` or `"side_by_side"` (overview and robot's eye). |
    | `width`, `height` | int | `480`, `360` | Size of the rendered overview frame. |

    ## Version History
    - v0: initial release.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 2}

    def __init__(
        self,
        xml_file: str = SCENE_XML,
        episode_ending: EpisodeEnding = "absorbing",
        gamma: float = 0.99,
        goal_ball_pixels: int = DEFAULT_GOAL_BALL_PIXELS,
        ball_distance_range: tuple[float, float] = (0.5, 3.0),
        ball_bearing_range: tuple[float, float] = (-math.pi, math.pi),
        num_obstacles: int = 0,
        head_updates_per_command: int = 4,
        tracker_gain: float = 1.0,
        physics_timestep: float = C.PHYSICS_TIMESTEP,
        randomize_dynamics: bool = False,
        fall_tilt: float = 0.7,
        healthy_height_range: tuple[float, float] = (0.06, 0.2),
        render_mode: str | None = None,
        render_camera: str = "side_by_side",
        width: int = 480,
        height: int = 360,
    ) -> None:
        EzPickle.__init__(
            self, xml_file, episode_ending, gamma, goal_ball_pixels, ball_distance_range,
            ball_bearing_range, num_obstacles, head_updates_per_command, tracker_gain,
            physics_timestep, randomize_dynamics, fall_tilt, healthy_height_range,
            render_mode, render_camera, width, height,
        )  # fmt: skip
        _check_choice("episode_ending", episode_ending, EPISODE_ENDINGS)
        _check_choice("render_camera", render_camera, RENDER_CAMERAS)
        if render_mode is not None:
            _check_choice("render_mode", render_mode, tuple(self.metadata["render_modes"]))
        if not 0.0 <= gamma < 1.0:
            raise ValueError(f"gamma must be in [0, 1), got {gamma!r}")
        if not 1 <= goal_ball_pixels <= C.CAMERA_PIXELS:
            raise ValueError(
                f"goal_ball_pixels must be in 1..{C.CAMERA_PIXELS}, got {goal_ball_pixels!r}"
            )
        low, high = _check_range("ball_distance_range", ball_distance_range, 0.2, 3.5)
        b_low, b_high = _check_range("ball_bearing_range", ball_bearing_range, -math.pi, math.pi)
        _check_int("head_updates_per_command", head_updates_per_command, 1, 25)
        if not 0.0 < tracker_gain <= 1.0:
            raise ValueError(f"tracker_gain must be in (0, 1], got {tracker_gain!r}")
        if physics_timestep not in PHYSICS_TIMESTEPS:
            raise ValueError(
                f"physics_timestep must be one of {PHYSICS_TIMESTEPS}, got {physics_timestep!r}"
            )
        if not 0.0 < fall_tilt < math.pi:
            raise ValueError(f"fall_tilt must be in (0, pi), got {fall_tilt!r}")
        h_low, h_high = _check_range("healthy_height_range", healthy_height_range, 0.0, 1.0)
        _check_int("width", width, 16, 1280)
        _check_int("height", height, 16, 960)

        path = Path(xml_file) if Path(xml_file).is_absolute() else asset_path(xml_file)
        self.model = mujoco.MjModel.from_xml_path(str(path))
        self.model.opt.timestep = physics_timestep
        self.data = mujoco.MjData(self.model)
        self.field = Field(self.model)
        _check_int("num_obstacles", num_obstacles, 0, self.field.max_obstacles)

        self._episode_ending = episode_ending
        self._gamma = float(gamma)
        self._goal_ball_pixels = int(goal_ball_pixels)
        self._ball_distance_range = (low, high)
        self._ball_bearing_range = (b_low, b_high)
        self._num_obstacles = int(num_obstacles)
        self._randomize_dynamics = bool(randomize_dynamics)
        self._fall_tilt = float(fall_tilt)
        self._healthy_height_range = (h_low, h_high)
        self._render_camera = render_camera
        self._width, self._height = int(width), int(height)
        self.render_mode = render_mode

        self._ticks_per_command = round(C.GAIT_PERIOD / C.CONTROL_PERIOD)
        self._substeps = round(C.CONTROL_PERIOD / physics_timestep)
        self._settle_ticks = round(C.SETTLE_TIME / C.CONTROL_PERIOD)
        self.walker = AiboWalker(self.model, self._ticks_per_command)
        self.camera = BallCamera(self.model)
        self.tracker = HeadTracker(tracker_gain)
        updates = np.linspace(0, self._ticks_per_command, head_updates_per_command + 1)[1:]
        self._head_update_ticks = frozenset(int(round(t)) - 1 for t in updates[:-1])
        self._home_key = int(self.model.key(C.HOME_KEYFRAME).id)
        self._nominal_dynamics = self._read_dynamics()

        self.action_space = spaces.Discrete(len(C.COMMAND_NAMES))
        self.observation_space = spaces.Box(
            low=np.array([-C.PAN_LIMIT, 0.0], dtype=np.float32),
            high=np.array([C.PAN_LIMIT, float(C.CAMERA_PIXELS)], dtype=np.float32),
            dtype=np.float32,
        )
        self.observation_structure = {"theta": 0, "d": 1}
        """Index of each named element in the observation."""

        self._view: BallView = NOT_VISIBLE
        self._commands = 0
        self._commands_to_success = -1
        self._fell = False
        self.tick_callback: Callable[[AiboApproachBallEnv, int], None] | None = None
        """Called as ``tick_callback(env, tick)`` after every 10 ms control tick of a
        command, e.g. to record video frames in the middle of a gait cycle; None (the
        default) costs nothing."""
        self._renderers: dict[tuple[int, int], mujoco.Renderer] = {}
        self._viewer: Any = None

    # -- public read-only settings ------------------------------------------------------
    @property
    def dt(self) -> float:
        """Simulated seconds per command."""
        return self._ticks_per_command * self._substeps * self.model.opt.timestep

    @property
    def gamma(self) -> float:
        """The discount the absorbing value assumes."""
        return self._gamma

    @property
    def goal_ball_pixels(self) -> int:
        """Ball size that counts as having reached the ball."""
        return self._goal_ball_pixels

    @property
    def episode_ending(self) -> str:
        """How an episode ends at the ball: "absorbing", "terminate" or "continue"."""
        return self._episode_ending

    # -- Gymnasium API ------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Stand the robot at the centre and place the ball (and obstacles) at random.

        Args:
            seed: Seeds ``np_random`` (only the first reset needs one).
            options: ``{"ball_xy": (x, y)}`` puts the ball at a given field position
                instead of a random one (the robot stands at the origin facing +x).
        """
        super().reset(seed=seed)
        rng = self.np_random
        model, data = self.model, self.data
        mujoco.mj_resetDataKeyframe(model, data, self._home_key)
        self._apply_dynamics(rng)

        unknown = set(options or {}) - set(RESET_OPTIONS)
        if unknown:
            raise ValueError(f"unknown reset options {sorted(unknown)}; allowed: {RESET_OPTIONS}")
        if options and "ball_xy" in options:
            ball_xy = np.asarray(options["ball_xy"], dtype=float).reshape(2)
            limit = self.field.half_size - self.field.ball_radius
            if not np.all(np.abs(ball_xy) <= limit):
                raise ValueError(f"options['ball_xy'] must lie within +-{limit} m, got {ball_xy}")
        else:
            distance = rng.uniform(*self._ball_distance_range)
            bearing = rng.uniform(*self._ball_bearing_range)
            ball_xy = distance * np.array([math.cos(bearing), math.sin(bearing)])
        self.field.place_ball(data, ball_xy)
        obstacles = self.field.sample_obstacles(rng, self._num_obstacles, np.zeros(2), ball_xy)
        self.field.place_obstacles(data, obstacles)
        mujoco.mj_forward(model, data)

        self._commands = 0
        self._commands_to_success = -1
        self._fell = False
        self._view = self._look()
        stand = self.walker.step_targets[0, -1]
        settle = np.broadcast_to(stand, (self._settle_ticks, stand.size))
        self._run_ticks(settle, frozenset(range(1, self._settle_ticks, 2)), None)
        self._view = self._look()
        if self._view.pixels >= self._goal_ball_pixels:
            self._commands_to_success = 0
        if self.render_mode == "human":
            self.render()
        return self._observation(), self._info(0.0, 0.0)

    def step(self, action: Any) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """Execute one walking command (one gait cycle) and look for the ball."""
        command = self._validate_action(action)
        self._run_ticks(
            self.walker.step_targets[command], self._head_update_ticks, self.tick_callback
        )
        self._view = self._look()
        self._commands += 1

        reached = self._view.pixels >= self._goal_ball_pixels
        if reached and self._commands_to_success < 0:
            self._commands_to_success = self._commands
        fell = self._fell = self._has_fallen()
        ball_term = self._ball_size_reward()
        bonus = 0.0
        terminated = fell
        if reached and self._episode_ending != "continue":
            terminated = True
            if self._episode_ending == "absorbing" and not fell:
                bonus = ball_term / (1.0 - self._gamma) - ball_term
        reward = ball_term + bonus
        if self.render_mode == "human":
            self.render()
        return self._observation(), reward, terminated, False, self._info(ball_term, bonus)

    def render(self) -> NDArray[np.uint8] | None:
        """Render the scene as ``render_camera`` sees it (``rgb_array``) or in a viewer window."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        if self.render_mode == "human":
            if self._viewer is None:
                import mujoco.viewer

                self._viewer = mujoco.viewer.launch_passive(self.model, self.data)
            self._viewer.sync()
            return None
        if self._render_camera == "robot":
            return self._robot_view(self._height)
        overview = self._render_rgb(self._width, self._height, self._camera_for_render())
        if self._render_camera != "side_by_side":
            return overview
        return np.concatenate([overview, self._robot_view(self._height)], axis=1)

    def close(self) -> None:
        """Free the renderers and close the viewer, if any."""
        for renderer in self._renderers.values():
            renderer.close()
        self._renderers.clear()
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None

    # -- simulation pieces ----------------------------------------------------------------
    def _run_ticks(
        self,
        leg_targets: NDArray[np.float64],
        track_ticks: frozenset[int],
        callback: Callable[[AiboApproachBallEnv, int], None] | None,
    ) -> None:
        """Control ticks: set the leg servos, step physics, re-aim the head on ``track_ticks``.

        This loop is the env's hot path, hence the local names.
        """
        model, data, ctrl = self.model, self.data, self.data.ctrl
        legs, substeps = self.walker.leg_ctrl, self._substeps
        for tick, targets in enumerate(leg_targets):
            ctrl[legs] = targets
            mujoco.mj_step(model, data, substeps)
            if tick in track_ticks and self._view.visible:
                self._reaim()
            if callback is not None:
                callback(self, tick)

    def _look(self) -> BallView:
        """Count the ball's pixels in the camera image; re-aim the head at it if seen."""
        model, data = self.model, self.data
        mujoco.mj_kinematics(model, data)
        mujoco.mj_camlight(model, data)
        view = self.camera.observe(data)
        if view.visible:
            self._aim(view.offset_x, view.offset_y)
        return view

    def _reaim(self) -> None:
        """Between full looks, follow the ball the tracker is locked on by projection."""
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_camlight(self.model, self.data)
        offset = self.camera.locate(self.data)
        if offset is not None:
            self._aim(*offset)

    def _aim(self, offset_x: float, offset_y: float) -> None:
        walker, data = self.walker, self.data
        pan, tilt = self.tracker.targets(offset_x, offset_y, walker.pan(data), walker.tilt(data))
        walker.set_head_targets(data, pan, tilt)

    def _has_fallen(self) -> bool:
        low, high = self._healthy_height_range
        height = self.walker.torso_height(self.data)
        return self.walker.torso_tilt(self.data) > self._fall_tilt or not low <= height <= high

    def _ball_size_reward(self) -> float:
        """The paper's reward: the ball's share of the image, 0 when it is not seen."""
        return self._view.pixels / C.CAMERA_PIXELS

    def _observation(self) -> NDArray[np.float32]:
        pan = max(-C.PAN_LIMIT, min(C.PAN_LIMIT, self.walker.pan(self.data)))
        return np.array([pan, self._view.pixels], dtype=np.float32)

    def _info(self, ball_term: float, bonus: float) -> dict[str, Any]:
        data = self.data
        x, y, yaw = self.walker.planar_pose(data)
        ball = self.field.ball_position(data)
        offset = ball[:2] - np.array([x, y])
        bearing = math.atan2(offset[1], offset[0]) - yaw
        return {
            "reward_ball_size": ball_term,
            "reward_terminal_bonus": bonus,
            "ball_visible": self._view.visible,
            "ball_pixels": self._view.pixels,
            "head_pan": self.walker.pan(data),
            "head_tilt": self.walker.tilt(data),
            "ball_distance": float(np.hypot(*offset)),
            "ball_bearing": math.remainder(bearing, math.tau),
            "x": float(x),
            "y": float(y),
            "yaw": float(yaw),
            "torso_tilt": self.walker.torso_tilt(data),
            "is_success": self._commands_to_success >= 0,
            "commands_to_success": self._commands_to_success,
            "commands": self._commands,
            "fell": self._fell,
        }

    def _validate_action(self, action: Any) -> int:
        value = action
        if isinstance(value, np.ndarray):
            if value.size != 1 or not np.issubdtype(value.dtype, np.integer):
                raise TypeError(
                    f"action must be an integer scalar in 0..4, got an array of shape "
                    f"{value.shape} and dtype {value.dtype}"
                )
            value = value.reshape(()).item()
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
            raise TypeError(
                f"action must be an integer in 0..4, got {action!r} ({type(action).__name__})"
            )
        if not 0 <= value < len(C.COMMAND_NAMES):
            raise ValueError(
                f"action {value} is out of range; allowed: 0..4 ({', '.join(C.COMMAND_NAMES)})"
            )
        return int(value)

    # -- domain randomisation -----------------------------------------------------------
    def _read_dynamics(self) -> dict[str, NDArray[np.float64]]:
        model = self.model
        return {
            "geom_friction": model.geom_friction.copy(),
            "body_mass": model.body_mass.copy(),
            "body_inertia": model.body_inertia.copy(),
            "actuator_gainprm": model.actuator_gainprm.copy(),
            "actuator_biasprm": model.actuator_biasprm.copy(),
        }

    def _apply_dynamics(self, rng: np.random.Generator) -> None:
        """Restore the nominal model, then (if asked) draw this episode's dynamics."""
        model = self.model
        for name, value in self._nominal_dynamics.items():
            getattr(model, name)[:] = value
        if not self._randomize_dynamics:
            return
        feet = [model.geom(name).id for name in C.FOOT_GEOMS]
        model.geom_friction[feet, 0] = rng.uniform(0.4, 1.2)
        torso = self.walker.torso_body
        scale = rng.uniform(0.8, 1.2)
        model.body_mass[torso] *= scale
        model.body_inertia[torso] *= scale
        legs = self.walker.leg_ctrl
        gain = rng.uniform(0.7, 1.3, size=12)
        model.actuator_gainprm[legs, 0] *= gain
        model.actuator_biasprm[legs, 1] *= gain

    # -- rendering helpers ----------------------------------------------------------------
    def _camera_for_render(self) -> str:
        return C.FIELD_CAMERA if self._render_camera == "field" else C.OVERVIEW_CAMERA

    def _render_rgb(self, width: int, height: int, camera: str) -> NDArray[np.uint8]:
        key = (width, height)
        if key not in self._renderers:
            self._renderers[key] = mujoco.Renderer(self.model, height=height, width=width)
        renderer = self._renderers[key]
        renderer.update_scene(self.data, camera=camera)
        return renderer.render()

    def _robot_view(self, height: int) -> NDArray[np.uint8]:
        """The robot's own 88 x 60 image, scaled up (nearest pixel) to ``height`` rows."""
        image = self._render_rgb(C.CAMERA_WIDTH, C.CAMERA_HEIGHT, C.HEAD_CAMERA)
        scale = max(1, height // C.CAMERA_HEIGHT)
        image = np.repeat(np.repeat(image, scale, axis=0), scale, axis=1)
        padded = np.zeros((height, image.shape[1], 3), dtype=np.uint8)
        top = (height - image.shape[0]) // 2
        padded[top : top + image.shape[0]] = image
        return padded


def _check_choice(name: str, value: object, allowed: tuple[str, ...]) -> None:
    if value not in allowed:
        raise ValueError(f"{name} must be one of {allowed}, got {value!r}")


def _check_range(
    name: str, value: tuple[float, float], lowest: float, highest: float
) -> tuple[float, float]:
    try:
        low, high = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair (low, high), got {value!r}") from None
    if not lowest <= low <= high <= highest:
        raise ValueError(f"{name} must satisfy {lowest} <= low <= high <= {highest}, got {value!r}")
    return low, high


def _check_int(name: str, value: object, lowest: int, highest: int) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, got {value!r}")
    if not lowest <= value <= highest:
        raise ValueError(f"{name} must be in {lowest}..{highest}, got {value!r}")
