"""``AiboApproachBall-v0``: an AIBO-sized quadruped walks up to a ball it sees with its camera."""

from __future__ import annotations

import math
from collections.abc import Callable
from os import PathLike
from pathlib import Path
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle
from numpy.typing import NDArray

from aibo_common import spec
from aibo_common.spec import DEFAULT_GOAL_BALL_PIXELS, EPISODE_ENDINGS, RESET_OPTIONS, EpisodeEnding
from aibo_common.task import BallApproachTask
from aibo_common.validation import check_choice, check_float, check_int, check_range
from assets import SCENE_XML, asset_path
from envs import constants as C
from envs.arena import Field
from envs.camera import NOT_VISIBLE, BallView
from envs.docfacts import fill
from envs.head import Head
from envs.options import TaskOptions
from envs.rendering import OFFSCREEN_HINT, display_unavailable_reason
from envs.validation import ResetNeededError, check_action, check_ball_xy, check_reset_options
from envs.walker import AiboWalker

__all__ = [
    "DEFAULT_GOAL_BALL_PIXELS",
    "EPISODE_ENDINGS",
    "PHYSICS_TIMESTEPS",
    "RENDER_CAMERAS",
    "RENDER_MODES",
    "RESET_OPTIONS",
    "AiboApproachBallEnv",
    "OBSERVATION_MODES",
    "EpisodeEnding",
    "ResetNeededError",
    "available_render_modes",
]

RENDER_MODES: tuple[str, ...] = ("human", "rgb_array")
"""Every render mode the env implements (``human`` needs a display)."""
RENDER_CAMERAS: tuple[str, ...] = ("overview", "field", "robot", "side_by_side")
OBSERVATION_MODES: tuple[str, ...] = ("state", "pixels", "pixels_pan", "rgb", "privileged")
"""Every ``observation_mode``: ``[theta, d]``, the ball mask, mask and pan, the RGB view,
and ``[theta, d]`` with the ball's true bearing and distance (for reference controllers)."""
PHYSICS_TIMESTEPS: tuple[float, ...] = (0.0025, 0.005)
"""Timesteps the gait is calibrated and fall-tested for (the control period is 10 ms)."""


def _model_path(xml_file: str | PathLike[str]) -> Path:
    """The MJCF file ``xml_file`` names: a shipped model (a bare file name) or a path.

    A bare name such as ``"scene.xml"`` is a shipped model if one has that name;
    anything else is a path, relative to the working directory unless absolute.

    Raises:
        FileNotFoundError: If it is neither a shipped model nor an existing file.
    """
    path = Path(xml_file)
    if not path.is_absolute() and path.parent == Path("."):
        try:
            return asset_path(path.name)
        except FileNotFoundError as error:
            shipped = error
        if not path.is_file():
            raise FileNotFoundError(f"xml_file {str(xml_file)!r} is no file; {shipped}")
    if not path.is_file():
        raise FileNotFoundError(f"xml_file {str(xml_file)!r} is no file (an MJCF scene)")
    return path


def available_render_modes() -> list[str]:
    """The render modes usable on this machine: ``human`` only with a display."""
    return [m for m in RENDER_MODES if m != "human" or display_unavailable_reason() is None]


Observation = Any
"""What ``reset`` and ``step`` return: ``NDArray[np.float32]`` ``[theta, d]`` (the default
"state" mode), a uint8 image, or a dict of an image and the pan angle ("pixels_pan").
``Any`` rather than their union, so code of the default mode can index it untouched."""


class AiboApproachBallEnv(gym.Env[Observation, np.int64], EzPickle):
    r"""An AIBO-sized quadruped walks up to a ball it sees with its own camera.

    ## Description

    The task of Gu & Hu, "Reinforcement learning of fuzzy logic controllers for quadruped
    walking robots" (IFAC 2002): a Sony AIBO (ERS-210 scale, 1.5 kg, simulated in MuJoCo)
    walks up to a ball guided only by its own {{camera_width}} x {{camera_height}} pixel camera. The
    head pans and tilts to keep the ball centred, like the AIBO's colour tracker; the agent
    sees only the pan angle and how many pixels the ball fills, and picks one of
    {{n_commands}} one-step walking commands, each executed by a real gait controller (a
    start-stop trot: leg trajectories and inverse kinematics to the 12 position-servoed leg
    joints, {{gait_period}} s a command).

    ## Action Space

    `Discrete({{n_commands}})`, the paper's commands, each one gait cycle (calibrated mean effect
    over random command sequences; see the gait table in the README):

    {{command_table}}

    Actions must be integers (Python or NumPy, or a one-element integer array).

    ## Observation Space

    `Box(low=[-{{pan_limit}}, 0], high=[{{pan_limit}}, {{camera_pixels}}], dtype=float32)`, `observation_structure`:

    | Num | Observation | Min | Max | Unit |
    |-----|-------------|-----|-----|------|
    | 0 | `theta`: head pan angle the tracker is turning to, positive = ball to the robot's left (counter-clockwise seen from above) | -{{pan_limit}} | {{pan_limit}} | rad |
    | 1 | `d`: pixels of the {{camera_width}} x {{camera_height}} image in which the ball is the first thing seen | 0 | {{camera_pixels}} | px |

    `theta` is the pan servo's target that the tracker sets from the command's last frame,
    as the AIBO's tracker would turn the head between commands: on the command where the
    ball first comes into view it already says where the ball is (within 0.07 rad of its
    true bearing), though the joint still points where the head looked before
    (`info["head_pan"]` is the joint angle, `info["head_pan_target"]` the same value as
    `theta`). It is exactly 0 until the ball is first seen. When the ball is out of sight
    the head holds its last angles, so `theta` keeps saying where the ball was last seen;
    `d` is then 0. The pixel count is exact for the simulated
    pinhole camera (one ray through each pixel centre, occlusion by the robot's own legs
    and by obstacles included) and needs no OpenGL. The image size is the head camera's
    `resolution` in the model (`assets/aibo.xml`); a scene with another resolution gets
    the matching upper bound of `d`, reward scale and default goal size (the same share of
    the image), so it poses the same task.

    That is `observation_mode="state"` (the default). The other modes show the robot's
    view instead, as images of the camera's size (H = {{camera_height}} rows, W = {{camera_width}}
    columns for the shipped model), channel-last as Stable-Baselines3's `CnnPolicy` expects:

    | `observation_mode` | Observation | Needs OpenGL |
    |--------------------|-------------|--------------|
    | `"state"` | `[theta, d]` as above | no |
    | `"pixels"` | `Box(0, 255, (H, W, 1), uint8)`: the ball mask, 255 where the ball is the first thing a pixel's ray hits, else 0 | no |
    | `"pixels_pan"` | `Dict(image=` the mask above`, pan=Box(-{{pan_limit}}, {{pan_limit}}, (1,), float32))`, for SB3's `MultiInputPolicy` | no |
    | `"rgb"` | `Box(0, 255, (H, W, 3), uint8)`: the head camera rendered by MuJoCo | yes |
    | `"privileged"` | `[theta, d, bearing, distance]` float32: the state plus the ball's true bearing from the torso (rad, positive left, in [-pi, pi]) and distance (m, up to the field's diagonal); not what the robot can see, for reference controllers that measure what the observation costs | no |

    The mask comes from the very rays that count `d`, so `mask.sum() / 255 == d` holds
    exactly (`info["ball_pixels"]` keeps `d` in every mode). The mask alone does not
    say where the head points: the tracker keeps the ball centred, so after the ball is
    lost the image is blank and only `"pixels_pan"` still says where it was last seen.
    The reward, the episodes and `info` are the same in every mode.

    ## Rewards

    $r = d / N$ after each command, with $N = {{camera_width}} \cdot {{camera_height}} = {{camera_pixels}}$
    the image's pixels; 0 when the ball is not visible: the paper's reward. `info["reward_ball_size"]` holds it. With
    `episode_ending="absorbing"` the step that reaches the ball also earns
    `info["reward_terminal_bonus"]` $= V^\ast - d/N$, so that the whole reward of that
    step is $V^\ast = \frac{d^\ast/N}{1-\gamma}$ with $d^\ast$ = `goal_ball_pixels`: what
    staying at the goal size for ever would pay ({{goal_value}} with the defaults,
    $d^\ast$ = {{goal_ball_pixels}} px and $\gamma$ = {{gamma}}). It is the same for every goal step, so
    a return maximiser gains by reaching the ball sooner, not by a bigger last frame.
    The reward is the sum of the two terms. The env's `task`
    (:class:`aibo_common.task.BallApproachTask`) computes both; its table
    :data:`aibo_common.task.ENDING_RULES` says what each episode ending does.

    ## Starting State

    The robot stands at the field's centre facing +x (home keyframe, head 0.2 rad down),
    then stands still for {{settle_time}} s while its head tracks. The ball rests at a distance drawn
    uniformly from `ball_distance_range` and a bearing from `ball_bearing_range` (default
    {{ball_distance_range}} m, any bearing, so it often starts out of sight). Optional
    obstacles: the first between the robot and the ball, the others anywhere. With
    `randomize_dynamics`, foot friction ~ {{friction_range}}, torso mass x
    {{mass_scale_range}} and leg servo gains x {{gain_scale_range}}
    (`envs.constants.FOOT_FRICTION_RANGE` and its neighbours).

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
    that first happened (-1 before). Two edge cases:
    - Reaching the ball and falling on the same step is a fall: the episode terminates
      without the terminal bonus and that step is not a success.
    - A ball that already fills `goal_ball_pixels` after the reset gives
      `is_success=True` and `commands_to_success=0` in the reset's info; the episode
      still starts (a reset cannot end it), and the first step that sees the ball at the
      goal size ends it.

    ### Truncation
    By the `TimeLimit` that `gym.make` adds: {{max_episode_steps}} commands by default.

    ### After the end
    `step()` after a step that returned `terminated=True` (or before the first `reset()`)
    raises `ResetNeededError` (a `gymnasium.error.ResetNeeded` and a `RuntimeError`)
    until `reset()`: a terminated episode has no next state, and stepping on would pay
    the terminal reward again. Gymnasium's vector envs and Stable-Baselines3 reset for
    you. Truncation is not termination: the state after it is a valid state of the same
    episode, so stepping on simply continues it (the `TimeLimit` keeps reporting
    `truncated=True`); call `reset()` to start a new episode.

    ## Arguments

    | Parameter | Type | Default | Description |
    |-----------|------|---------|-------------|
    | `xml_file` | str | `"scene.xml"` | A shipped model name or a path to an MJCF scene with the same element names. |
    | `episode_ending` | str | `"absorbing"` | `"absorbing"`, `"terminate"` or `"continue"`, see Episode End. |
    | `gamma` | float | `{{gamma}}` | Discount of the absorbing value; use the same discount in the agent. |
    | `goal_ball_pixels` | int or None | `None` | Ball size (px) that counts as reaching the ball; None: {{goal_share}} of the image, {{goal_ball_pixels}} px for {{camera_width}} x {{camera_height}}. |
    | `ball_distance_range` | (float, float) | `{{ball_distance_range}}` | Start distance of the ball from the torso (m), within {{ball_distance_low}}-{{ball_distance_high}}. |
    | `ball_bearing_range` | (float, float) | `(-pi, pi)` | Start bearing of the ball (rad, positive left). |
    | `num_obstacles` | int | `0` | Robot-sized cylinders that can hide the ball (0-{{max_obstacles}}). |
    | `head_updates_per_command` | int | `{{head_updates}}` | Tracker updates per command (the last one at the command's end), 1-{{head_updates_high}}. |
    | `tracker_gain` | float | `1.0` | Fraction of the ball's angular offset the tracker corrects per update. |
    | `physics_timestep` | float | `0.005` | MuJoCo timestep (s), one of 0.0025, 0.005. |
    | `randomize_dynamics` | bool | `False` | Draw friction, torso mass and servo gains at each reset. |
    | `fall_tilt` | float | `0.7` | Torso tilt (rad) beyond which the robot has fallen. |
    | `healthy_height_range` | (float, float) | `(0.06, 0.2)` | Torso height (m) outside which the robot has fallen. |
    | `render_mode` | str or None | `None` | `"rgb_array"` or `"human"` (needs a display), see Rendering. |
    | `render_camera` | str | `"side_by_side"` | `"overview"`, `"field"`, `"robot"` or `"side_by_side"` (overview and robot's eye). |
    | `width`, `height` | int | `480`, `360` | Size of the rendered overview frame (16-1280 x 16-960). |
    | `observation_mode` | str | `"state"` | `"state"`, `"pixels"`, `"pixels_pan"`, `"rgb"` or `"privileged"`, see Observation Space. |

    Every argument is checked strictly (:mod:`envs.validation`): a count must be an
    integer (not 1.5, not `True`), a flag a bool (not `"no"`), a range a pair of numbers
    (not a string); a wrong type raises `TypeError`, a wrong value `ValueError`, each
    naming the parameter, the value and what is allowed.

    ## Rendering

    `rgb_array` renders with MuJoCo's OpenGL renderer; the robot's own view is scaled by
    nearest pixel to `height` rows (down, for heights below the camera's {{camera_height}}). On a Linux machine
    without a display, `import envs` sets `MUJOCO_GL` to `egl` (else `osmesa`) when it is
    unset, so this works headless; if no OpenGL context can be made, `render()` raises a
    `RuntimeError` naming `MUJOCO_GL=egl`. `human` opens MuJoCo's viewer and needs a
    display: without one the constructor raises a `RuntimeError` suggesting `rgb_array`
    (before anything touches GLFW, which would end the process). An instance's
    `metadata["render_modes"]` lists the modes usable on this machine, so Gymnasium's
    `check_env` passes headless.

    ## Version History
    - v0 (frozen since 0.2.0): the behaviour described here. Under this id, two changes
      were made before the versioning policy (docs/versioning.md) existed, on main after
      release 0.1.0: on 2026-12-16 the goal step's reward became $V^\ast$ for every goal
      step, and on 2026-12-17 `theta` became the head's pan target. Figures made before
      2026-12-17 are not comparable with later ones; CHANGELOG.md has the details. Since
      0.2.0, golden trajectories (`tests/test_v0_frozen.py`) keep v0 as it is: any new
      behaviour is a keyword whose default keeps v0, or a new version.
    """

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 2}

    def __init__(
        self,
        xml_file: str | PathLike[str] = SCENE_XML,
        episode_ending: EpisodeEnding = "absorbing",
        gamma: float = spec.DEFAULT_GAMMA,
        goal_ball_pixels: int | None = None,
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
        observation_mode: str = "state",
    ) -> None:
        EzPickle.__init__(
            self, xml_file, episode_ending, gamma, goal_ball_pixels, ball_distance_range,
            ball_bearing_range, num_obstacles, head_updates_per_command, tracker_gain,
            physics_timestep, randomize_dynamics, fall_tilt, healthy_height_range,
            render_mode, render_camera, width, height, observation_mode,
        )  # fmt: skip
        # Every argument is checked (envs.validation) before the model is loaded, except
        # goal_ball_pixels' upper bound, the camera's pixels (the task checks it).
        if not isinstance(xml_file, (str, PathLike)):
            raise TypeError(f"xml_file must be a model name or a path, got {xml_file!r}")
        self.options = options = TaskOptions(
            episode_ending, gamma, goal_ball_pixels, ball_distance_range, ball_bearing_range,
            num_obstacles, head_updates_per_command, tracker_gain, randomize_dynamics,
        )  # fmt: skip
        """The task kwargs (shared with the twin, :class:`envs.options.TaskOptions`)."""
        self._ball_distance_range = options.ball_distance_range
        self._ball_bearing_range = options.ball_bearing_range
        updates = options.head_updates_per_command
        timestep = check_choice("physics_timestep", physics_timestep, PHYSICS_TIMESTEPS)
        self._randomize_dynamics = options.randomize_dynamics
        self._fall_tilt = check_float(
            "fall_tilt", fall_tilt, 0.0, math.pi, low_open=True, high_open=True
        )
        self._healthy_height_range = check_range(
            "healthy_height_range", healthy_height_range, 0.0, 1.0
        )
        if render_mode is not None:
            check_choice("render_mode", render_mode, RENDER_MODES)
        self._render_camera = check_choice("render_camera", render_camera, RENDER_CAMERAS)
        self._width = check_int("width", width, 16, 1280)
        self._height = check_int("height", height, 16, 960)
        self._observation_mode = check_choice(
            "observation_mode", observation_mode, OBSERVATION_MODES
        )
        if render_mode == "human" and (reason := display_unavailable_reason()) is not None:
            # Checked before anything touches GLFW, which would end the process.
            raise RuntimeError(
                f"render_mode='human' needs a display to open a window, and this machine "
                f"has none ({reason}); use render_mode='rgb_array' to get frames as "
                f"arrays (examples/record_video.py writes them to a video)"
            )
        self.render_mode = render_mode
        # The render modes this instance can use on this machine (gymnasium's check_env
        # tries each one), so ``human`` is listed only where a window can open.
        self.metadata = {**type(self).metadata, "render_modes": available_render_modes()}

        self.model = mujoco.MjModel.from_xml_path(str(_model_path(xml_file)))
        self.model.opt.timestep = timestep
        self.data = mujoco.MjData(self.model)
        self.field = Field(self.model)
        self._num_obstacles = options.num_obstacles
        self.head = Head(self.model, options.tracker_gain)
        """Camera, tracker and head joints: the one owner of everything that looks."""
        self.task: BallApproachTask = options.task(camera_pixels=self.head.camera.pixels)
        """Reward, termination and absorbing value (pure Python, see :mod:`aibo_common.task`)."""

        self._ticks_per_command = C.TICKS_PER_COMMAND
        self._substeps = round(C.CONTROL_PERIOD / timestep)
        settle_ticks = C.SETTLE_TICKS
        self.walker = AiboWalker(self.model, self._ticks_per_command)
        stand = self.walker.step_targets[0, -1]
        self._settle_targets = np.broadcast_to(stand, (settle_ticks, stand.size))
        self._settle_track_ticks = frozenset(range(1, settle_ticks, C.SETTLE_TRACK_EVERY))
        ticks = np.linspace(0, self._ticks_per_command, updates + 1)[1:]
        # The last update of a command is the full look after it.
        self._head_update_ticks = frozenset(int(round(t)) - 1 for t in ticks[:-1])
        self._home_key = int(self.model.key(C.HOME_KEYFRAME).id)
        self._nominal_dynamics = self._read_dynamics()

        self.action_space = spaces.Discrete(spec.N_COMMANDS)
        low = (-spec.PAN_LIMIT, 0.0)
        state_space = spaces.Box(
            low=np.array(low, dtype=np.float32),
            high=np.array(spec.observation_high(self.head.camera.pixels), dtype=np.float32),
            dtype=np.float32,
        )
        self.observation_space = self._mode_space(state_space)
        self.observation_structure = {name: i for i, name in enumerate(spec.OBSERVATION_NAMES)}
        """Index of each named element in the state observation (``observation_mode="state"``)."""
        camera = self.head.camera
        # The ray cast fills this buffer only in the mask modes; None keeps "state" as fast.
        self._mask: NDArray[np.uint8] | None = (
            np.zeros((camera.height, camera.width), dtype=np.uint8)
            if self._observation_mode in ("pixels", "pixels_pan")
            else None
        )

        self._view: BallView = NOT_VISIBLE
        self._commands = 0
        self._commands_to_success = -1
        self._fell = False
        self._reset_needed = "step() was called before reset()"
        """Why the env must be reset before the next step, or "" while an episode runs."""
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
        return self.task.gamma

    @property
    def goal_ball_pixels(self) -> int:
        """Ball size that counts as having reached the ball."""
        return self.task.goal_ball_pixels

    @property
    def observation_mode(self) -> str:
        """What the observation shows: "state", "pixels", "pixels_pan", "rgb" or "privileged"."""
        return self._observation_mode

    @property
    def episode_ending(self) -> str:
        """How an episode ends at the ball: "absorbing", "terminate" or "continue"."""
        return self.task.episode_ending

    # -- Gymnasium API ------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Observation, dict[str, Any]]:
        """Stand the robot at the centre and place the ball (and obstacles) at random.

        Args:
            seed: Seeds ``np_random`` (only the first reset needs one).
            options: ``{"ball_xy": (x, y)}`` puts the ball at a given field position
                instead of a random one (the robot stands at the origin facing +x).
        """
        ball_xy = self._ball_xy_option(options)  # checked before anything changes
        super().reset(seed=seed)
        rng = self.np_random
        model, data = self.model, self.data
        mujoco.mj_resetDataKeyframe(model, data, self._home_key)
        self._apply_dynamics(rng)
        if ball_xy is None:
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
        self._view = self.head.look(data)
        self._run_ticks(self._settle_targets, self._settle_track_ticks, None)
        self._view = self.head.look(data, self._mask)
        if self.task.goal_reached(self._view.pixels):
            self._commands_to_success = 0
        self._reset_needed = ""
        if self.render_mode == "human":
            self.render()
        return self._observation(), self._info(self.task.no_reward())

    def step(self, action: Any) -> tuple[Observation, float, bool, bool, dict[str, Any]]:
        """Execute one walking command (one gait cycle) and look for the ball.

        Raises:
            ResetNeededError: Before the first ``reset()``, and after a step that returned
                ``terminated=True``, until ``reset()``.
            TypeError, ValueError: If ``action`` is not a command index.
        """
        if self._reset_needed:
            raise ResetNeededError(f"{self._reset_needed}; call reset() to start an episode")
        command = check_action(action)
        self._run_ticks(
            self.walker.step_targets[command], self._head_update_ticks, self.tick_callback
        )
        self._view = self.head.look(self.data, self._mask)
        self._commands += 1

        reached = self.task.goal_reached(self._view.pixels)
        fell = self._fell = self._has_fallen()
        # The fall wins: a step that falls is no success and pays no bonus (the task's rule).
        outcome = self.task.step_reward(self._view.pixels, reached, fell)
        if outcome.success and self._commands_to_success < 0:
            self._commands_to_success = self._commands
        if outcome.terminated:
            why = "the robot fell" if fell else "the ball was reached"
            self._reset_needed = f"step() was called after the episode terminated ({why})"
        if self.render_mode == "human":
            self.render()
        observation, info = self._observation(), self._info(outcome.terms)
        return observation, outcome.reward, outcome.terminated, False, info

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
        legs, substeps, head = self.walker.leg_ctrl, self._substeps, self.head
        for tick, targets in enumerate(leg_targets):
            ctrl[legs] = targets
            mujoco.mj_step(model, data, substeps)
            if tick in track_ticks:
                head.reaim(data)
            if callback is not None:
                callback(self, tick)

    def _ball_xy_option(self, options: dict[str, Any] | None) -> NDArray[np.float64] | None:
        """The ``ball_xy`` reset option, checked (None if not given)."""
        checked = check_reset_options(options, RESET_OPTIONS)
        if "ball_xy" not in checked:
            return None
        field = self.field
        return check_ball_xy(
            checked["ball_xy"],
            field.half_size - field.ball_radius,
            footprint=self.walker.footprint,
        )

    def _has_fallen(self) -> bool:
        low, high = self._healthy_height_range
        height = self.walker.torso_height(self.data)
        return self.walker.torso_tilt(self.data) > self._fall_tilt or not low <= height <= high

    def _mode_space(self, state_space: spaces.Box) -> spaces.Space[Any]:
        """The observation space of ``observation_mode`` (``state_space`` for "state")."""
        mode, camera = self._observation_mode, self.head.camera
        if mode == "state":
            return state_space
        if mode == "privileged":
            diagonal = 2.0 * math.sqrt(2.0) * self.field.half_size
            low = np.append(state_space.low, np.array([-math.pi, 0.0], dtype=np.float32))
            high = np.append(state_space.high, np.array([math.pi, diagonal], dtype=np.float32))
            return spaces.Box(low=low, high=high, dtype=np.float32)
        channels = 3 if mode == "rgb" else 1
        image = spaces.Box(0, 255, (camera.height, camera.width, channels), dtype=np.uint8)
        if mode != "pixels_pan":
            return image
        pan = spaces.Box(-spec.PAN_LIMIT, spec.PAN_LIMIT, (1,), dtype=np.float32)
        return spaces.Dict({"image": image, "pan": pan})

    def _observation(self) -> Observation:
        pan = self.head.pan_target(self.data)  # set_targets keeps it within the limits
        mode = self._observation_mode
        if mode == "state":
            return np.array([pan, self._view.pixels], dtype=np.float32)
        if mode == "privileged":
            bearing, distance = self._ball_polar(*self.walker.planar_pose(self.data))
            return np.array([pan, self._view.pixels, bearing, distance], dtype=np.float32)
        if mode == "rgb":
            camera = self.head.camera
            return self._render_rgb(camera.width, camera.height, C.HEAD_CAMERA)
        assert self._mask is not None  # set for both mask modes
        image = self._mask[:, :, None].copy()
        if mode == "pixels":
            return image
        return {"image": image, "pan": np.array([pan], dtype=np.float32)}

    def _ball_polar(self, x: float, y: float, yaw: float) -> tuple[float, float]:
        """The ball's bearing (rad, positive left, in [-pi, pi]) and distance (m) from a pose."""
        offset = self.field.ball_position(self.data)[:2] - np.array([x, y])
        bearing = math.remainder(math.atan2(offset[1], offset[0]) - yaw, math.tau)
        return bearing, float(np.hypot(*offset))

    def _info(self, reward_terms: dict[str, float]) -> dict[str, Any]:
        data = self.data
        x, y, yaw = self.walker.planar_pose(data)
        bearing, distance = self._ball_polar(x, y, yaw)
        return {
            **reward_terms,
            "ball_visible": self._view.visible,
            "ball_pixels": self._view.pixels,
            "head_pan": self.head.pan(data),
            "head_pan_target": self.head.pan_target(data),
            "head_tilt": self.head.tilt(data),
            "ball_distance": distance,
            "ball_bearing": bearing,
            "x": float(x),
            "y": float(y),
            "yaw": float(yaw),
            "torso_tilt": self.walker.torso_tilt(data),
            "is_success": self._commands_to_success >= 0,
            "commands_to_success": self._commands_to_success,
            "commands": self._commands,
            "fell": self._fell,
        }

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
        model.geom_friction[feet, 0] = rng.uniform(*C.FOOT_FRICTION_RANGE)
        torso = self.walker.torso_body
        scale = rng.uniform(*C.TORSO_MASS_SCALE_RANGE)
        model.body_mass[torso] *= scale
        model.body_inertia[torso] *= scale
        legs = self.walker.leg_ctrl
        gain = rng.uniform(*C.SERVO_GAIN_SCALE_RANGE, size=len(C.LEG_JOINT_NAMES))
        model.actuator_gainprm[legs, 0] *= gain
        model.actuator_biasprm[legs, 1] *= gain  # a position servo's bias is -kp * q

    # -- rendering helpers ----------------------------------------------------------------
    def _camera_for_render(self) -> str:
        return C.FIELD_CAMERA if self._render_camera == "field" else C.OVERVIEW_CAMERA

    def _render_rgb(self, width: int, height: int, camera: str) -> NDArray[np.uint8]:
        key = (width, height)
        if key not in self._renderers:
            try:
                self._renderers[key] = mujoco.Renderer(self.model, height=height, width=width)
            except (mujoco.FatalError, ImportError, OSError, RuntimeError) as error:
                raise RuntimeError(
                    f"rgb_array rendering needs an OpenGL context and none could be "
                    f"created ({error}); {OFFSCREEN_HINT}"
                ) from error
        renderer = self._renderers[key]
        renderer.update_scene(self.data, camera=camera)
        return renderer.render()

    def _robot_view(self, height: int) -> NDArray[np.uint8]:
        """The robot's own camera image, scaled (nearest pixel) to fit ``height`` rows.

        Scaled up by the largest whole factor that fits and centred vertically on black
        rows; a ``height`` below the camera's image scales it down instead.
        """
        camera = self.head.camera
        image = self._render_rgb(camera.width, camera.height, C.HEAD_CAMERA)
        scale = (
            max(1, height // camera.height) if height >= camera.height else height / camera.height
        )
        rows = (np.arange(round(camera.height * scale)) / scale).astype(int)
        cols = (np.arange(max(1, round(camera.width * scale))) / scale).astype(int)
        image = image[rows][:, cols]
        padded = np.zeros((height, image.shape[1], 3), dtype=np.uint8)
        top = (height - image.shape[0]) // 2
        padded[top : top + image.shape[0]] = image
        return padded


AiboApproachBallEnv.__doc__ = fill(AiboApproachBallEnv.__doc__)
