"""Fit the kinematic twin to the MuJoCo env and write its calibration file.

Measures, in ``AiboApproachBall-v0`` itself (fixed seeds, about a minute on one core):

1. the model's geometry (field, ball, obstacles, head chain, camera, torso footprint);
2. each command's displacement (random command sequences, as ``envs.gait_table``), with
   and without randomised dynamics (then split into within- and between-episode parts);
3. the head servos, by replaying MuJoCo's recorded motion in the twin and fitting the
   servo parameters to MuJoCo's head angles at each command's end;
4. the camera's pixel count against the ray-cast camera on random head poses and ball
   positions (with obstacles in between in part of them);
5. the obstacle contact distance and the ball's kick (walking into them).

::

    python -m envs.kinematic.calibrate                      # writes envs/kinematic/calibration_v2.json
    python -m envs.kinematic.calibrate --quick --output /tmp/cal.json
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from aibo_common import spec
from aibo_common.files import write_text_atomic
from aibo_common.spec import MAX_EPISODE_STEPS, N_COMMANDS
from assets import model_digest
from envs import constants as C
from envs.aibo_approach_ball_v0 import AiboApproachBallEnv
from envs.kinematic import model as M
from envs.kinematic.model import FloatArray
from envs.kinematic.simulator import CONTACT_MARGIN, TwinBatch
from envs.options import TaskOptions
from envs.scripted import greedy_policy

PARKED_BALL_XY = (3.7, 3.7)
"""Ball position while the gait is measured (out of the way, as ``envs.gait_table``)."""
DEFAULT_OUTPUT = Path(__file__).with_name(M.CALIBRATION_FILE)


@dataclass(frozen=True)
class CalibrationConfig:
    """How much to measure."""

    gait_commands: int = 3000
    """Random commands per dynamics setting."""
    gait_episode: int = 50
    """Commands between resets (episodes for the between-episode covariance)."""
    head_episodes: int = 40
    """Greedy episodes whose head motion the servo fit replays."""
    camera_samples: int = 4000
    """Random camera poses for the pixel-count fit."""
    obstacle_episodes: int = 30
    """Greedy episodes among obstacles for the fall probability on contact."""
    seed: int = 0
    """Seed of everything measured."""


QUICK = CalibrationConfig(
    gait_commands=300, head_episodes=8, camera_samples=600, obstacle_episodes=6
)
"""A small measurement (tests, ``--quick``)."""


def default_settings(**overrides: Any) -> TaskOptions:
    """The MuJoCo env's default task options (with ``overrides``)."""
    return TaskOptions(**overrides)


# -- 0. what it is measured on --------------------------------------------------------------
def measured_on(env: AiboApproachBallEnv) -> M.MeasuredOn:
    """The commands, camera resolution and model of the env the calibration measures."""
    camera = env.head.camera
    return M.MeasuredOn(spec.COMMAND_NAMES, (camera.width, camera.height), model_digest())


# -- 1. geometry -------------------------------------------------------------------------------
def measure_geometry(env: AiboApproachBallEnv) -> M.Geometry:
    """Read the twin's lengths from the compiled model (torso height after the settle)."""
    model = env.model
    env.reset(seed=0, options={"ball_xy": PARKED_BALL_XY})
    obstacle = model.geom(C.OBSTACLE_BODIES[0])
    camera = model.camera(C.HEAD_CAMERA)
    tilt_joint = model.joint(C.HEAD_TILT)
    home = model.key(C.HOME_KEYFRAME)
    return M.Geometry(
        field_half_size=env.field.half_size,
        ball_radius=env.field.ball_radius,
        obstacle_radius=float(obstacle.size[0]),
        obstacle_height=float(obstacle.pos[2] + obstacle.size[1]),
        torso_height=env.walker.torso_height(env.data),
        neck_offset=tuple(float(v) for v in model.body("neck").pos),  # type: ignore[arg-type]
        head_offset=float(model.body(C.HEAD_BODY).pos[2]),
        camera_offset=(float(camera.pos[0]), float(camera.pos[2])),
        focal=float(env.head.camera.focal),
        tilt_range=(float(tilt_joint.range[0]), float(tilt_joint.range[1])),
        home_tilt=float(home.qpos[env.head.tilt_qpos_adr]),
        footprint=env.walker.footprint,
    )


# -- 2. gait ---------------------------------------------------------------------------------
def measure_displacements(
    config: CalibrationConfig, randomize: bool
) -> tuple[list[FloatArray], list[NDArray[np.int64]]]:
    """Random commands; per episode the ``(m, 3)`` displacements and their commands."""
    env = AiboApproachBallEnv(episode_ending="continue", randomize_dynamics=randomize)
    rng = np.random.default_rng(config.seed)
    moves: list[FloatArray] = []
    commands: list[NDArray[np.int64]] = []
    episode = 0
    while sum(len(c) for c in commands) < config.gait_commands:
        _, info = env.reset(seed=config.seed * 1000 + episode, options={"ball_xy": PARKED_BALL_XY})
        episode += 1
        rows, cmds = [], []
        for _ in range(config.gait_episode):
            command = int(rng.integers(N_COMMANDS))
            start = info
            _, _, terminated, _, info = env.step(command)
            rows.append(_body_displacement(start, info))
            cmds.append(command)
            if terminated:
                break
        moves.append(np.array(rows))
        commands.append(np.array(cmds, dtype=np.int64))
    env.close()
    return moves, commands


def gait_statistics(
    moves: list[FloatArray], commands: list[NDArray[np.int64]]
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Mean, within-episode covariance and between-episode covariance per command.

    The between-episode part is the covariance of the episodes' means minus what the
    within-episode noise alone would give them (clipped to be positive semi-definite).
    """
    mean, within, between = (
        np.zeros((N_COMMANDS, 3)),
        np.zeros((N_COMMANDS, 3, 3)),
        np.zeros((N_COMMANDS, 3, 3)),
    )
    for c in range(N_COMMANDS):
        samples = [m[k == c] for m, k in zip(moves, commands)]
        allc = np.concatenate(samples)
        mean[c] = allc.mean(axis=0)
        residuals = np.concatenate([s - s.mean(axis=0) for s in samples if len(s) > 1])
        dof = sum(len(s) - 1 for s in samples if len(s) > 1)
        within[c] = residuals.T @ residuals / max(dof, 1)
        episode_means = np.array([s.mean(axis=0) for s in samples if len(s) > 1])
        counts = np.array([len(s) for s in samples if len(s) > 1])
        raw = np.cov(episode_means.T) - within[c] * np.mean(1.0 / counts)
        values, vectors = np.linalg.eigh(raw)
        between[c] = (vectors * np.maximum(values, 0.0)) @ vectors.T
    return mean, within, between


MIN_PAIR_SAMPLES = 12
"""Pairs seen fewer times fall back to the command's overall statistics."""


def pair_statistics(
    moves: list[FloatArray], commands: list[NDArray[np.int64]], mean: FloatArray, cov: FloatArray,
    remove_bias: bool = False,
) -> tuple[FloatArray, FloatArray]:  # fmt: skip
    """Mean and covariance of each command given the previous one, ``[previous, command]``.

    With ``remove_bias`` each episode's own offset of each command (randomised dynamics)
    is subtracted first, so what remains is the within-episode part.
    """
    pairs: list[list[FloatArray]] = [[] for _ in range(N_COMMANDS * N_COMMANDS)]
    for move, cmd in zip(moves, commands):
        sample = move.copy()
        if remove_bias:
            for c in np.unique(cmd):
                sample[cmd == c] -= move[cmd == c].mean(axis=0) - mean[c]
        for t in range(1, len(cmd)):
            pairs[cmd[t - 1] * N_COMMANDS + cmd[t]].append(sample[t])
    pair_mean = np.repeat(mean[None], N_COMMANDS, axis=0)
    pair_cov = np.repeat(cov[None], N_COMMANDS, axis=0)
    for index, rows in enumerate(pairs):
        if len(rows) >= MIN_PAIR_SAMPLES:
            p, c = divmod(index, N_COMMANDS)
            pair_mean[p, c] = np.mean(rows, axis=0)
            pair_cov[p, c] = np.cov(np.array(rows).T)
    return pair_mean, pair_cov


REPEATS = 40
"""Commands per repeated-command run (a forward run stays 0.6 m inside the walls)."""


def repeated_statistics(randomize: bool, seed: int) -> tuple[FloatArray, FloatArray]:
    """Mean and covariance of each command repeated ``REPEATS`` times (its steady gait).

    Random sequences mix in the command before the previous one; a command repeated is
    far more regular (ten left turns in a row vary by under 1 mm), which is what keeps
    MuJoCo's robot on the spot while it turns in place for 200 commands.
    """
    env = AiboApproachBallEnv(episode_ending="continue", randomize_dynamics=randomize)
    mean, cov = np.zeros((N_COMMANDS, 3)), np.zeros((N_COMMANDS, 3, 3))
    for command in range(N_COMMANDS):
        _, info = env.reset(seed=seed + command, options={"ball_xy": PARKED_BALL_XY})
        rows = []
        for _ in range(REPEATS):
            start = info
            _, _, _, _, info = env.step(command)
            rows.append(_body_displacement(start, info))
        steady = np.array(rows[1:])
        mean[command], cov[command] = steady.mean(axis=0), np.cov(steady.T)
    env.close()
    return mean, cov


def _body_displacement(start: dict[str, Any], end: dict[str, Any]) -> list[float]:
    """Torso displacement (forward, lateral, yaw) in the start frame."""
    cos, sin = math.cos(start["yaw"]), math.sin(start["yaw"])
    dx, dy = end["x"] - start["x"], end["y"] - start["y"]
    return [
        cos * dx + sin * dy,
        -sin * dx + cos * dy,
        math.remainder(end["yaw"] - start["yaw"], math.tau),
    ]


# -- 3. head -------------------------------------------------------------------------------
@dataclass
class HeadRecord:
    """MuJoCo's state around each recorded command (arrays, one row per command)."""

    start: dict[str, FloatArray]
    end: dict[str, FloatArray]
    command: NDArray[np.int64]
    displacement: FloatArray


def record_head(config: CalibrationConfig) -> HeadRecord:
    """Greedy episodes (every fourth command random) with the head's full state recorded."""
    env = AiboApproachBallEnv()
    walker, head, data = env.walker, env.head, env.data
    pan_dof = int(env.model.joint(C.HEAD_PAN).dofadr[0])
    tilt_dof = int(env.model.joint(C.HEAD_TILT).dofadr[0])
    rng = np.random.default_rng(config.seed + 1)

    def state() -> dict[str, float]:
        x, y, yaw = walker.planar_pose(data)
        ball = env.field.ball_position(data)
        return {
            "x": x, "y": y, "yaw": yaw, "pan": head.pan(data), "tilt": head.tilt(data),
            "pan_rate": float(data.qvel[pan_dof]), "tilt_rate": float(data.qvel[tilt_dof]),
            "pan_target": float(data.ctrl[head.pan_actuator]),
            "tilt_target": float(data.ctrl[head.tilt_actuator]),
            "ball_x": float(ball[0]), "ball_y": float(ball[1]), "pixels": float(env._view.pixels),
        }  # fmt: skip

    starts, ends, cmds = [], [], []
    for episode in range(config.head_episodes):
        obs, _ = env.reset(seed=config.seed * 1000 + episode)
        for _ in range(60):
            command = greedy_policy(obs) if rng.random() > 0.25 else int(rng.integers(N_COMMANDS))
            before = state()
            obs, _, terminated, truncated, _ = env.step(command)
            starts.append(before)
            ends.append(state())
            cmds.append(command)
            if terminated or truncated:
                break
    env.close()
    start = {k: np.array([s[k] for s in starts]) for k in starts[0]}
    end = {k: np.array([s[k] for s in ends]) for k in ends[0]}
    cos, sin = np.cos(start["yaw"]), np.sin(start["yaw"])
    dx, dy = end["x"] - start["x"], end["y"] - start["y"]
    dyaw = np.remainder(end["yaw"] - start["yaw"] + math.pi, math.tau) - math.pi
    disp = np.stack([cos * dx + sin * dy, -sin * dx + cos * dy, dyaw], axis=1)
    return HeadRecord(start, end, np.array(cmds, dtype=np.int64), disp)


def replay_head(calibration: M.Calibration, record: HeadRecord) -> tuple[FloatArray, FloatArray]:
    """The twin's end-of-command (pan, tilt) for MuJoCo's recorded starts and motions."""
    n = record.command.size
    batch = TwinBatch(n, default_settings(), calibration)
    for key in ("x", "y", "yaw", "pan", "pan_rate", "tilt", "tilt_rate", "pan_target"):
        getattr(batch, key)[:] = record.start[key]
    batch.tilt_target[:] = record.start["tilt_target"]
    batch.ball_x[:], batch.ball_y[:] = record.start["ball_x"], record.start["ball_y"]
    batch.pixels[:] = record.start["pixels"].astype(np.int64)
    batch.step(record.command, displacement=record.displacement)
    return batch.pan.copy(), batch.tilt.copy()


def fit_servos(base: M.Calibration, record: HeadRecord) -> tuple[M.Calibration, dict[str, float]]:
    """Coordinate search for the pan and tilt servo parameters (RMS angle at command end)."""
    # Only commands that started with the ball in sight exercise the tracker.
    keep = record.start["pixels"] > 0
    sub = HeadRecord(
        {k: v[keep] for k, v in record.start.items()}, {k: v[keep] for k, v in record.end.items()},
        record.command[keep], record.displacement[keep],
    )  # fmt: skip

    def error(cal: M.Calibration) -> tuple[float, float]:
        pan, tilt = replay_head(cal, sub)
        return (float(np.sqrt(np.mean((pan - sub.end["pan"]) ** 2))),
                float(np.sqrt(np.mean((tilt - sub.end["tilt"]) ** 2))))  # fmt: skip

    cal = base
    grids = {
        ("pan", "omega"): np.geomspace(4.0, 70.0, 16), ("pan", "zeta"): np.linspace(0.1, 1.5, 15),
        ("pan", "yaw_coupling"): np.linspace(0.0, 1.0, 11),
        ("tilt", "omega"): np.geomspace(4.0, 70.0, 16), ("tilt", "zeta"): np.linspace(0.1, 1.5, 15),
        ("tilt", "sag"): np.linspace(-0.01, 0.04, 11),
    }  # fmt: skip
    for _ in range(2):
        for (joint, name), grid in grids.items():
            scores = []
            for value in grid:
                servo = dataclasses.replace(getattr(cal, joint), **{name: float(value)})
                trial = dataclasses.replace(cal, **{joint: servo})
                scores.append(error(trial)[0 if joint == "pan" else 1])
            best = float(grid[int(np.argmin(scores))])
            cal = dataclasses.replace(
                cal, **{joint: dataclasses.replace(getattr(cal, joint), **{name: best})}
            )
    pan_rms, tilt_rms = error(cal)
    hold_pan, hold_tilt = sub.start["pan"], sub.start["tilt"]
    return cal, {
        "head_commands": float(keep.sum()),
        "pan_rms_rad": pan_rms,
        "tilt_rms_rad": tilt_rms,
        "pan_rms_if_static_rad": float(np.sqrt(np.mean((hold_pan - sub.end["pan"]) ** 2))),
        "tilt_rms_if_static_rad": float(np.sqrt(np.mean((hold_tilt - sub.end["tilt"]) ** 2))),
    }


# -- 4. camera -------------------------------------------------------------------------------
@dataclass
class CameraRecord:
    """Random head poses and ball positions with MuJoCo's pixel counts."""

    pose: dict[str, FloatArray]
    obstacles: FloatArray
    pixels: FloatArray


def record_camera(config: CalibrationConfig, geometry: M.Geometry) -> CameraRecord:
    """Ray-cast ball pixels for random head angles, ball positions and (a third) obstacles."""
    env = AiboApproachBallEnv()
    env.reset(seed=0, options={"ball_xy": PARKED_BALL_XY})
    model, data, walker = env.model, env.data, env.walker
    rng = np.random.default_rng(config.seed + 2)
    x, y, yaw = walker.planar_pose(data)
    rows, obstacles, pixels = [], [], []
    for index in range(config.camera_samples):
        pan = rng.uniform(-spec.PAN_LIMIT, spec.PAN_LIMIT)
        tilt = rng.uniform(*geometry.tilt_range)
        distance = math.exp(rng.uniform(math.log(0.15), math.log(3.5)))
        bearing = yaw + pan + rng.uniform(-0.6, 0.6)
        ball = np.array([x + 0.16 * math.cos(yaw) + distance * math.cos(bearing),
                         y + 0.16 * math.sin(yaw) + distance * math.sin(bearing)])  # fmt: skip
        obstacle = np.array(PARKED_OBSTACLE)
        if index % 3 == 0 and distance > 0.5:
            obstacle = (
                ball
                + (rng.uniform(0.25, 0.9) * distance)
                * np.array([-math.cos(bearing), -math.sin(bearing)])
                + rng.normal(0.0, 0.08, size=2)
            )
        data.qpos[env.head.pan_qpos_adr], data.qpos[env.head.tilt_qpos_adr] = pan, tilt
        env.field.place_ball(data, ball)
        env.field.place_obstacles(data, obstacle[None])
        mujoco.mj_kinematics(model, data)
        mujoco.mj_camlight(model, data)
        view = env.head.camera.observe(data)
        rows.append([x, y, yaw, pan, tilt, ball[0], ball[1]])
        obstacles.append(obstacle)
        pixels.append(view.pixels)
    env.close()
    table = np.array(rows)
    names = ("x", "y", "yaw", "pan", "tilt", "ball_x", "ball_y")
    return CameraRecord({k: table[:, i] for i, k in enumerate(names)}, np.array(obstacles)[:, None, :],
                        np.array(pixels, dtype=float))  # fmt: skip


PARKED_OBSTACLE = (-6.0, -6.0)


def twin_areas(calibration: M.Calibration, record: CameraRecord) -> FloatArray:
    """The twin's unscaled visible disc area (px^2) for each recorded pose."""
    unit = dataclasses.replace(calibration, pixel_scale=1e6, pixel_offset=0.0)
    p = record.pose
    camera = M.camera_pose(calibration.geometry, p["x"], p["y"], p["yaw"], p["pan"], p["tilt"])
    pixels, _, _ = M.ball_pixels(unit, camera, p["ball_x"], p["ball_y"], record.obstacles)
    return pixels / 1e6


def fit_pixels(
    calibration: M.Calibration, record: CameraRecord
) -> tuple[M.Calibration, dict[str, float]]:
    """Least-squares ``d = k1 A + k0 sqrt(A)`` on the poses both cameras see the ball in."""
    area = twin_areas(calibration, record)
    both = (area > 0) & (record.pixels > 0)
    design = np.stack([area[both], np.sqrt(area[both])], axis=1)
    (k1, k0), *_ = np.linalg.lstsq(design, record.pixels[both], rcond=None)
    cal = dataclasses.replace(calibration, pixel_scale=float(k1), pixel_offset=float(k0))
    p = record.pose
    camera = M.camera_pose(cal.geometry, p["x"], p["y"], p["yaw"], p["pan"], p["tilt"])
    twin, _, _ = M.ball_pixels(cal, camera, p["ball_x"], p["ball_y"], record.obstacles)
    seen_mj, seen_twin = record.pixels > 0, twin > 0
    big = both & (record.pixels >= 20)
    occluded = record.obstacles[:, 0, 0] > -5.0
    return cal, {
        "camera_samples": float(record.pixels.size),
        "visibility_agreement": float(np.mean(seen_mj == seen_twin)),
        "visibility_agreement_with_obstacle": float(np.mean((seen_mj == seen_twin)[occluded])),
        "pixels_median_abs_rel_error_ge20px": float(
            np.median(np.abs(twin[big] - record.pixels[big]) / record.pixels[big])
        ),
        "pixels_mean_rel_error_ge20px": float(
            np.mean((twin[big] - record.pixels[big]) / record.pixels[big])
        ),
        "pixels_mean_abs_error": float(np.mean(np.abs(twin[both] - record.pixels[both]))),
    }


# -- 5. contacts -------------------------------------------------------------------------------
def measure_contacts() -> dict[str, Any]:
    """Walk into an obstacle, into the ball (three lateral offsets) and into a wall."""
    env = AiboApproachBallEnv(episode_ending="continue")
    env.reset(seed=0, options={"ball_xy": PARKED_BALL_XY})
    env.field.place_obstacles(env.data, np.array([[0.8, 0.0]]))
    mujoco.mj_forward(env.model, env.data)
    closest = math.inf
    for _ in range(12):
        _, _, _, _, info = env.step(C_FORWARD)
        closest = min(closest, math.hypot(info["x"] - 0.8, info["y"]))
    kicks, speeds, decays, before, after = [], [], [], [], []
    for lateral in (-0.03, 0.0, 0.03):
        _, info = env.reset(seed=0, options={"ball_xy": (0.6, lateral)})
        track: list[float] = []
        for _ in range(12):
            previous = info
            ball0 = env.field.ball_position(env.data)[:2]
            _, _, _, _, info = env.step(C_FORWARD)
            ball1 = env.field.ball_position(env.data)[:2]
            c, s = math.cos(info["yaw"]), math.sin(info["yaw"])
            rel = ball0 - np.array([info["x"], info["y"]])
            forward = c * rel[0] + s * rel[1]
            moved = float(np.hypot(*(ball1 - ball0)))
            if moved > 0.01 and not track:
                after.append(forward)
                rel1 = ball1 - np.array([info["x"], info["y"]])
                kicks.append(c * rel1[0] + s * rel1[1])
            elif not track:
                before.append(forward)
                del previous
            if moved > 0.01 or track:
                track.append(moved)
        if len(track) >= 3:
            speeds.append(float(np.mean(track[1:3])))
            decays.append(
                float(np.clip(np.mean(np.array(track[2:]) / np.array(track[1:-1])), 0.0, 1.0))
            )
    fell_at = -1
    _, info = env.reset(seed=0, options={"ball_xy": PARKED_BALL_XY})
    for command in range(70):
        _, _, terminated, _, info = env.step(C_FORWARD)
        if terminated:
            fell_at = command + 1
            break
    env.close()
    return {
        "obstacle_contact": closest,
        "ball_front": 0.5 * (min(before) + max(after)) if before and after else 0.06,
        "kick_distance": float(np.mean(kicks)) if kicks else 0.15,
        "kick_speed": float(np.mean(speeds)) if speeds else 0.0,
        "kick_decay": float(np.mean(decays)) if decays else 0.0,
        "wall_fall_command": fell_at,
    }


C_FORWARD = 0


FALL_DELAY = 3
"""A fall within this many commands of a contact counts as caused by it."""


def measure_obstacle_falls(config: CalibrationConfig, contact: float) -> dict[str, float]:
    """Greedy episodes among two obstacles: how often a command in contact ends in a fall."""
    env = AiboApproachBallEnv(num_obstacles=2)
    contact_commands = falls = 0
    for episode in range(config.obstacle_episodes):
        obs, _ = env.reset(seed=config.seed * 1000 + episode)
        centres = env.data.mocap_pos[env.field.obstacle_mocap[:2], :2].copy()
        last_contact = -FALL_DELAY - 1
        for command in range(MAX_EPISODE_STEPS):  # the bare env has no TimeLimit
            obs, _, terminated, _, info = env.step(greedy_policy(obs))
            gap = np.hypot(centres[:, 0] - info["x"], centres[:, 1] - info["y"]).min()
            if gap < contact + CONTACT_MARGIN:
                contact_commands += 1
                last_contact = command
            if terminated:
                # Toppling takes a command or two, by when the torso has left the contact.
                falls += bool(info["fell"]) and command - last_contact <= FALL_DELAY
                break
    env.close()
    return {
        "obstacle_contact_commands": float(contact_commands),
        "obstacle_contact_falls": float(falls),
        "obstacle_fall_probability": falls / max(contact_commands, 1),
    }


# -- all -------------------------------------------------------------------------------------
def calibrate(config: CalibrationConfig = CalibrationConfig()) -> M.Calibration:
    """Measure everything and return the fitted calibration."""
    t0 = time.perf_counter()
    probe = AiboApproachBallEnv()
    geometry, measured = measure_geometry(probe), measured_on(probe)
    probe.close()
    nominal_moves = measure_displacements(config, randomize=False)
    random_moves = measure_displacements(config, randomize=True)
    nominal = gait_statistics(*nominal_moves)
    random = gait_statistics(*random_moves)
    pairs = pair_statistics(*nominal_moves, nominal[0], nominal[1] + nominal[2])
    random_pairs = pair_statistics(*random_moves, random[0], random[1], remove_bias=True)
    for (pair_mean, pair_cov), randomize in ((pairs, False), (random_pairs, True)):
        repeat_mean, repeat_cov = repeated_statistics(randomize, config.seed)
        for command in range(N_COMMANDS):  # a command after itself: its steady gait
            pair_mean[command, command] = repeat_mean[command]
            pair_cov[command, command] = repeat_cov[command]
    contacts = measure_contacts()
    obstacle_falls = measure_obstacle_falls(config, float(contacts["obstacle_contact"]))
    cal = M.Calibration(
        measured_on=measured,
        geometry=geometry,
        gait_mean=nominal[0],
        gait_cov=nominal[1] + nominal[2],
        random_gait_mean=random[0],
        random_within_cov=random[1],
        random_between_cov=random[2],
        pair_mean=pairs[0],
        pair_cov=pairs[1],
        random_pair_mean=random_pairs[0],
        random_pair_cov=random_pairs[1],
        pan=M.Servo(omega=40.0, zeta=0.5, yaw_coupling=0.1, sag=0.0),
        tilt=M.Servo(omega=40.0, zeta=0.5, yaw_coupling=0.0, sag=0.014),
        pixel_scale=1.0,
        pixel_offset=0.0,
        obstacle_contact=float(contacts["obstacle_contact"]),
        obstacle_fall_probability=obstacle_falls["obstacle_fall_probability"],
        ball_contact=(float(contacts["ball_front"]), geometry.footprint[1] + geometry.ball_radius),
        kick_distance=float(contacts["kick_distance"]),
        kick_speed=float(contacts["kick_speed"]),
        kick_decay=float(contacts["kick_decay"]),
        meta={},
    )
    cal, camera_fit = fit_pixels(cal, record_camera(config, geometry))
    cal, head_fit = fit_servos(cal, record_head(config))
    meta = {
        "command": "python -m envs.kinematic.calibrate",
        "config": dataclasses.asdict(config),
        "mujoco_version": mujoco.__version__,
        "camera_fit": camera_fit,
        "head_fit": head_fit,
        "wall_fall_command_forward_from_centre": contacts["wall_fall_command"],
        "obstacle_falls": obstacle_falls,
        "seconds": round(time.perf_counter() - t0, 1),
        "image_pixels": int(np.prod(measured.camera_resolution)),
    }
    return dataclasses.replace(cal, meta=meta)


def main(argv: list[str] | None = None) -> None:
    """Run the calibration and write the file."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument(
        "--output", type=Path, default=DEFAULT_OUTPUT, help="calibration file to write"
    )
    parser.add_argument("--quick", action="store_true", help="a small measurement (seconds)")
    parser.add_argument("--seed", type=int, default=0, help="seed of all measurements")
    args = parser.parse_args(argv)
    config = dataclasses.replace(QUICK if args.quick else CalibrationConfig(), seed=args.seed)
    cal = calibrate(config)
    write_text_atomic(args.output, json.dumps(cal.to_json(), indent=1) + "\n")
    print(f"wrote {args.output} in {cal.meta['seconds']} s")
    print(json.dumps({k: cal.meta[k] for k in ("camera_fit", "head_fit")}, indent=1))


if __name__ == "__main__":
    main()
