"""The robot's 88 x 60 camera as a ball detector, and the head's ball tracker, without OpenGL.

The ball's size ``d`` is the number of pixels whose ray, through the pixel centre, hits
the ball before anything else. Rays are only cast where the ball can project: the
pixels of its exact projected bounding box whose rays meet the ball's sphere. A broad
phase then asks which other geoms could stand between the camera and the ball (their
bounding spheres overlap the ball's viewing cone); if some could, those rays are cast
through the scene with ``mujoco.mj_multiRay`` and only the rays whose first hit is the
ball count; if none could, the ball is the first hit of every such ray by construction.
Field geoms (floor, walls) are never cast against: they cannot stand between a camera
above the floor and a ball on it.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from envs import constants as C

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class BallView:
    """What one camera frame says about the ball.

    Attributes:
        pixels: Number of pixels in which the ball is the first thing hit (0..5280).
        offset_x: Mean horizontal image coordinate of those pixels over the focal length
            (tangent of the angle right of the optical axis); 0 when not visible.
        offset_y: Likewise vertically, positive up; 0 when not visible.
    """

    pixels: int
    offset_x: float = 0.0
    offset_y: float = 0.0

    @property
    def visible(self) -> bool:
        """Whether at least one pixel shows the ball."""
        return self.pixels > 0


NOT_VISIBLE = BallView(0)


class BallCamera:
    """Counts the ball's pixels in a camera's image by ray casting.

    Args:
        model: Compiled scene.
        camera: Name of the camera (its ``fovy`` sets the focal length).
        width: Image width in pixels.
        height: Image height in pixels.
        ball_geom: Name of the ball's sphere geom.
        exclude_body: Body whose geoms are never hit (the head the camera sits in).
        occluder_groups: Geom groups that can hide the ball.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        camera: str = C.HEAD_CAMERA,
        width: int = C.CAMERA_WIDTH,
        height: int = C.CAMERA_HEIGHT,
        ball_geom: str = C.BALL_GEOM,
        exclude_body: str = C.HEAD_BODY,
        occluder_groups: tuple[int, ...] = (C.GROUP_PROPS, C.GROUP_ROBOT_VISUAL),
    ) -> None:
        self.model = model
        self.width, self.height = width, height
        self.camera_id = int(model.camera(camera).id)
        self.ball_geom = int(model.geom(ball_geom).id)
        if model.geom_type[self.ball_geom] != mujoco.mjtGeom.mjGEOM_SPHERE:
            raise ValueError(f"ball geom {ball_geom!r} must be a sphere")
        self.ball_radius = float(model.geom_size[self.ball_geom, 0])
        self.exclude_body = int(model.body(exclude_body).id)
        fovy = np.radians(model.cam_fovy[self.camera_id])
        self.focal = 0.5 * height / np.tan(0.5 * fovy)
        """Focal length in pixels."""
        self.geomgroup = np.zeros(mujoco.mjNGROUP, dtype=np.uint8)
        self.geomgroup[list(occluder_groups)] = 1
        in_groups = np.isin(model.geom_group, occluder_groups)
        not_excluded = model.geom_bodyid != self.exclude_body
        visible_rgba = model.geom_rgba[:, 3] > 0  # mj_ray skips transparent geoms too
        candidates = in_groups & not_excluded & visible_rgba
        candidates[self.ball_geom] = False
        self._occluders = np.flatnonzero(candidates)
        self._occluder_radius = model.geom_rbound[self._occluders]
        # Pixel-centre image coordinates (x right, y up) over the focal length.
        self._col_x = (np.arange(width) + 0.5 - 0.5 * width) / self.focal
        self._row_y = (np.arange(height) + 0.5 - 0.5 * height) / self.focal  # bottom row first
        self._geomid = np.empty(width * height, dtype=np.int32)
        self._dist = np.empty(width * height)

    def _span(self, centre: float, depth: float, coords: FloatArray) -> tuple[int, int]:
        """Index range of the pixel centres inside the sphere's projection along one axis."""
        lateral = np.hypot(centre, depth)
        if lateral <= self.ball_radius:
            return 0, coords.size
        middle = np.arctan2(centre, depth)
        half = np.arcsin(self.ball_radius / lateral)
        low, high = middle - half, middle + half
        if low <= -0.5 * np.pi or high >= 0.5 * np.pi:
            return 0, coords.size
        lo, hi = np.searchsorted(coords, [np.tan(low), np.tan(high)])
        return int(lo), int(hi)

    def observe(self, data: mujoco.MjData, stride: int = 1, force_cast: bool = False) -> BallView:
        """Find the ball in the camera's current image.

        Args:
            data: Simulation state; ``mj_forward`` (or a step) must have run since the
                last change of ``qpos``.
            stride: Look at every ``stride``-th row and column only (``pixels`` is then
                scaled by ``stride**2``); 1 gives the exact count.
            force_cast: Cast every candidate ray through the scene even when the broad
                phase finds no possible occluder (for tests).

        Returns:
            The ball's pixel count and mean image offset.
        """
        cam_pos = data.cam_xpos[self.camera_id]
        cam_rot = data.cam_xmat[self.camera_id].reshape(3, 3)
        ball_pos = data.geom_xpos[self.ball_geom]
        to_ball = ball_pos - cam_pos
        local = cam_rot.T @ to_ball  # camera frame: x right, y up, looking along -z
        depth = -local[2]
        distance = float(np.linalg.norm(to_ball))
        if depth <= -self.ball_radius or distance <= self.ball_radius:
            return NOT_VISIBLE
        col_x = self._col_x[::stride]
        row_y = self._row_y[::stride]
        c0, c1 = self._span(local[0], depth, col_x)
        r0, r1 = self._span(local[1], depth, row_y)
        if c0 >= c1 or r0 >= r1:
            return NOT_VISIBLE
        xs, ys = np.meshgrid(col_x[c0:c1], row_y[r0:r1])
        dirs = np.stack([xs.ravel(), ys.ravel(), -np.ones(xs.size)], axis=1)
        dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
        # Rays that meet the ball's sphere (camera frame): |local x dir| <= radius ahead.
        along = dirs @ local
        miss_sq = distance**2 - along**2
        hits = (along > 0.0) & (miss_sq <= self.ball_radius**2)
        if not hits.any():
            return NOT_VISIBLE
        dirs, hx, hy = dirs[hits], xs.ravel()[hits], ys.ravel()[hits]
        if force_cast or self._may_be_occluded(data, cam_pos, to_ball, distance):
            world_dirs = dirs @ cam_rot.T
            n = world_dirs.shape[0]
            geomid, dist = self._geomid[:n], self._dist[:n]
            mujoco.mj_multiRay(
                self.model, data, cam_pos, world_dirs.ravel(), self.geomgroup, 1,
                self.exclude_body, geomid, dist, None, n, distance + self.ball_radius,
            )
            seen = geomid == self.ball_geom
            if not seen.any():
                return NOT_VISIBLE
            hx, hy = hx[seen], hy[seen]
        return BallView(int(hx.size) * stride * stride, float(hx.mean()), float(hy.mean()))

    def _may_be_occluded(
        self, data: mujoco.MjData, cam_pos: FloatArray, to_ball: FloatArray, distance: float
    ) -> bool:
        """Broad phase: could any occluder geom's bounding sphere cut the ball's view cone?"""
        if self._occluders.size == 0:
            return False
        to_geom = data.geom_xpos[self._occluders] - cam_pos
        geom_dist = np.linalg.norm(to_geom, axis=1)
        near_enough = geom_dist - self._occluder_radius < distance
        cos_angle = (to_geom @ to_ball) / np.maximum(geom_dist * distance, 1e-12)
        angle = np.arccos(np.clip(cos_angle, -1.0, 1.0))
        ball_half = np.arcsin(min(1.0, self.ball_radius / distance))
        geom_half = np.arcsin(np.clip(self._occluder_radius / np.maximum(geom_dist, 1e-12), 0, 1))
        overlaps = angle <= ball_half + geom_half
        return bool(np.any(near_enough & overlaps))


class HeadTracker:
    """Keeps the ball centred in the image, like the AIBO's colour tracker.

    From the ball's mean image offset, the pan and tilt targets move by ``gain`` times the
    angular error. When the ball is not seen the targets hold, so the pan angle keeps
    saying where the ball was last seen.

    Args:
        gain: Fraction of the measured angular error corrected per update (0, 1].
    """

    def __init__(self, gain: float = 1.0) -> None:
        if not 0.0 < gain <= 1.0:
            raise ValueError(f"tracker gain must be in (0, 1], got {gain!r}")
        self.gain = gain

    def targets(self, view: BallView, pan: float, tilt: float) -> tuple[float, float]:
        """New (pan, tilt) targets given the view and the current joint angles."""
        # Image x points right, pan is positive to the left; image y up, tilt positive down.
        return (
            pan - self.gain * float(np.arctan(view.offset_x)),
            tilt - self.gain * float(np.arctan(view.offset_y)),
        )
