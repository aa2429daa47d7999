"""Physical constants: names, dimensions and timings of the robot, its gait and camera.

The physical numbers the env depends on live here, so the model file and the gait agree;
the task's shared facts (command names and count, pan limit, image size, episode length,
discount, episode endings) live in :mod:`aibo_common.spec`. Lengths in metres, angles in radians, times in seconds.
"""

from __future__ import annotations

import numpy as np

from aibo_common.spec import COMMAND_NAMES, N_COMMANDS

# --- Model element names (assets/aibo.xml, assets/scene.xml) --------------------------
LEGS = ("FL", "FR", "RL", "RR")
"""Leg prefixes: front-left, front-right, rear-left, rear-right."""
LEG_JOINTS = ("abduct", "hip", "knee")
"""Joint suffixes of one leg, from the torso outward."""
LEG_JOINT_NAMES = tuple(f"{leg}_{joint}" for leg in LEGS for joint in LEG_JOINTS)
ROOT_JOINT = "root"
"""The torso's free joint."""
HEAD_PAN = "head_pan"
HEAD_TILT = "head_tilt"
TORSO_BODY = "torso"
TORSO_COLLISION_GEOM = "torso_collision"
HEAD_BODY = "head"
HEAD_CAMERA = "head_camera"
OVERVIEW_CAMERA = "overview"
FIELD_CAMERA = "field"
BALL_BODY = "ball"
BALL_GEOM = "ball"
OBSTACLE_BODIES = ("obstacle_0", "obstacle_1", "obstacle_2")
FOOT_GEOMS = tuple(f"{leg}_foot" for leg in LEGS)
HOME_KEYFRAME = "home"

# Geom groups (see the comments in the MJCF files).
GROUP_FIELD = 0
GROUP_PROPS = 1
GROUP_ROBOT_VISUAL = 2
GROUP_ROBOT_COLLISION = 3

# --- Robot geometry (ERS-210 scale) ----------------------------------------------------
THIGH_LENGTH = 0.07
SHIN_LENGTH = 0.07
FOOT_RADIUS = 0.012
HIP_POSITIONS = np.array(
    [[0.065, 0.06, -0.02], [0.065, -0.06, -0.02], [-0.065, 0.06, -0.02], [-0.065, -0.06, -0.02]]
)
"""Hip (abduction joint) positions in the torso frame, in ``LEGS`` order."""
KNEE_BENDS_BACKWARD = np.array([True, True, False, False])
"""Front knees point backward, rear knees forward (as on the AIBO)."""
STAND_HIP_HEIGHT = 0.11
"""Height of the hips above the floor when standing."""
STAND_TORSO_HEIGHT = STAND_HIP_HEIGHT - HIP_POSITIONS[0, 2]
TILT_RANGE = (-0.3, 1.3)
"""The head tilt joint's range; positive tilts the nose down."""

# --- Camera ------------------------------------------------------------------------------
CAMERA_FOVY_DEG = 41.1
"""Vertical field of view; 57.6 deg horizontally with square pixels (the ERS-210's)."""

# --- Timing -----------------------------------------------------------------------------
PHYSICS_TIMESTEP = 0.005
"""The model's timestep (5 ms: the gait was designed and calibrated for it)."""
CONTROL_PERIOD = 0.01
"""Joint targets are updated every 10 ms (the real AIBO's servo frame is 8 ms)."""
GAIT_PERIOD = 0.5
"""One walking command is one gait cycle of this duration."""
SETTLE_TIME = 0.1
"""At reset the robot stands (and its head tracks) this long before the first command."""
SETTLE_TRACK_EVERY = 2
"""While settling, the head re-aims every this many control ticks (from the 2nd tick)."""
TICKS_PER_COMMAND = round(GAIT_PERIOD / CONTROL_PERIOD)
"""Control ticks per command (50)."""
SETTLE_TICKS = round(SETTLE_TIME / CONTROL_PERIOD)
"""Control ticks of the settle at reset (10)."""

# --- Gait -------------------------------------------------------------------------------
SWING_FRACTION = 0.6
"""Each diagonal pair swings during this fraction of its half-cycle (the rest: 4 feet down)."""
STEP_HEIGHT = 0.025
"""Foot lift at mid-swing."""

NOMINAL_DISPLACEMENT = np.array(
    [
        [0.080, 0.0, 0.0],
        [0.060, 0.0, 15.0],
        [0.060, 0.0, -15.0],
        [0.0, 0.0, 25.0],
        [0.0, 0.0, -25.0],
    ]
)
"""What each command is meant to do: forward (m), lateral (m), yaw (deg) in the body frame."""

COMMANDED_STEPS = np.array(
    [[0.0723, -0.63], [0.0509, 12.26], [0.0549, -13.20], [0.0, 20.83], [0.0, -20.95]]
)
"""What the gait is asked for, per command: arc length (m), yaw (deg).

Calibrated so that the mean measured effect matches ``NOMINAL_DISPLACEMENT`` (feet slip,
and the trot's fixed swing order makes it slightly asymmetric); re-fit with
``python -m envs.gait_table --fit`` after changing the robot or the gait.
"""

if NOMINAL_DISPLACEMENT.shape != (N_COMMANDS, 3) or COMMANDED_STEPS.shape != (N_COMMANDS, 2):
    raise ImportError(  # a command without a gait row would only fail when stepped
        f"envs/constants.py: NOMINAL_DISPLACEMENT has {len(NOMINAL_DISPLACEMENT)} rows and "
        f"COMMANDED_STEPS {len(COMMANDED_STEPS)}, but aibo_common.spec.COMMAND_NAMES has "
        f"{N_COMMANDS} commands {COMMAND_NAMES}: give every command a row in both, in that "
        "order (its nominal effect, and a first guess of its commanded arc and yaw), re-fit "
        "with python -m envs.gait_table --fit, then re-measure the twin with "
        "python -m envs.kinematic.calibrate"
    )

# --- Domain randomisation (``randomize_dynamics=True``), drawn at each reset ----------
FOOT_FRICTION_RANGE = (0.4, 1.2)
"""Sliding friction of the four feet ~ U(low, high) (nominal: 1.0)."""
TORSO_MASS_SCALE_RANGE = (0.8, 1.2)
"""Torso mass and inertia scaled by ~ U(low, high)."""
SERVO_GAIN_SCALE_RANGE = (0.7, 1.3)
"""Each leg servo's gain (kp) scaled by ~ U(low, high), independently per joint."""
