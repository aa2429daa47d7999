"""The kinematic twin's batch simulator: state arrays of ``n`` episodes stepped together.

One :class:`TwinBatch` holds every env's state as ``(n,)`` arrays and steps them all with
one pass of NumPy operations (:mod:`envs.kinematic.model` describes the model). The
vector env and the single env (``n = 1``) are thin Gymnasium faces of this class.

Randomness is per env: each env has its own ``np.random.Generator`` (Gymnasium's
``np_random``) and draws, at reset, exactly what the MuJoCo env draws (dynamics,
ball, obstacles, in the same order, so the same seed puts the ball and the obstacles
in the same places), then the twin's own gait noise for the whole episode. So env ``i``
of a batch reset with seed ``s`` plays exactly the episode the single env plays after
``reset(seed=s)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from statistics import NormalDist
from typing import Any

import numpy as np
from numpy.typing import NDArray

from envs.arena import draw_obstacle_positions
from envs.kinematic import model as M
from envs.kinematic.model import FloatArray
from envs.spec import MAX_EPISODE_STEPS, N_COMMANDS
from envs.task import BallApproachTask

IntArray = NDArray[np.int64]
Index = Any
NOISE = 4
"""Standard normals drawn per command at reset: 3 for the gait, 1 for an obstacle fall."""
CONTACT_MARGIN = 0.025
"""A command ends in contact with an obstacle within this of the contact distance (m),
as the calibration counts contacts."""
DTYPE = np.float32
"""The state's float type: single precision halves the memory traffic of every operation
(and NumPy's single-precision trigonometry is several times faster); its 1e-7 relative
error is far below the model's."""
"""Rows of the batch: an index array, or a slice for all of them."""


@dataclass(frozen=True)
class TaskSettings:
    """The task options of a twin batch (same meaning as the MuJoCo env's kwargs)."""

    task: BallApproachTask
    """Reward, termination and absorbing value (shared with the MuJoCo env)."""
    ball_distance_range: tuple[float, float]
    """Start distance of the ball (m)."""
    ball_bearing_range: tuple[float, float]
    """Start bearing of the ball (rad)."""
    num_obstacles: int
    """Obstacles on the field."""
    randomize_dynamics: bool
    """Per-episode gait bias as measured under MuJoCo's domain randomisation."""
    head_updates_per_command: int
    """Tracker updates per command."""
    tracker_gain: float
    """Share of the angular error the tracker corrects per update."""


MAX_OBSTACLES = 3
"""Obstacle bodies in the MuJoCo scene (``constants.OBSTACLE_BODIES``)."""


class TwinBatch:
    """``n`` kinematic-twin episodes stepped together.

    Args:
        n: Number of envs.
        settings: Task options.
        calibration: The fitted model (default: the shipped calibration file).
    """

    def __init__(
        self, n: int, settings: TaskSettings, calibration: M.Calibration | None = None
    ) -> None:
        self.n = int(n)
        self.settings = settings
        self.cal = cal = calibration if calibration is not None else M.load_calibration()
        self.geometry = cal.geometry
        self.rngs: list[np.random.Generator] = [np.random.default_rng() for _ in range(n)]
        # Gait: mean and Cholesky factor per command (nominal or randomised dynamics).
        if settings.randomize_dynamics:
            first = (cal.random_gait_mean, cal.random_within_cov)
            pair = (cal.random_pair_mean, cal.random_pair_cov)
            between = cal.random_between_cov
        else:
            first, pair = (cal.gait_mean, cal.gait_cov), (cal.pair_mean, cal.pair_cov)
            between = np.zeros_like(cal.gait_cov)
        jitter = 1e-12 * np.eye(3)
        # Rows [previous * 5 + command], then 5 rows for an episode's first command.
        mean = np.concatenate([pair[0].reshape(-1, 3), first[0]])
        cov = np.concatenate([pair[1].reshape(-1, 3, 3), first[1]])
        self._gait_mean = mean.astype(DTYPE)
        self._gait_chol = np.linalg.cholesky(cov + jitter).astype(DTYPE)
        self._bias_chol = np.linalg.cholesky(between + jitter).astype(DTYPE)
        p_fall = min(max(cal.obstacle_fall_probability, 1e-9), 1.0 - 1e-9)
        self._contact_fall_quantile = NormalDist().inv_cdf(p_fall)
        # Head servo responses over the command's and the settle's update intervals.
        self._cmd_bounds = M.update_ticks(settings.head_updates_per_command)
        self._settle_bounds = list(range(0, M.SETTLE_TICKS + 1, 2))
        self._pan_cmd = M.segment_responses(cal.pan, self._cmd_bounds, M.TICKS_PER_COMMAND)
        self._tilt_cmd = M.segment_responses(cal.tilt, self._cmd_bounds, M.TICKS_PER_COMMAND)
        self._pan_settle = M.segment_responses(cal.pan, self._settle_bounds, M.SETTLE_TICKS)
        self._tilt_settle = M.segment_responses(cal.tilt, self._settle_bounds, M.SETTLE_TICKS)
        self._update_times = (np.array(self._cmd_bounds[1:-1]) / M.TICKS_PER_COMMAND).astype(DTYPE)
        self._progress = M.eased(self._update_times).astype(DTYPE)
        z = np.zeros(n, dtype=DTYPE)
        self.x, self.y, self.yaw = z.copy(), z.copy(), z.copy()
        self.pan, self.pan_rate, self.tilt, self.tilt_rate = z.copy(), z.copy(), z.copy(), z.copy()
        self.pan_target, self.tilt_target = z.copy(), z.copy()
        self.ball_x, self.ball_y, self.ball_vx, self.ball_vy = (
            z.copy(),
            z.copy(),
            z.copy(),
            z.copy(),
        )
        self.obstacles = np.zeros((n, settings.num_obstacles, 2), dtype=DTYPE)
        self.pixels = np.zeros(n, dtype=np.int64)
        self.offset_x, self.offset_y = z.copy(), z.copy()
        self.commands = np.zeros(n, dtype=np.int64)
        self.previous = np.zeros(n, dtype=np.int64)
        """Each env's last command (its gait depends on it); ``N_COMMANDS`` before the first."""
        self.commands_to_success = np.full(n, -1, dtype=np.int64)
        self.fell = np.zeros(n, dtype=bool)
        self._bias = np.zeros((n, N_COMMANDS, 3), dtype=DTYPE)
        self._noise = np.zeros((n, MAX_EPISODE_STEPS, NOISE), dtype=DTYPE)
        self._index = np.arange(n)
        self.reward_ball_size = z.copy()
        self.reward_terminal_bonus = z.copy()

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
        s, g = self.settings, self.geometry
        for row, i in enumerate(indices):
            rng = self.rngs[i]
            if s.randomize_dynamics:  # the MuJoCo env's draws, in its order
                rng.uniform(0.4, 1.2)
                rng.uniform(0.8, 1.2)
                rng.uniform(0.7, 1.3, size=12)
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
            self._noise[i] = rng.standard_normal((MAX_EPISODE_STEPS, NOISE), dtype=DTYPE)
        idx = np.asarray(indices)
        for array in (self.x, self.y, self.yaw, self.pan, self.pan_rate, self.tilt_rate,
                      self.pan_target, self.ball_vx, self.ball_vy):  # fmt: skip
            array[idx] = 0.0
        self.tilt[idx] = self.tilt_target[idx] = g.home_tilt
        self.commands[idx] = 0
        self.previous[idx] = N_COMMANDS
        self.fell[idx] = False
        self.reward_ball_size[idx] = self.reward_terminal_bonus[idx] = 0.0
        self._settle(idx)
        self.commands_to_success[idx] = np.where(self.pixels[idx] >= s.task.goal_ball_pixels, 0, -1)

    def _settle(self, idx: Index) -> None:
        """The reset's look, 0.1 s of standing with the head tracking, and a last look."""
        x, y, yaw = self.x[idx], self.y[idx], self.yaw[idx]
        head = self._look(idx, x, y, yaw, self.pan[idx], self.tilt[idx])
        locked = head[0] > 0
        pan = np.stack([self.pan[idx], self.pan_rate[idx]])
        tilt = np.stack([self.tilt[idx], self.tilt_rate[idx]])
        pan_t, tilt_t = head[1], head[2]
        track = bool(locked.any())  # else the targets hold: no re-aim can change them
        for seg_p, seg_t in zip(self._pan_settle, self._tilt_settle):
            pan = seg_p.a @ pan + seg_p.b[:, None] * pan_t
            tilt = seg_t.a @ tilt + seg_t.b[:, None] * (tilt_t + self.cal.tilt.sag)
            if track:
                ball = (self.ball_x[idx], self.ball_y[idx])
                pan_t, tilt_t = self._reaim(locked, x, y, yaw, pan[0], tilt[0], pan_t, tilt_t, ball)
        self._store_head(idx, pan, tilt, pan_t, tilt_t)
        self._finish_look(idx, x, y, yaw)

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
            active: Optional mask of the envs to step.
            displacement: Optional ``(n, 3)`` torso displacements to replay instead of
                drawing them (the calibration replays MuJoCo's to fit the head).
        """
        rows = self._index if active is None else np.flatnonzero(active)
        if rows.size == 0:
            return
        # A slice when every env steps: basic indexing is much cheaper than fancy.
        idx: Any = slice(None) if active is None else rows
        act = np.asarray(actions)[idx]
        s, cal = self.settings, self.cal
        n_cmd = self.commands[idx]
        over = n_cmd >= MAX_EPISODE_STEPS
        if over.any():  # stepped past the time limit without a TimeLimit: fresh draws
            for i in rows[over]:
                self._noise[i] = self.rngs[i].standard_normal(
                    (MAX_EPISODE_STEPS, NOISE), dtype=DTYPE
                )
        draws = self._noise[rows, n_cmd % MAX_EPISODE_STEPS]
        z = draws[:, :3]
        row = self.previous[idx] * N_COMMANDS + act  # previous = N_COMMANDS: first command
        self.previous[idx] = act
        chol = np.take(self._gait_chol, row, axis=0)
        disp = np.take(self._gait_mean, row, axis=0) + np.einsum("nij,nj->ni", chol, z)
        if s.randomize_dynamics:
            disp += self._bias[rows, act]
        if displacement is not None:
            disp = np.asarray(displacement, dtype=float)[idx]
        x0, y0, yaw0 = self.x[idx], self.y[idx], self.yaw[idx]
        cos0, sin0 = M.cos_sin(yaw0)
        locked = self.pixels[idx] > 0
        pan = np.stack([self.pan[idx], self.pan_rate[idx]])
        tilt = np.stack([self.tilt[idx], self.tilt_rate[idx]])
        pan_t, tilt_t = self.pan_target[idx], self.tilt_target[idx]
        dyaw = disp[:, 2]
        sag = cal.tilt.sag
        # The torso's poses at the tracker's updates, all at once: (updates, n).
        p = self._progress[:, None]
        lx, ly = disp[:, 0] * p, disp[:, 1] * p
        xs, ys = x0 + cos0 * lx - sin0 * ly, y0 + sin0 * lx + cos0 * ly
        yaws = yaw0 + dyaw * p
        cos_k, sin_k = M.cos_sin(yaws)
        last = len(self._pan_cmd) - 1
        # A kicked ball rolls on during the command (uniformly: its decay is per command).
        along = self._update_times[:, None]
        ball_xs = self.ball_x[idx] + self.ball_vx[idx] * along
        ball_ys = self.ball_y[idx] + self.ball_vy[idx] * along
        for k, (seg_p, seg_t) in enumerate(zip(self._pan_cmd, self._tilt_cmd)):
            pan = seg_p.a @ pan + seg_p.b[:, None] * pan_t + seg_p.g[:, None] * dyaw
            tilt = seg_t.a @ tilt + seg_t.b[:, None] * (tilt_t + sag)
            if k == last:
                break
            pan_t, tilt_t = self._reaim(
                locked, xs[k], ys[k], yaws[k], pan[0], tilt[0], pan_t, tilt_t,
                (ball_xs[k], ball_ys[k]), (cos_k[k], sin_k[k]),
            )  # fmt: skip
        self._store_head(idx, pan, tilt, pan_t, tilt_t)
        x1 = x0 + cos0 * disp[:, 0] - sin0 * disp[:, 1]
        y1 = y0 + sin0 * disp[:, 0] + cos0 * disp[:, 1]
        yaw1 = np.remainder(yaw0 + dyaw + math.pi, 2.0 * math.pi) - math.pi  # kept wrapped
        x1, y1, contact = self._collide_obstacles(idx, x1, y1)
        self.x[idx], self.y[idx], self.yaw[idx] = x1, y1, yaw1
        self._move_ball(idx, x1, y1, yaw1)
        fell = self._hits_wall(x1, y1, yaw1)
        if contact is not None:  # the 4th draw, a standard normal, below the quantile
            fell |= contact & (draws[:, 3] < self._contact_fall_quantile)
        self._finish_look(idx, x1, y1, yaw1)
        self.commands[idx] += 1
        pixels = self.pixels[idx]
        task = s.task
        reached = pixels >= task.goal_ball_pixels
        first = reached & (self.commands_to_success[idx] < 0)
        self.commands_to_success[idx] = np.where(
            first, self.commands[idx], self.commands_to_success[idx]
        )
        self.fell[idx] = fell
        # The task's rule, applied elementwise (envs.task.BallApproachTask.step_reward).
        ball_term = task.ball_size_reward(pixels)
        self.reward_ball_size[idx] = ball_term
        pays = reached & ~fell & task.rule.pays_absorbing_value
        self.reward_terminal_bonus[idx] = np.where(pays, task.goal_value - ball_term, 0.0)

    def terminated(self) -> NDArray[np.bool_]:
        """Which envs' episodes ended after their last step (fall, or the ball reached)."""
        task = self.settings.task
        return self.fell | ((self.pixels >= task.goal_ball_pixels) & task.rule.terminates_on_goal)

    # -- pieces -----------------------------------------------------------------------------
    def _look(self, idx: Index, x: FloatArray, y: FloatArray, yaw: FloatArray,
              pan: FloatArray, tilt: FloatArray) -> tuple[IntArray, FloatArray, FloatArray]:  # fmt: skip
        """Full look: pixels, and the new targets (the old ones where the ball is not seen)."""
        camera = M.camera_pose(self.geometry, x, y, yaw, pan, tilt)
        obstacles = self.obstacles[idx] if self.settings.num_obstacles else None
        pixels, ox, oy = M.ball_pixels(
            self.cal, camera, self.ball_x[idx], self.ball_y[idx], obstacles
        )
        self.offset_x[idx], self.offset_y[idx] = ox, oy
        seen = pixels > 0
        pan_t, tilt_t = self._aim(pan, tilt, ox, oy)
        return (pixels, np.where(seen, pan_t, self.pan_target[idx]),
                np.where(seen, tilt_t, self.tilt_target[idx]))  # fmt: skip

    def _finish_look(self, idx: Index, x: FloatArray, y: FloatArray, yaw: FloatArray) -> None:
        pixels, pan_t, tilt_t = self._look(idx, x, y, yaw, self.pan[idx], self.tilt[idx])
        self.pixels[idx] = pixels
        self.pan_target[idx], self.tilt_target[idx] = pan_t, tilt_t

    def _aim(
        self, pan: FloatArray, tilt: FloatArray, ox: FloatArray, oy: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        gain = self.settings.tracker_gain
        lo, hi = self.geometry.tilt_range
        return M.clip_pan(pan - gain * np.arctan(ox)), np.clip(tilt - gain * np.arctan(oy), lo, hi)

    def _reaim(self, locked: NDArray[np.bool_], x: FloatArray, y: FloatArray, yaw: FloatArray,
               pan: FloatArray, tilt: FloatArray, pan_t: FloatArray, tilt_t: FloatArray,
               ball: tuple[FloatArray, FloatArray],
               yaw_cos_sin: tuple[FloatArray, FloatArray] | None = None,
               ) -> tuple[FloatArray, FloatArray]:  # fmt: skip
        """Between full looks, follow the locked ball by projecting its centre."""
        camera = M.camera_pose(self.geometry, x, y, yaw, pan, tilt, yaw_cos_sin)
        ox, oy, inside = M.locate(camera, self.geometry, ball[0], ball[1])
        new_p, new_t = self._aim(pan, tilt, ox, oy)
        follow = locked & inside
        return np.where(follow, new_p, pan_t), np.where(follow, new_t, tilt_t)

    def _store_head(self, idx: Index, pan: FloatArray, tilt: FloatArray,
                    pan_t: FloatArray, tilt_t: FloatArray) -> None:  # fmt: skip
        lo, hi = self.geometry.tilt_range
        self.pan[idx], self.pan_rate[idx] = M.clip_pan(pan[0]), pan[1]
        self.tilt[idx], self.tilt_rate[idx] = np.clip(tilt[0], lo, hi), tilt[1]
        self.pan_target[idx], self.tilt_target[idx] = pan_t, tilt_t

    def _collide_obstacles(
        self, idx: Index, x: FloatArray, y: FloatArray
    ) -> tuple[FloatArray, FloatArray, NDArray[np.bool_] | None]:
        """An obstacle stops the torso at the contact distance (the robot slides along it).

        Returns the torso position and which envs ended in contact (None: no obstacles).
        """
        if not self.settings.num_obstacles:
            return x, y, None
        reach = self.cal.obstacle_contact
        touching = np.zeros(x.shape, dtype=bool)
        for k in range(self.settings.num_obstacles):
            ox, oy = self.obstacles[idx, k, 0], self.obstacles[idx, k, 1]
            dx, dy = x - ox, y - oy
            dist = np.maximum(np.hypot(dx, dy), 1e-9)
            touching |= dist < reach + CONTACT_MARGIN
            push = np.where(dist < reach, reach / dist, 1.0)
            x, y = ox + dx * push, oy + dy * push
        return x, y, touching
        contact = self.cal.obstacle_contact
        for k in range(self.settings.num_obstacles):
            ox, oy = self.obstacles[idx, k, 0], self.obstacles[idx, k, 1]
            dx, dy = x - ox, y - oy
            dist = np.maximum(np.hypot(dx, dy), 1e-9)
            push = np.where(dist < contact, contact / dist, 1.0)
            x, y = ox + dx * push, oy + dy * push
        return x, y

    def _hits_wall(self, x: FloatArray, y: FloatArray, yaw: FloatArray) -> NDArray[np.bool_]:
        """Whether a footprint corner is beyond the field's edge (a fall in MuJoCo)."""
        half_length, half_width = self.geometry.footprint
        c, s = np.abs(np.cos(yaw)), np.abs(np.sin(yaw))
        edge = self.geometry.field_half_size
        return (np.abs(x) + half_length * c + half_width * s >= edge) | (
            np.abs(y) + half_length * s + half_width * c >= edge
        )

    def _move_ball(self, idx: Index, x: FloatArray, y: FloatArray, yaw: FloatArray) -> None:
        """Roll a kicked ball on, then kick it if the robot has walked into it."""
        cal, g = self.cal, self.geometry
        bx = self.ball_x[idx] + self.ball_vx[idx]
        by = self.ball_y[idx] + self.ball_vy[idx]
        vx, vy = self.ball_vx[idx] * cal.kick_decay, self.ball_vy[idx] * cal.kick_decay
        fx, fy = M.body_frame(x, y, yaw, bx, by)
        front, half_width = cal.ball_contact
        kicked = (fx > 0.0) & (fx < front) & (np.abs(fy) < half_width)
        c, s = np.cos(yaw), np.sin(yaw)
        bx = np.where(kicked, x + c * cal.kick_distance - s * fy, bx)
        by = np.where(kicked, y + s * cal.kick_distance + c * fy, by)
        vx = np.where(kicked, c * cal.kick_speed, vx)
        vy = np.where(kicked, s * cal.kick_speed, vy)
        limit = g.field_half_size - g.ball_radius
        stop_x, stop_y = np.abs(bx) > limit, np.abs(by) > limit
        self.ball_x[idx], self.ball_y[idx] = np.clip(bx, -limit, limit), np.clip(by, -limit, limit)
        self.ball_vx[idx] = np.where(stop_x, 0.0, vx)
        self.ball_vy[idx] = np.where(stop_y, 0.0, vy)

    # -- views ------------------------------------------------------------------------------
    def observations(self) -> NDArray[np.float32]:
        """``(n, 2)`` observations ``[theta, d]``: the pan target (as the MuJoCo env) and pixels."""
        return np.stack([self.pan_target, self.pixels.astype(float)], axis=1).astype(np.float32)

    def infos(self) -> dict[str, Any]:
        """The MuJoCo env's ``info`` keys that the twin has, as ``(n,)`` arrays."""
        dx, dy = self.ball_x - self.x, self.ball_y - self.y
        bearing = np.arctan2(dy, dx) - self.yaw
        return {
            "reward_ball_size": self.reward_ball_size.copy(),
            "reward_terminal_bonus": self.reward_terminal_bonus.copy(),
            "ball_visible": self.pixels > 0,
            "ball_pixels": self.pixels.copy(),
            "head_pan": self.pan.copy(),
            "head_pan_target": self.pan_target.copy(),
            "head_tilt": self.tilt.copy(),
            "ball_distance": np.hypot(dx, dy),
            "ball_bearing": np.remainder(bearing + math.pi, 2.0 * math.pi) - math.pi,
            "x": self.x.copy(),
            "y": self.y.copy(),
            "yaw": self.yaw.copy(),
            "is_success": self.commands_to_success >= 0,
            "commands_to_success": self.commands_to_success.copy(),
            "commands": self.commands.copy(),
            "fell": self.fell.copy(),
        }
