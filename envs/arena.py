"""The arena: the walled field, the ball and the obstacles that can hide it.

Placement is all that lives here: where the ball and the obstacles start, drawn from the
env's seeded generator. The field's size is read from the model, so the MJCF stays the
single source of truth.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from envs import constants as C

if TYPE_CHECKING:  # MuJoCo only in annotations: obstacle placement is pure NumPy
    import mujoco

FloatArray = NDArray[np.float64]

OBSTACLE_CLEARANCE = 0.45
"""Minimum distance (m) between obstacle centres, the robot's start and the ball."""
WALL_MARGIN = 0.3
"""Obstacle centres stay at least this far (m) inside the field's edge."""
BETWEEN_MIN_GAP = 3.0 * OBSTACLE_CLEARANCE
"""The first obstacle goes between robot and ball only if they are this far apart (m)."""
BETWEEN_FRACTION_RANGE = (0.3, 0.7)
"""Where along the robot-ball line the first obstacle is drawn, ~ U(low, high)."""
BETWEEN_SCATTER = 0.1
"""Standard deviation (m) of the first obstacle's offset from that line, per axis."""
BETWEEN_TRIES = 100
"""Tries near the line before the first obstacle may stand anywhere."""
PLACEMENT_TRIES = 1000
"""Tries per obstacle before placement gives up (only a field far too small fails)."""


class Field:
    """Named access to the ball and obstacles in a compiled scene.

    Args:
        model: Compiled scene (``assets/scene.xml``).
    """

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        floor = model.geom("floor")
        self.half_size = float(floor.size[0])
        """Half the side of the square field (m): the walls stand just outside it."""
        ball_joint = model.joint(C.BALL_BODY)
        self.ball_qpos_adr = int(ball_joint.qposadr[0])
        self.ball_dof_adr = int(ball_joint.dofadr[0])
        self.ball_geom = int(model.geom(C.BALL_GEOM).id)
        self.ball_radius = float(model.geom_size[self.ball_geom, 0])
        bodies = [model.body(name).id for name in C.OBSTACLE_BODIES]
        self.obstacle_mocap = np.array([model.body_mocapid[body] for body in bodies])
        self.parked_xy = model.body_pos[bodies, :2].copy()
        """Where unused obstacles wait, outside the walls: their position in the model."""

    @property
    def max_obstacles(self) -> int:
        """How many obstacles the scene holds."""
        return int(self.obstacle_mocap.size)

    def ball_position(self, data: mujoco.MjData) -> FloatArray:
        """Ball centre (x, y, z) on the field."""
        return np.array(data.qpos[self.ball_qpos_adr : self.ball_qpos_adr + 3])

    def place_ball(self, data: mujoco.MjData, xy: FloatArray) -> None:
        """Put the ball at rest on the floor at ``xy``."""
        adr = self.ball_qpos_adr
        data.qpos[adr : adr + 7] = [xy[0], xy[1], self.ball_radius, 1.0, 0.0, 0.0, 0.0]
        data.qvel[self.ball_dof_adr : self.ball_dof_adr + 6] = 0.0

    def place_obstacles(self, data: mujoco.MjData, positions: FloatArray) -> None:
        """Stand the first ``len(positions)`` obstacles at ``positions``; park the rest."""
        for index, mocap in enumerate(self.obstacle_mocap):
            xy = positions[index] if index < len(positions) else self.parked_xy[index]
            data.mocap_pos[mocap] = [xy[0], xy[1], 0.0]

    def sample_obstacles(
        self, rng: np.random.Generator, count: int, robot_xy: FloatArray, ball_xy: FloatArray
    ) -> FloatArray:
        """:func:`draw_obstacle_positions` on this field."""
        return draw_obstacle_positions(rng, count, self.half_size, robot_xy, ball_xy)


def draw_obstacle_positions(
    rng: np.random.Generator,
    count: int,
    half_size: float,
    robot_xy: FloatArray,
    ball_xy: FloatArray,
) -> FloatArray:
    """Draw ``count`` obstacle positions on a field of half side ``half_size`` (m).

    Clear of the robot, the ball and each other. The first obstacle stands near the
    robot-ball line when the ball is far enough for it to fit between them (where the
    paper's other robots hide the ball); the others stand anywhere on the field. Pure
    NumPy, so the kinematic twin draws the same obstacles for a seed as the MuJoCo env.

    Raises:
        RuntimeError: If no clear position is found (a field far too small).
    """
    positions: list[FloatArray] = []
    limit = half_size - WALL_MARGIN
    gap = float(np.linalg.norm(ball_xy - robot_xy))
    for index in range(count):
        for attempt in range(PLACEMENT_TRIES):
            between = index == 0 and gap > BETWEEN_MIN_GAP and attempt < BETWEEN_TRIES
            if between:
                xy = robot_xy + rng.uniform(*BETWEEN_FRACTION_RANGE) * (ball_xy - robot_xy)
                xy = xy + rng.normal(0.0, BETWEEN_SCATTER, size=2)
            else:
                xy = rng.uniform(-limit, limit, size=2)
            clear = [robot_xy, ball_xy, *positions]
            if all(np.linalg.norm(xy - p) > OBSTACLE_CLEARANCE for p in clear):
                positions.append(xy)
                break
        else:
            raise RuntimeError(f"no clear position for obstacle {index} on the field")
    return np.array(positions).reshape(count, 2)
