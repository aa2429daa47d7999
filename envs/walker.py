"""The walker: the quadruped's named state accessors and its start-stop trot gait.

The gait is the robot's "low-level walking software": one command is one gait cycle in
which the body follows a constant-curvature arc with a cosine speed profile while the
diagonal leg pairs swing one after the other. Feet are planned in the world frame
(stance feet stay put), converted to hip coordinates and solved by analytic inverse
kinematics into position-servo targets. Every cycle starts and ends in the same standing
pose, so a command's effect barely depends on the previous one. The joint targets of each
command are computed once (open loop) and replayed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from envs import constants as C

FloatArray = NDArray[np.float64]


def leg_inverse_kinematics(foot: FloatArray, knee_backward: NDArray[np.bool_]) -> FloatArray:
    """Joint angles that put each foot centre at ``foot`` (hip frame, torso axes).

    The chain is abduction about x, then hip pitch and knee about y, with thigh and shin
    hanging along -z. Positive pitch swings the foot backward.

    Args:
        foot: ``(..., 4, 3)`` foot-centre positions relative to each hip.
        knee_backward: ``(4,)`` per leg, whether its knee points backward (front legs).

    Returns:
        ``(..., 4, 3)`` angles (abduction, hip, knee).

    Raises:
        ValueError: If a target is out of the leg's reach.
    """
    px, py, pz = foot[..., 0], foot[..., 1], foot[..., 2]
    abduct = np.arctan2(py, -pz)
    reach = np.hypot(py, pz)
    dist_sq = px**2 + reach**2
    l1, l2 = C.THIGH_LENGTH, C.SHIN_LENGTH
    cos_knee = (dist_sq - l1**2 - l2**2) / (2.0 * l1 * l2)
    if np.any(np.abs(cos_knee) > 1.0):
        raise ValueError("foot target out of the leg's reach (|cos knee| > 1)")
    knee = np.where(knee_backward, -1.0, 1.0) * np.arccos(cos_knee)
    line = np.arctan2(-px, reach)
    hip = line - np.arctan2(l2 * np.sin(knee), l1 + l2 * np.cos(knee))
    return np.stack([abduct, hip, knee], axis=-1)


def leg_forward_kinematics(angles: FloatArray) -> FloatArray:
    """Foot-centre positions relative to the hips for ``(..., 4, 3)`` joint angles."""
    abduct, hip, knee = angles[..., 0], angles[..., 1], angles[..., 2]
    l1, l2 = C.THIGH_LENGTH, C.SHIN_LENGTH
    x = -l1 * np.sin(hip) - l2 * np.sin(hip + knee)
    down = l1 * np.cos(hip) + l2 * np.cos(hip + knee)
    return np.stack([x, down * np.sin(abduct), -down * np.cos(abduct)], axis=-1)


STAND_FOOT = np.array([0.0, 0.0, -(C.STAND_HIP_HEIGHT - C.FOOT_RADIUS)])
"""Each foot centre relative to its hip when standing: straight below it."""
STAND_ANGLES = leg_inverse_kinematics(np.tile(STAND_FOOT, (4, 1)), C.KNEE_BENDS_BACKWARD)
"""Standing joint angles, ``(4, 3)`` in ``LEGS`` x ``LEG_JOINTS`` order."""


@dataclass(frozen=True)
class StepCommand:
    """The body motion one gait cycle asks for (before slippage).

    Attributes:
        arc_length: Distance the torso centre travels along its arc (m); 0 turns in place.
        yaw: Heading change over the cycle (rad), positive = counter-clockwise (left).
    """

    arc_length: float
    yaw: float


def _smooth(u: FloatArray) -> FloatArray:
    """Cosine ease from 0 to 1 on [0, 1]: zero speed at both ends."""
    return 0.5 - 0.5 * np.cos(np.pi * np.clip(u, 0.0, 1.0))


def body_pose_along_arc(command: StepCommand, progress: FloatArray) -> FloatArray:
    """Planar torso pose ``(x, y, yaw)`` in the start frame at arc progress ``progress``."""
    yaw = command.yaw * progress
    if abs(command.yaw) < 1e-9:
        x, y = command.arc_length * progress, np.zeros_like(progress)
    else:
        radius = command.arc_length / command.yaw
        x, y = radius * np.sin(yaw), radius * (1.0 - np.cos(yaw))
    return np.stack([x, y, yaw], axis=-1)


def _to_frame(pose: FloatArray, points: FloatArray) -> FloatArray:
    """Express world-plane points in the planar frames ``pose`` (n, 3).

    ``points`` is ``(n, k, 2)`` (points per frame) or ``(k, 2)`` (the same for all);
    the result is ``(n, k, 2)``.
    """
    cos, sin = np.cos(pose[:, 2])[:, None], np.sin(pose[:, 2])[:, None]
    dx = points[..., 0] - pose[:, None, 0]
    dy = points[..., 1] - pose[:, None, 1]
    return np.stack([cos * dx + sin * dy, -sin * dx + cos * dy], axis=-1)


def plan_step(command: StepCommand, n_ticks: int) -> FloatArray:
    """Joint targets for one gait cycle of ``n_ticks`` control ticks.

    Pair (FL, RR) swings in the first half-cycle, (FR, RL) in the second; each swing takes
    ``SWING_FRACTION`` of its half, centred, with all four feet down around the switch.

    Returns:
        ``(n_ticks, 12)`` leg joint targets in ``LEG_JOINT_NAMES`` order; the last row is
        the standing pose.
    """
    phase = np.arange(1, n_ticks + 1) / n_ticks
    body = body_pose_along_arc(command, _smooth(phase))
    end = body_pose_along_arc(command, np.ones(1))
    hips = C.HIP_POSITIONS[:, :2]  # the feet start (and end) under the hips
    cos, sin = np.cos(end[0, 2]), np.sin(end[0, 2])
    end_feet = end[0, :2] + hips @ np.array([[cos, sin], [-sin, cos]])

    pad = 0.5 * (1.0 - C.SWING_FRACTION) / 2.0  # idle share at each end of a half-cycle
    swing_start = np.array([pad, 0.5 + pad, 0.5 + pad, pad])  # FL, FR, RL, RR
    swing = np.clip((phase[:, None] - swing_start) / (0.5 * C.SWING_FRACTION), 0.0, 1.0)
    blend = _smooth(swing)[..., None]
    feet_world = hips + blend * (end_feet - hips)  # (n, 4, 2)
    lift = C.STEP_HEIGHT * np.sin(np.pi * swing)

    foot_rel = np.empty((n_ticks, 4, 3))
    foot_rel[..., :2] = _to_frame(body, feet_world) - hips
    foot_rel[..., 2] = STAND_FOOT[2] + lift
    angles = leg_inverse_kinematics(foot_rel, C.KNEE_BENDS_BACKWARD)
    angles[-1] = STAND_ANGLES
    return angles.reshape(n_ticks, 12)


def calibrated_commands() -> tuple[StepCommand, ...]:
    """The commands as the gait is asked for them (``constants.COMMANDED_STEPS``)."""
    return tuple(StepCommand(float(arc), float(np.radians(yaw))) for arc, yaw in C.COMMANDED_STEPS)


class AiboWalker:
    """Named access to the robot's body and legs inside a compiled scene, and its gait.

    The head (camera, tracker, pan and tilt) has its own owner, :class:`envs.head.Head`.

    Args:
        model: The compiled scene (``assets/scene.xml``).
        n_ticks: Control ticks per gait cycle.
        commands: One step command per action, in action order (default: the calibrated
            ones).
    """

    def __init__(
        self, model: mujoco.MjModel, n_ticks: int, commands: tuple[StepCommand, ...] | None = None
    ) -> None:
        self.model = model
        self.leg_actuators = np.array([model.actuator(n).id for n in C.LEG_JOINT_NAMES])
        self.torso_body = int(model.body(C.TORSO_BODY).id)
        self.root_qpos_adr = int(model.joint(C.ROOT_JOINT).qposadr[0])
        """Address of the free root joint in ``qpos``: position (3), then quaternion (4)."""
        # Contiguous actuator block lets a tick write all 12 leg targets in one slice.
        first = int(self.leg_actuators[0])
        if not np.array_equal(self.leg_actuators, np.arange(first, first + 12)):
            raise ValueError("leg actuators must be declared contiguously in LEG_JOINT_NAMES order")
        self.leg_ctrl = slice(first, first + 12)
        commands = calibrated_commands() if commands is None else commands
        self.step_targets = np.stack([plan_step(c, n_ticks) for c in commands])
        """``(N_COMMANDS, n_ticks, 12)`` joint targets of each command's gait cycle."""
        torso = model.geom(C.TORSO_COLLISION_GEOM)
        self.footprint = (
            float(torso.size[0]),
            float(np.abs(C.HIP_POSITIONS[:, 1]).max() + C.FOOT_RADIUS),
        )
        """Torso half-length and half-width (m), feet included, around the torso centre."""

    # -- state accessors ------------------------------------------------------------------
    def planar_pose(self, data: mujoco.MjData) -> FloatArray:
        """Torso ``(x, y, yaw)`` on the field."""
        adr = self.root_qpos_adr
        x_pos, y_pos, _, w, x, y, z = data.qpos[adr : adr + 7].tolist()
        yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
        return np.array([x_pos, y_pos, yaw])

    def torso_height(self, data: mujoco.MjData) -> float:
        """Height of the torso centre above the floor."""
        return float(data.xpos[self.torso_body, 2])

    def torso_tilt(self, data: mujoco.MjData) -> float:
        """Angle between the torso's up axis and the world's vertical (rad)."""
        up_z = float(data.xmat[self.torso_body, 8])
        return math.acos(max(-1.0, min(1.0, up_z)))
