"""A top-down ``rgb_array`` frame of one twin env, drawn in NumPy (no OpenGL, no matplotlib).

The field (green) inside its walls (white), the obstacles (blue), the ball (orange),
the robot's torso footprint (grey), and the head camera's field of view (yellow wedge
along the head's direction).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from envs.kinematic.simulator import TwinBatch

FRAME_SIZE = 400
"""Frame side in pixels."""
FIELD = (40, 120, 60)
WALL = (240, 240, 240)
OBSTACLE = (60, 75, 200)
BALL = (255, 115, 15)
ROBOT = (90, 90, 90)
VIEW = (250, 220, 80)


def top_down(batch: TwinBatch, index: int, size: int = FRAME_SIZE) -> NDArray[np.uint8]:
    """Draw env ``index`` of ``batch`` as a ``(size, size, 3)`` uint8 frame, north up."""
    g = batch.geometry
    half = g.field_half_size + 0.1  # walls included
    scale = size / (2.0 * half)
    centres = (np.arange(size) + 0.5) / scale - half
    wx, wy = np.meshgrid(centres, -centres)  # image rows run north to south
    frame = np.empty((size, size, 3), dtype=np.uint8)
    frame[:] = WALL
    inside = (np.abs(wx) <= g.field_half_size) & (np.abs(wy) <= g.field_half_size)
    frame[inside] = FIELD
    x, y, yaw = batch.x[index], batch.y[index], batch.yaw[index]
    heading = yaw + batch.pan[index]
    dx, dy = wx - x, wy - y
    reach = np.hypot(dx, dy)
    half_fov = math.atan(0.5 * batch.cal.measured_on.camera_resolution[0] / g.focal)
    off = np.abs(np.remainder(np.arctan2(dy, dx) - heading + math.pi, 2.0 * math.pi) - math.pi)
    frame[(off <= half_fov) & (reach < 1.0) & inside] = VIEW
    for ox, oy in batch.obstacles[index]:
        frame[np.hypot(wx - ox, wy - oy) <= g.obstacle_radius] = OBSTACLE
    c, s = math.cos(yaw), math.sin(yaw)
    fx, fy = c * dx + s * dy, -s * dx + c * dy
    half_length, half_width = g.footprint
    frame[(np.abs(fx) <= half_length) & (np.abs(fy) <= half_width)] = ROBOT
    ball = np.hypot(wx - batch.ball_x[index], wy - batch.ball_y[index])
    frame[ball <= max(g.ball_radius, 1.5 / scale)] = BALL
    return frame
