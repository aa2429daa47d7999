"""The kinematic twin's batch simulator: the state of ``n`` episodes, stepped together.

One :class:`TwinBatch` holds every env's state in two ``(fields, n)`` matrices (float64
and int64; each field's row is exposed by name as an ``(n,)`` array) and steps them with
the compiled kernel (:mod:`envs.kinematic.kernel`: one env's model, looped over the
rows; :mod:`envs.kinematic.model` describes the model). The vector env and the single
env (``n = 1``) are thin Gymnasium faces of this class: the same code steps both.

Randomness is per env: each env has its own ``np.random.Generator`` (Gymnasium's
``np_random``) and draws, at reset, exactly what the MuJoCo env draws (dynamics,
ball, obstacles, in the same order, so the same seed puts the ball and the obstacles
in the same places), then the twin's own gait noise for the whole episode. So env ``i``
of a batch reset with seed ``s`` plays exactly the episode the single env plays after
``reset(seed=s)``.
"""

from __future__ import annotations

import math
from dataclasses import fields
from statistics import NormalDist
from typing import Any

import numpy as np
from numpy.typing import NDArray

from aibo_common.spec import MAX_EPISODE_STEPS, N_COMMANDS, PAN_LIMIT, command_range_text
from aibo_common.task import BallApproachTask, EndingRule
from envs import constants as C
from envs.arena import draw_obstacle_positions
from envs.kinematic import kernel as K
from envs.kinematic import model as M
from envs.kinematic.model import FloatArray
from envs.options import TaskOptions

IntArray = NDArray[np.int64]
NOISE = 4
"""Standard normals drawn per command at reset: 3 for the gait, 1 for an obstacle fall."""
NOISE_DTYPE = np.float32
"""The pre-drawn noise's type: the generators' float32 draws (what the twin has always
drawn, so the same seed still gives the same noise), widened to float64 in the kernel."""
CONTACT_MARGIN = 0.025
"""A command ends in contact with an obstacle within this of the contact distance (m),
as the calibration counts contacts."""
RULE_FIELDS = tuple(f.name for f in fields(EndingRule) if f.name != "description")
"""The fields of an ending's rule (:class:`aibo_common.task.EndingRule`) that decide an
episode: each is a kernel parameter of the same name, set from the task's rule."""
_unread = [name for name in RULE_FIELDS if name not in K.PARAMETERS]
if _unread:  # pragma: no cover - a contract check
    raise ImportError(  # the compiled kernel restates the task's rule; a new field needs it
        f"aibo_common.task.EndingRule has the fields {_unread} that the twin's kernel does "
        "not read: add each to envs/kinematic/kernel.py PARAMETERS and use it in "
        "kernel.finish() as BallApproachTask.step_reward does"
    )
INFO_KEYS: tuple[tuple[str, str, int, int | None], ...] = (
    ("reward_ball_size", "state", K.REWARD_BALL_SIZE, None),
    ("reward_terminal_bonus", "state", K.REWARD_TERMINAL_BONUS, None),
    ("ball_visible", "ints", K.PIXELS, 1),
    ("ball_pixels", "ints", K.PIXELS, None),
    ("head_pan", "state", K.PAN, None),
    ("head_pan_target", "state", K.PAN_TARGET, None),
    ("head_tilt", "state", K.TILT, None),
    ("ball_distance", "state", K.BALL_DISTANCE, None),
    ("ball_bearing", "state", K.BALL_BEARING, None),
    ("x", "state", K.X, None),
    ("y", "state", K.Y, None),
    ("yaw", "state", K.YAW, None),
    ("is_success", "ints", K.TO_SUCCESS, 0),
    ("commands_to_success", "ints", K.TO_SUCCESS, None),
    ("commands", "ints", K.COMMANDS, None),
    ("fell", "ints", K.FELL, 1),
)
"""The MuJoCo env's ``info`` keys that the twin has: ``(key, matrix, row, flag)``; a flag
``t`` makes the value the bool ``row >= t``."""


class TwinBatch:
    """``n`` kinematic-twin episodes stepped together.

    The state is ``state`` (float64, :data:`envs.kinematic.kernel.FLOAT_FIELDS`) and
    ``ints`` (int64, :data:`envs.kinematic.kernel.INT_FIELDS`), each field's row also an
    attribute (``x``, ``pan``, ``pixels``, ``commands``, ...): writable ``(n,)`` views.

    Args:
        n: Number of envs.
        options: The task options (the MuJoCo env's kwargs of the same names).
        calibration: The fitted model (default: the shipped calibration file); refused
            unless it was measured on the code's commands, camera and model.
        goal_fall_succeeds: Whether a step that reaches the goal size and falls counts as
            reaching the ball (the twin v0's rule; the MuJoCo env's and v1's: it does not).

    Raises:
        envs.kinematic.model.CalibrationError: If the calibration was measured on other
            commands, another camera or another model (naming the fix).
    """

    def __init__(
        self,
        n: int,
        options: TaskOptions,
        calibration: M.Calibration | None = None,
        goal_fall_succeeds: bool = True,
    ) -> None:
        self.n = int(n)
        self.options = options
        self.cal = cal = calibration if calibration is not None else M.load_calibration()
        cal.measured_on.check_current()
        width, height = cal.measured_on.camera_resolution
        self.task: BallApproachTask = options.task(camera_pixels=width * height)
        """Reward, termination and absorbing value (the MuJoCo env's ``task``)."""
        self.goal_fall_succeeds = bool(goal_fall_succeeds)
        self.geometry = cal.geometry
        self.rngs: list[np.random.Generator] = [np.random.default_rng() for _ in range(n)]
        # Gait: mean and Cholesky factor per command (nominal or randomised dynamics).
        if options.randomize_dynamics:
            first = (cal.random_gait_mean, cal.random_within_cov)
            pair = (cal.random_pair_mean, cal.random_pair_cov)
            between = cal.random_between_cov
        else:
            first, pair = (cal.gait_mean, cal.gait_cov), (cal.pair_mean, cal.pair_cov)
            between = np.zeros_like(cal.gait_cov)
        jitter = 1e-12 * np.eye(3)
        # Rows [previous * c + command], then c rows for an episode's first command.
        mean = np.concatenate([pair[0].reshape(-1, 3), first[0]])
        cov = np.concatenate([pair[1].reshape(-1, 3, 3), first[1]])
        chol = np.linalg.cholesky(cov + jitter)
        self._gait = np.ascontiguousarray(np.concatenate([mean, chol.reshape(-1, 9)], axis=1))
        self._bias_chol = np.linalg.cholesky(between + jitter)
        p_fall = min(max(cal.obstacle_fall_probability, 1e-9), 1.0 - 1e-9)
        task = self.task
        # Every fact of the task goes in at run time: the compiled kernel holds none.
        self._params = K.parameter_vector(
            {
                **M.calibration_parameters(cal),
                "contact_margin": CONTACT_MARGIN,
                "contact_fall_quantile": NormalDist().inv_cdf(p_fall),
                "tracker_gain": options.tracker_gain,
                "randomize_dynamics": float(options.randomize_dynamics),
                "goal_ball_pixels": task.goal_ball_pixels,
                "camera_pixels": task.camera_pixels,
                "goal_value": task.goal_value,
                **{name: float(getattr(task.rule, name)) for name in RULE_FIELDS},
                "pan_limit": PAN_LIMIT,
                "n_commands": N_COMMANDS,
                "goal_fall_succeeds": float(self.goal_fall_succeeds),
            }
        )
        unset = [
            name for name, value in zip(K.PARAMETERS, self._params) if not math.isfinite(value)
        ]
        if unset:
            raise ValueError(f"kernel parameters {unset} are not finite numbers (calibration?)")
        if self._gait.shape[0] != N_COMMANDS * (N_COMMANDS + 1):  # pragma: no cover
            raise M.CalibrationError(
                f"gait table of shape {self._gait.shape} for {N_COMMANDS} commands"
            )
        # Head servo responses over the command's and the settle's update intervals.
        bounds = M.update_ticks(options.head_updates_per_command)
        self._command_schedule = M.head_schedule(cal, bounds, C.TICKS_PER_COMMAND)
        settle = list(range(0, C.SETTLE_TICKS + 1, C.SETTLE_TRACK_EVERY))
        self._settle_schedule = M.head_schedule(cal, settle, C.SETTLE_TICKS)
        self.state = np.zeros((len(K.FLOAT_FIELDS), n))
        """Float state, ``[field, env]``."""
        self.ints = np.zeros((len(K.INT_FIELDS), n), dtype=np.int64)
        """Integer state, ``[field, env]``."""
        (self.x, self.y, self.yaw, self.pan, self.pan_rate, self.tilt, self.tilt_rate,
         self.pan_target, self.tilt_target, self.ball_x, self.ball_y, self.ball_vx,
         self.ball_vy, self.offset_x, self.offset_y, self.reward_ball_size,
         self.reward_terminal_bonus, self.ball_distance, self.ball_bearing) = self.state  # fmt: skip
        self.pixels, self.commands, self.previous, self.commands_to_success = self.ints[:4]
        self.obstacles = np.zeros((n, options.num_obstacles, 2))
        self._bias = np.zeros((n, N_COMMANDS, 3))
        self._noise = np.zeros((n, MAX_EPISODE_STEPS, NOISE), dtype=NOISE_DTYPE)
        self._index = np.arange(n, dtype=np.int64)
        self._no_replay = np.zeros((0, 3))
        self._noise_used_up = False

    @property
    def fell(self) -> NDArray[np.bool_]:
        """Whether each env's last step was a fall."""
        return self.ints[K.FELL] != 0

    def terminated(self) -> NDArray[np.bool_]:
        """Which envs' episodes ended after their last step (fall, or the ball reached)."""
        return self.ints[K.TERMINATED] != 0

    def state_bytes(self) -> int:
        """Bytes of per-env state (the state matrices, obstacles, gait bias and noise)."""
        arrays = (self.state, self.ints, self.obstacles, self._bias, self._noise)
        return sum(a.nbytes for a in arrays)

    # -- reset ------------------------------------------------------------------------------
    def seed(self, index: int, rng: np.random.Generator) -> None:
        """Give env ``index`` its generator."""
        self.rngs[index] = rng

    def reset(self, indices: NDArray[np.intp], ball_xy: FloatArray | None = None) -> None:
        """Start new episodes in the envs ``indices`` (robot at the centre, ball placed).

        Args:
            indices: Which envs to reset.
            ball_xy: Optional ``(len(indices), 2)`` ball positions instead of random ones.
        """
        s, g = self.options, self.geometry
        rows = np.asarray(indices, dtype=np.int64)
        if rows.size and (rows.min() < 0 or rows.max() >= self.n):
            raise IndexError(f"env indices must be in 0..{self.n - 1}, got {rows}")
        for row, i in enumerate(rows.tolist()):
            rng = self.rngs[i]
            if s.randomize_dynamics:  # the MuJoCo env's draws, in its order
                rng.uniform(*C.FOOT_FRICTION_RANGE)
                rng.uniform(*C.TORSO_MASS_SCALE_RANGE)
                rng.uniform(*C.SERVO_GAIN_SCALE_RANGE, size=len(C.LEG_JOINT_NAMES))
            if ball_xy is None:
                distance = rng.uniform(*s.ball_distance_range)
                bearing = rng.uniform(*s.ball_bearing_range)
                xy = distance * np.array([math.cos(bearing), math.sin(bearing)])
            else:
                xy = np.asarray(ball_xy[row], dtype=float)
            self.ball_x[i], self.ball_y[i] = xy
            if s.num_obstacles:
                self.obstacles[i] = draw_obstacle_positions(
                    rng, s.num_obstacles, g.field_half_size, np.zeros(2), xy
                )
            if s.randomize_dynamics:
                self._bias[i] = np.einsum(
                    "cij,cj->ci", self._bias_chol, rng.standard_normal((N_COMMANDS, 3))
                )
            self._noise[i] = rng.standard_normal((MAX_EPISODE_STEPS, NOISE), dtype=NOISE_DTYPE)
        K.reset_rows(self.state, self.ints, self.obstacles, rows, self._params,
                     self._settle_schedule)  # fmt: skip

    # -- step -------------------------------------------------------------------------------
    def step(
        self,
        actions: IntArray,
        active: NDArray[np.bool_] | None = None,
        displacement: FloatArray | None = None,
    ) -> None:
        """Execute one command in every env (or in the ``active`` ones only).

        Updates the state, ``pixels``, ``commands_to_success``, ``fell`` and the reward
        terms ``reward_ball_size`` and ``reward_terminal_bonus``.

        Args:
            actions: ``(n,)`` command indices.
            active: Optional ``(n,)`` mask of the envs to step.
            displacement: Optional ``(n, 3)`` torso displacements to replay instead of
                drawing them (the calibration replays MuJoCo's to fit the head).

        Raises:
            ValueError: If the arrays have the wrong shape or an action is not a command.
        """
        acts = np.ascontiguousarray(actions, dtype=np.int64)
        if acts.shape != (self.n,):
            raise ValueError(f"actions must have shape ({self.n},), got {acts.shape}")
        rows = self._index
        if active is not None:
            if np.shape(active) != (self.n,):
                raise ValueError(f"active must have shape ({self.n},), got {np.shape(active)}")
            rows = np.flatnonzero(active).astype(np.int64)
        replay = self._no_replay
        if displacement is not None:
            replay = np.ascontiguousarray(displacement, dtype=np.float64)
            if replay.shape != (self.n, 3):
                raise ValueError(f"displacement must have shape ({self.n}, 3), got {replay.shape}")
        if self._noise_used_up:  # stepped past the time limit without a TimeLimit: fresh draws
            for i in rows[self.commands[rows] >= MAX_EPISODE_STEPS].tolist():
                self._noise[i] = self.rngs[i].standard_normal(
                    (MAX_EPISODE_STEPS, NOISE), dtype=NOISE_DTYPE
                )
        done = K.step_rows(self.state, self.ints, self.obstacles, self._noise, self._bias, rows,
                           acts, replay, self._params, self._gait, self._command_schedule)  # fmt: skip
        if done == K.BAD_TABLES:  # pragma: no cover - the constructor builds them to fit
            raise RuntimeError(f"the gait tables do not fit {N_COMMANDS} commands")
        if done == K.BAD_ACTION:
            raise ValueError(
                f"actions {acts[rows][(acts[rows] < 0) | (acts[rows] >= N_COMMANDS)][:5].tolist()} "
                f"are out of range; allowed: {command_range_text()}"
            )
        self._noise_used_up = done == 1

    # -- views ------------------------------------------------------------------------------
    def observations(self) -> NDArray[np.float32]:
        """``(n, 2)`` observations ``[theta, d]``: the pan target (as the MuJoCo env) and pixels."""
        return np.stack([self.pan_target, self.pixels], axis=1).astype(np.float32)

    def infos(self) -> dict[str, Any]:
        """The MuJoCo env's ``info`` keys that the twin has, as ``(n,)`` arrays."""
        matrices = {"state": self.state, "ints": self.ints}
        return {
            key: matrices[matrix][row] >= flag if flag is not None else matrices[matrix][row].copy()
            for key, matrix, row, flag in INFO_KEYS
        }

    def outcome(self, i: int) -> tuple[NDArray[np.float32], float, bool, dict[str, Any]]:
        """Env ``i``'s observation, reward, termination and ``info`` (Python scalars).

        The same values as ``observations()[i]``, the reward terms' sum, ``terminated()[i]``
        and ``infos()`` at ``i``, read in one pass (the single env's step).
        """
        values = {"state": self.state[:, i].tolist(), "ints": self.ints[:, i].tolist()}
        info = {
            key: values[matrix][row] >= flag if flag is not None else values[matrix][row]
            for key, matrix, row, flag in INFO_KEYS
        }
        obs = np.array((info["head_pan_target"], info["ball_pixels"]), dtype=np.float32)
        reward = info["reward_ball_size"] + info["reward_terminal_bonus"]
        return obs, reward, values["ints"][K.TERMINATED] != 0, info
