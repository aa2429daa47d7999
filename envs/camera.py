"""The robot's camera as a ball detector, and the head's ball tracker, without OpenGL.

The image size is the camera's ``resolution`` in the model (88 x 60 for the ERS-210).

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

import bisect
import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from aibo_common.validation import check_float
from envs import constants as C

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class BallView:
    """What one camera frame says about the ball.

    Attributes:
        pixels: Number of pixels in which the ball is the first thing hit (0 up to the
            image's pixel count, 5280 for the shipped 88 x 60 camera).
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

    The image size is the camera's ``resolution`` in the model (``model.cam_resolution``),
    as the field's size is the floor's: the MJCF is the single source of truth.

    Args:
        model: Compiled scene.
        camera: Name of the camera (its ``fovy`` sets the focal length, its
            ``resolution`` the image size).
        ball_geom: Name of the ball's sphere geom.
        exclude_body: Body whose geoms are never hit (the head the camera sits in).
        occluder_groups: Geom groups that can hide the ball.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        camera: str = C.HEAD_CAMERA,
        ball_geom: str = C.BALL_GEOM,
        exclude_body: str = C.HEAD_BODY,
        occluder_groups: tuple[int, ...] = (C.GROUP_PROPS, C.GROUP_ROBOT_VISUAL),
    ) -> None:
        self.model = model
        self.camera_id = int(model.camera(camera).id)
        width, height = (int(n) for n in model.cam_resolution[self.camera_id])
        self.width, self.height = width, height
        """Image size in pixels, from the model."""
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
        # Pixel-centre image coordinates (x right, y up) over the focal length, both
        # ascending (rows bottom first) so a projected interval is found by bisection.
        self._col_x = (np.arange(width) + 0.5 - 0.5 * width) / self.focal
        self._row_y = (np.arange(height) + 0.5 - 0.5 * height) / self.focal
        self._col_list, self._row_list = self._col_x.tolist(), self._row_y.tolist()
        xs, ys = np.meshgrid(self._col_x, self._row_y)
        dirs = np.stack([xs, ys, -np.ones_like(xs)], axis=-1)
        self._dirs = dirs / np.linalg.norm(dirs, axis=-1, keepdims=True)
        """``(height, width, 3)`` unit ray directions in the camera frame."""
        self._xs, self._ys = xs, ys
        self._geomid = np.empty(width * height, dtype=np.int32)
        self._dist = np.empty(width * height)

    @property
    def pixels(self) -> int:
        """Pixels of the image: the largest possible ball size."""
        return self.width * self.height

    def _span(self, centre: float, depth: float, coords: list[float]) -> tuple[int, int]:
        """Index range of the pixel centres inside the sphere's projection along one axis.

        The planes through the camera that touch the sphere bound its image exactly.
        """
        lateral = math.hypot(centre, depth)
        if lateral <= self.ball_radius:
            return 0, len(coords)
        middle = math.atan2(centre, depth)
        half = math.asin(self.ball_radius / lateral)
        low, high = middle - half, middle + half
        if low <= -0.5 * math.pi or high >= 0.5 * math.pi:
            return 0, len(coords)
        return (
            bisect.bisect_left(coords, math.tan(low)),
            bisect.bisect_right(coords, math.tan(high)),
        )

    def _ball_in_camera(self, data: mujoco.MjData) -> tuple[FloatArray, float]:
        """Camera-to-ball vector in the camera frame, and its length."""
        cam_rot = data.cam_xmat[self.camera_id].reshape(3, 3)
        to_ball = data.geom_xpos[self.ball_geom] - data.cam_xpos[self.camera_id]
        local = to_ball @ cam_rot
        return local, math.sqrt(to_ball @ to_ball)

    def locate(self, data: mujoco.MjData) -> tuple[float, float] | None:
        """Image offsets of the ball's centre by projection alone (no rays, no occlusion).

        Returns:
            ``(offset_x, offset_y)`` as in ``BallView``, or None if the centre is behind
            the camera or outside the image.
        """
        local, _ = self._ball_in_camera(data)
        depth = -float(local[2])
        if depth <= 0.0:
            return None
        x, y = float(local[0]) / depth, float(local[1]) / depth
        half_w, half_h = 0.5 * self.width / self.focal, 0.5 * self.height / self.focal
        if abs(x) > half_w or abs(y) > half_h:
            return None
        return x, y

    def observe(
        self,
        data: mujoco.MjData,
        force_cast: bool = False,
        mask: NDArray[np.uint8] | None = None,
    ) -> BallView:
        """Count the ball's pixels in the camera's current image.

        Args:
            data: Simulation state; positions (``mj_kinematics``, ``mj_camlight``) must be
                up to date.
            force_cast: Cast every candidate ray through the scene even when the broad
                phase finds no possible occluder (for tests).
            mask: Optional ``(height, width)`` uint8 array, filled in place with the ball
                mask of this frame: 255 where the ball is the first thing hit, else 0, in
                image order (row 0 at the top, column 0 at the left). The same rays make
                the count, so ``mask.sum() // 255 == pixels``.

        Returns:
            The ball's pixel count and mean image offset.
        """
        if mask is not None:
            if mask.shape != (self.height, self.width) or mask.dtype != np.uint8:
                raise ValueError(
                    f"mask must be a uint8 array of shape {(self.height, self.width)}, "
                    f"got {mask.dtype} {mask.shape}"
                )
            mask.fill(0)
        local, distance = self._ball_in_camera(data)
        depth = -float(local[2])
        if depth <= -self.ball_radius or distance <= self.ball_radius:
            return NOT_VISIBLE
        c0, c1 = self._span(float(local[0]), depth, self._col_list)
        r0, r1 = self._span(float(local[1]), depth, self._row_list)
        if c0 >= c1 or r0 >= r1:
            return NOT_VISIBLE
        dirs = self._dirs[r0:r1, c0:c1].reshape(-1, 3)
        # Rays that meet the ball's sphere: closest approach within the radius, ahead.
        along = dirs @ local
        hits = (along > 0.0) & (along * along >= distance * distance - self.ball_radius**2)
        if not hits.any():
            return NOT_VISIBLE
        xs = self._xs[r0:r1, c0:c1].reshape(-1)[hits]
        ys = self._ys[r0:r1, c0:c1].reshape(-1)[hits]
        dirs = dirs[hits]
        if force_cast:
            suspect = np.ones(dirs.shape[0], dtype=bool)
        else:
            suspect = self._suspect_rays(data, dirs, local, distance)
        if suspect.any():
            cam_rot = data.cam_xmat[self.camera_id].reshape(3, 3)
            cast = dirs[suspect] @ cam_rot.T
            n = cast.shape[0]
            geomid, dist = self._geomid[:n], self._dist[:n]
            mujoco.mj_multiRay(
                self.model, data, data.cam_xpos[self.camera_id], cast.ravel(),
                self.geomgroup, 1, self.exclude_body, geomid, dist, None, n,
                distance + self.ball_radius,
            )  # fmt: skip
            seen = np.ones(dirs.shape[0], dtype=bool)
            seen[suspect] = geomid == self.ball_geom
            if not seen.any():
                return NOT_VISIBLE
            xs, ys = xs[seen], ys[seen]
            if mask is not None:
                hits[hits] = seen
        if mask is not None:
            # Rays run bottom row first (y up); the image has its top row first.
            mask[::-1][r0:r1, c0:c1] = np.where(hits.reshape(r1 - r0, c1 - c0), 255, 0)
        return BallView(int(xs.size), float(xs.mean()), float(ys.mean()))

    def _suspect_rays(
        self, data: mujoco.MjData, dirs: FloatArray, local_ball: FloatArray, distance: float
    ) -> NDArray[np.bool_]:
        """Broad phase: which ball rays (camera frame) pass an occluder's bounding sphere.

        An occluder can only hide the ball if its bounding sphere is nearer than the ball
        and overlaps the ball's viewing cone; only the rays inside such a sphere's cone
        can then be blocked. Every other ray's first hit is the ball.
        """
        none = np.zeros(dirs.shape[0], dtype=bool)
        if self._occluders.size == 0:
            return none
        cam_rot = data.cam_xmat[self.camera_id].reshape(3, 3)
        to_geom = (data.geom_xpos[self._occluders] - data.cam_xpos[self.camera_id]) @ cam_rot
        geom_dist = np.sqrt(np.einsum("ij,ij->i", to_geom, to_geom))
        near_enough = geom_dist - self._occluder_radius < distance
        if not near_enough.any():
            return none
        if np.any(geom_dist <= self._occluder_radius):  # camera inside a bounding sphere
            return ~none
        cos_angle = (to_geom @ local_ball) / (geom_dist * distance)
        angle = np.arccos(np.clip(cos_angle, -1.0, 1.0))
        ball_half = math.asin(min(1.0, self.ball_radius / distance))
        geom_half = np.arcsin(self._occluder_radius / geom_dist)
        candidate = near_enough & (angle <= ball_half + geom_half)
        if not candidate.any():
            return none
        unit = to_geom[candidate] / geom_dist[candidate, None]
        return np.any(dirs @ unit.T >= np.cos(geom_half[candidate]), axis=1)


class HeadTracker:
    """Keeps the ball centred in the image, like the AIBO's colour tracker.

    From the ball's mean image offset, the pan and tilt targets move by ``gain`` times the
    angular error. When the ball is not seen the targets hold, so the pan angle keeps
    saying where the ball was last seen.

    Args:
        gain: Fraction of the measured angular error corrected per update (0, 1].
    """

    def __init__(self, gain: float = 1.0) -> None:
        self.gain = check_float("gain", gain, 0.0, 1.0, low_open=True)

    def targets(
        self, offset_x: float, offset_y: float, pan: float, tilt: float
    ) -> tuple[float, float]:
        """New (pan, tilt) targets from the ball's image offset and the current angles."""
        # Image x points right, pan is positive to the left; image y up, tilt positive down.
        return pan - self.gain * math.atan(offset_x), tilt - self.gain * math.atan(offset_y)
