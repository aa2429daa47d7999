r"""The kinematic twin's batched model: gait, head, camera, walls, obstacles and ball.

Every function works on ``(n,)`` NumPy arrays (one entry per env of a batch), so a batch
of 4096 envs costs about what one does in Python overhead. What each part models, and
what it is fitted to (``python -m envs.kinematic.calibrate``):

- **Gait.** A command moves the torso by a displacement
  :math:`(\Delta x, \Delta y, \Delta\psi)` in its own start frame, drawn from a
  Gaussian :math:`\mathcal N(\mu_{pc}, \Sigma_{pc})` per command ``c`` and previous
  command ``p`` (the gait table's samples; the first command of an episode uses the
  command's overall :math:`\mathcal N(\mu_c, \Sigma_c)`).
  With randomised dynamics each episode adds a bias
  :math:`b_c \sim \mathcal N(0, \Sigma^{\text{between}}_c)` to every command ``c``.
  Within a command the torso follows the same cosine-eased progress as the gait
  planner, :math:`p(t) = \tfrac12 - \tfrac12\cos(\pi t / T)`.
- **Head.** Each head joint is a second-order servo,
  :math:`\ddot q = \omega^2 (q^* + s - q) - 2\zeta\omega \dot q - \kappa \ddot\psi`,
  where :math:`q^*` is the tracker's target, :math:`s` a steady sag (tilt only: gravity)
  and :math:`\kappa\ddot\psi` the body's yaw acceleration dragging the pan joint. It is
  integrated exactly between the tracker's updates (linear, so precomputed matrices).
  At an update, as in the MuJoCo env, the target becomes
  :math:`q - g \arctan(\text{offset})` if the ball's centre projects into the image and
  the ball was seen at the last full look; otherwise the targets hold.
- **Camera.** The ball (radius :math:`r`, distance :math:`L`, angle :math:`\gamma` off
  the optical axis) projects to an ellipse with semi-axes
  :math:`a = f\sin\alpha\cos\alpha/(\cos^2\gamma - \sin^2\alpha)` and
  :math:`b = f\sin\alpha/\sqrt{\cos^2\gamma - \sin^2\alpha}`,
  :math:`\sin\alpha = r / L`; the twin uses the disc of the same area,
  :math:`R = \sqrt{ab}`, at the ellipse's centre, clips it exactly by the image border
  (closed-form disc-rectangle area) and subtracts the rectangles the obstacles cover
  (their silhouettes below their top rim). The pixel count is
  :math:`d = \operatorname{round}(k_1 A + k_0 \sqrt{A})`, with the correction factors
  fitted to the ray-cast camera.
- **Walls and obstacles.** A torso footprint corner beyond the field's edge is a fall
  (in MuJoCo the robot topples over the wall). An obstacle stops the robot at a fitted
  contact distance (in MuJoCo it slides around it), and a command that ends in contact
  is a fall with a fitted probability (in MuJoCo a third of the contacts topple it).
- **Ball.** Walked into (inside the fitted contact box in front of the torso), the ball
  is kicked ahead at a fitted speed that decays per command; walls stop it.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from envs.spec import CAMERA_HEIGHT, CAMERA_WIDTH, N_COMMANDS, PAN_LIMIT

FloatArray = NDArray[np.floating[Any]]
"""A float array (float32 in the batch, float64 in the fits)."""
BoolArray = NDArray[np.bool_]

CALIBRATION_FILE = "calibration_v1.json"
"""The calibration data shipped in this package (written by ``envs.kinematic.calibrate``)."""
CALIBRATION_VERSION = 1
"""Format version of the calibration file this code reads."""
TICKS_PER_COMMAND = 50
"""Control ticks (10 ms) per command: one 0.5 s gait cycle, as in the MuJoCo env."""
SETTLE_TICKS = 10
"""Ticks the robot stands (head tracking every second tick) at reset."""
CONTROL_PERIOD = 0.01
"""Seconds per control tick."""


@dataclass(frozen=True)
class Geometry:
    """Lengths read from the MuJoCo model (m, rad) that the twin's kinematics use."""

    field_half_size: float
    """Half the side of the square field: the walls' inner faces."""
    ball_radius: float
    """Radius of the ball."""
    obstacle_radius: float
    """Radius of an obstacle cylinder."""
    obstacle_height: float
    """Height of an obstacle cylinder's top."""
    torso_height: float
    """Height of the torso centre when standing (measured after the reset settle)."""
    neck_offset: tuple[float, float, float]
    """Pan axis position in the torso frame."""
    head_offset: float
    """Height of the tilt axis above the pan axis's origin."""
    camera_offset: tuple[float, float]
    """Camera position in the head frame: along the head's x axis, and up."""
    focal: float
    """Focal length in pixels."""
    tilt_range: tuple[float, float]
    """The tilt joint's range."""
    home_tilt: float
    """Tilt target of the home keyframe."""
    footprint: tuple[float, float]
    """Torso half-length and half-width (feet included) that must stay inside the walls."""


@dataclass(frozen=True)
class Servo:
    """One head joint's fitted servo response (see the module docstring)."""

    omega: float
    """Natural frequency (rad/s)."""
    zeta: float
    """Damping ratio."""
    yaw_coupling: float
    """:math:`\\kappa`: share of the body's yaw acceleration that drags the joint."""
    sag: float
    """Steady offset from the target (rad)."""


@dataclass(frozen=True)
class Calibration:
    """Everything the twin is fitted to, as loaded from a calibration file.

    Attributes:
        geometry: Lengths from the MuJoCo model.
        gait_mean: ``(5, 3)`` mean displacement per command (forward m, lateral m, yaw rad).
        gait_cov: ``(5, 3, 3)`` its covariance (nominal dynamics).
        random_gait_mean: ``(5, 3)`` the same with randomised dynamics.
        random_within_cov: ``(5, 3, 3)`` covariance within an episode (randomised).
        random_between_cov: ``(5, 3, 3)`` covariance of the per-episode mean (randomised).
        pair_mean: ``(5, 5, 3)`` mean displacement of command ``c`` after command ``p``,
            ``[p, c]`` (nominal dynamics): most of a command's spread is how it follows
            the previous one (ten left turns in a row vary by under 1 mm).
        pair_cov: ``(5, 5, 3, 3)`` its covariance.
        random_pair_mean: ``(5, 5, 3)`` the same with randomised dynamics (episode bias
            removed).
        random_pair_cov: ``(5, 5, 3, 3)`` its covariance.
        pan: Pan servo.
        tilt: Tilt servo.
        pixel_scale: :math:`k_1` of the pixel count.
        pixel_offset: :math:`k_0` of the pixel count.
        obstacle_contact: Closest torso-centre to obstacle-centre distance (m).
        obstacle_fall_probability: Chance that a command ending in contact with an
            obstacle ends in a fall.
        ball_contact: ``(front, half_width)`` of the box in front of the torso centre in
            which the ball is kicked (m, ball centre).
        kick_distance: Where a kicked ball lands ahead of the torso centre (m).
        kick_speed: Ball speed after a kick (m per command).
        kick_decay: Factor of the ball's speed per command.
        meta: Provenance and fit quality (free-form).
    """

    geometry: Geometry
    gait_mean: FloatArray
    gait_cov: FloatArray
    random_gait_mean: FloatArray
    random_within_cov: FloatArray
    random_between_cov: FloatArray
    pair_mean: FloatArray
    pair_cov: FloatArray
    random_pair_mean: FloatArray
    random_pair_cov: FloatArray
    pan: Servo
    tilt: Servo
    pixel_scale: float
    pixel_offset: float
    obstacle_contact: float
    obstacle_fall_probability: float
    ball_contact: tuple[float, float]
    kick_distance: float
    kick_speed: float
    kick_decay: float
    meta: dict[str, Any]

    def to_json(self) -> dict[str, Any]:
        """The calibration as a JSON-ready dict (inverse of :func:`calibration_from_json`)."""
        out: dict[str, Any] = {"version": CALIBRATION_VERSION}
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            if isinstance(value, np.ndarray):
                value = value.tolist()
            elif isinstance(value, (Geometry, Servo)):
                value = {k: getattr(value, k) for k in value.__dataclass_fields__}
            out[name] = value
        return out


def calibration_from_json(data: dict[str, Any]) -> Calibration:
    """Build a :class:`Calibration` from the dict a calibration file holds.

    Raises:
        ValueError: If the file's format version is not :data:`CALIBRATION_VERSION`.
    """
    if data.get("version") != CALIBRATION_VERSION:
        raise ValueError(
            f"calibration format version must be {CALIBRATION_VERSION}, got {data.get('version')!r}"
        )
    geometry = dict(data["geometry"])
    for key in ("neck_offset", "camera_offset", "tilt_range", "footprint"):
        geometry[key] = tuple(geometry[key])
    arrays = {
        k: np.array(data[k], dtype=float)
        for k in ("gait_mean", "gait_cov", "random_gait_mean", "random_within_cov")
        + ("random_between_cov", "pair_mean", "pair_cov", "random_pair_mean", "random_pair_cov")
    }
    return Calibration(
        geometry=Geometry(**geometry),
        pan=Servo(**data["pan"]),
        tilt=Servo(**data["tilt"]),
        pixel_scale=float(data["pixel_scale"]),
        pixel_offset=float(data["pixel_offset"]),
        obstacle_contact=float(data["obstacle_contact"]),
        obstacle_fall_probability=float(data["obstacle_fall_probability"]),
        ball_contact=(float(data["ball_contact"][0]), float(data["ball_contact"][1])),
        kick_distance=float(data["kick_distance"]),
        kick_speed=float(data["kick_speed"]),
        kick_decay=float(data["kick_decay"]),
        meta=dict(data.get("meta", {})),
        **arrays,
    )


def load_calibration(path: str | Path | None = None) -> Calibration:
    """Load a calibration file (default: the one shipped in this package)."""
    if path is None:
        text = resources.files("envs.kinematic").joinpath(CALIBRATION_FILE).read_text()
    else:
        text = Path(path).read_text()
    return calibration_from_json(json.loads(text))


# -- camera -------------------------------------------------------------------------------
@dataclass
class CameraPose:
    """Batched camera poses: position and the forward, right and up unit axes (world)."""

    pos: tuple[FloatArray, FloatArray, FloatArray]
    forward: tuple[FloatArray, FloatArray, FloatArray]
    right: tuple[FloatArray, FloatArray, FloatArray]
    up: tuple[FloatArray, FloatArray, FloatArray]

    def to_camera(
        self, px: FloatArray, py: FloatArray, pz: FloatArray | float
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """World points (one per env) in camera coordinates: (right, up, depth)."""
        dx, dy, dz = px - self.pos[0], py - self.pos[1], pz - self.pos[2]
        f, r, u = self.forward, self.right, self.up
        depth = dx * f[0] + dy * f[1] + dz * f[2]
        right = dx * r[0] + dy * r[1]  # the right axis is horizontal
        up = dx * u[0] + dy * u[1] + dz * u[2]
        return right, up, depth


def cos_sin(angle: FloatArray | float) -> tuple[FloatArray, FloatArray]:
    """Cosine and sine, evaluated in single precision.

    NumPy's double-precision trigonometry is 5-7x slower than its single-precision one
    (no SIMD); 1e-7 relative error is far below the model's own (angles are kept wrapped
    to [-pi, pi], so the argument loses nothing either). Returns float32.
    """
    single = np.asarray(angle, dtype=np.float32)
    return np.cos(single), np.sin(single)


def camera_pose(
    geometry: Geometry, x: FloatArray, y: FloatArray, yaw: FloatArray, pan: FloatArray,
    tilt: FloatArray, yaw_cos_sin: tuple[FloatArray, FloatArray] | None = None,
) -> CameraPose:  # fmt: skip
    """Head camera poses of a standing, level torso at ``(x, y, yaw)`` with head angles.

    ``yaw_cos_sin`` may pass ``cos_sin(yaw)`` when it is already known.
    """
    cos_yaw, sin_yaw = cos_sin(yaw) if yaw_cos_sin is None else yaw_cos_sin
    nx, _, nz = geometry.neck_offset
    cos_h, sin_h = cos_sin(yaw + pan)
    cos_t, sin_t = cos_sin(tilt)
    along, above = geometry.camera_offset
    reach = along * cos_t + above * sin_t  # camera ahead of the pan axis, horizontally
    pos = (
        x + nx * cos_yaw + reach * cos_h,
        y + nx * sin_yaw + reach * sin_h,
        geometry.torso_height + nz + geometry.head_offset - along * sin_t + above * cos_t,
    )
    forward = (cos_t * cos_h, cos_t * sin_h, -sin_t)
    right = (sin_h, -cos_h, np.zeros(0))  # horizontal: to_camera ignores the z part
    up = (sin_t * cos_h, sin_t * sin_h, cos_t)
    return CameraPose(pos, forward, right, up)


def _corner_areas(a: FloatArray, b: FloatArray, radius: FloatArray) -> FloatArray:
    r"""Area of the disc of ``radius`` at the origin inside :math:`\{u \ge a, v \ge b\}`.

    Reduced by reflection to :math:`a, b \ge 0`, where the area is
    :math:`S(u_1) - S(a) - b(u_1 - a)` with :math:`u_1 = \sqrt{R^2 - b^2}` and
    :math:`S(u) = \tfrac12(u\sqrt{R^2-u^2} + R^2\arcsin(u/R))` (0 if
    :math:`a^2 + b^2 \ge R^2`). Broadcasts over all arguments.
    """
    r2 = radius * radius
    big_a, big_b = np.minimum(np.abs(a), radius), np.minimum(np.abs(b), radius)

    def prim(u: FloatArray) -> FloatArray:
        ratio = np.clip(u / np.maximum(radius, 1e-12), -1.0, 1.0)
        return 0.5 * (u * np.sqrt(np.maximum(r2 - u * u, 0.0)) + r2 * np.arcsin(ratio))

    u1 = np.sqrt(np.maximum(r2 - big_b * big_b, 0.0))
    inside = big_a * big_a + big_b * big_b < r2
    corner = np.where(inside, prim(u1) - prim(big_a) - big_b * (u1 - big_a), 0.0)
    quarter = 0.25 * math.pi * r2
    half_a, half_b = 2.0 * (quarter - prim(big_a)), 2.0 * (quarter - prim(big_b))
    neg_a, neg_b = a < 0.0, b < 0.0
    sign = np.where(neg_a == neg_b, 1.0, -1.0)
    return (
        sign * corner
        + np.where(neg_a & ~neg_b, half_b, 0.0)
        + np.where(~neg_a & neg_b, half_a, 0.0)
        + np.where(neg_a & neg_b, 4.0 * quarter - half_a - half_b, 0.0)
    )


def disc_rectangle_area(
    cx: FloatArray,
    cy: FloatArray,
    radius: FloatArray,
    x0: FloatArray | float,
    x1: FloatArray | float,
    y0: FloatArray | float,
    y1: FloatArray | float,
) -> FloatArray:
    r"""Exact area of a disc inside an axis-aligned rectangle (0 for an empty rectangle).

    By inclusion-exclusion over the four corner regions,
    :math:`A = C(x_0, y_0) - C(x_1, y_0) - C(x_0, y_1) + C(x_1, y_1)`, where
    :math:`C(a, b)` is the disc's area in :math:`\{u \ge a, v \ge b\}`. Broadcasts.
    """
    x1, y1 = np.maximum(x1, x0), np.maximum(y1, y0)
    xs = np.stack(np.broadcast_arrays(x0 - cx, x1 - cx), axis=-1)[..., :, None]
    ys = np.stack(np.broadcast_arrays(y0 - cy, y1 - cy), axis=-1)[..., None, :]
    areas = _corner_areas(xs, ys, np.asarray(radius)[..., None, None])
    signs = np.array([[1.0, -1.0], [-1.0, 1.0]])
    return np.maximum((areas * signs).sum(axis=(-2, -1)), 0.0)


HALF_WIDTH_PX = 0.5 * CAMERA_WIDTH
HALF_HEIGHT_PX = 0.5 * CAMERA_HEIGHT


def ball_disc(
    geometry: Geometry, right: FloatArray, up: FloatArray, depth: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, BoolArray]:
    """The ball's equal-area disc in the image (centre x right, y up, radius; in px).

    Returns:
        ``(cx, cy, radius, valid)``; ``valid`` is False where the ball is behind the
        camera or so far off-axis that its image is not an ellipse.
    """
    f, r = geometry.focal, geometry.ball_radius
    dist_sq = right * right + up * up + depth * depth
    sin2_a = r * r / np.maximum(dist_sq, r * r)
    cos2_g = depth * np.abs(depth) / np.maximum(dist_sq, 1e-12)
    denom = cos2_g - sin2_a
    valid = (depth > 0.0) & (denom > 0.05)
    denom = np.where(valid, denom, 1.0)
    sin_a = np.sqrt(sin2_a)
    semi_major = f * sin_a * np.sqrt(1.0 - sin2_a) / denom
    semi_minor = f * sin_a / np.sqrt(denom)
    radius = np.sqrt(semi_major * semi_minor)
    scale = f * cos2_g / denom / np.where(valid, depth, 1.0)
    return right * scale, up * scale, np.where(valid, radius, 0.0), valid


def image_area(cx: FloatArray, cy: FloatArray, radius: FloatArray) -> FloatArray:
    """Area of the discs inside the image; the exact clipping only for discs on the border."""
    inside = (np.abs(cx) + radius <= HALF_WIDTH_PX) & (np.abs(cy) + radius <= HALF_HEIGHT_PX)
    outside = (np.abs(cx) - radius >= HALF_WIDTH_PX) | (np.abs(cy) - radius >= HALF_HEIGHT_PX)
    area = np.where(inside, math.pi * radius * radius, 0.0)
    border = np.flatnonzero(~inside & ~outside & (radius > 0.0))
    if border.size:
        area[border] = disc_rectangle_area(cx[border], cy[border], radius[border],
                                           -HALF_WIDTH_PX, HALF_WIDTH_PX, -HALF_HEIGHT_PX, HALF_HEIGHT_PX)  # fmt: skip
    return area


def ball_pixels(
    calibration: Calibration, camera: CameraPose, ball_x: FloatArray, ball_y: FloatArray,
    obstacles: FloatArray | None,
) -> tuple[NDArray[np.int64], FloatArray, FloatArray]:  # fmt: skip
    """Ball pixels and its image offsets (over the focal length) for a batch of cameras.

    Args:
        calibration: The fitted twin.
        camera: Camera poses (n).
        ball_x: Ball x (n).
        ball_y: Ball y (n).
        obstacles: ``(n, k, 2)`` obstacle centres, or None.

    Returns:
        ``(pixels, offset_x, offset_y)``; offsets of the disc's centre, 0 when not seen.
    """
    geometry = calibration.geometry
    right, up, depth = camera.to_camera(ball_x, ball_y, geometry.ball_radius)
    cx, cy, radius, valid = ball_disc(geometry, right, up, depth)
    areas = [image_area(cx, cy, radius)]
    if obstacles is not None and obstacles.shape[1]:
        ball_range = np.sqrt(right * right + up * up + depth * depth)
        for index in range(obstacles.shape[1]):
            areas.append(
                -_occluded_area(geometry, camera, obstacles[:, index], ball_range, cx, cy, radius)
            )
    area = np.maximum(np.sum(areas, axis=0), 0.0)
    count = calibration.pixel_scale * area + calibration.pixel_offset * np.sqrt(area)
    pixels = np.where(valid & (area > 0.0), np.rint(count), 0.0).astype(np.int64)
    seen = pixels > 0
    f = geometry.focal
    return pixels, np.where(seen, cx / f, 0.0), np.where(seen, cy / f, 0.0)


def _occluded_area(
    geometry: Geometry, camera: CameraPose, centre: FloatArray, ball_range: FloatArray,
    cx: FloatArray, cy: FloatArray, radius: FloatArray,
) -> FloatArray:  # fmt: skip
    """Area of the ball's disc hidden by one obstacle (its silhouette below the top rim)."""
    ox, oy = centre[:, 0], centre[:, 1]
    hx, hy = ox - camera.pos[0], oy - camera.pos[1]
    dist = np.maximum(np.hypot(hx, hy), 1e-9)
    ux, uy = hx / dist, hy / dist
    rad = geometry.obstacle_radius
    f = geometry.focal
    cols = []
    for side in (-1.0, 1.0):  # silhouette edges at the ball's height
        r_, _, d_ = camera.to_camera(
            ox - side * rad * uy, oy + side * rad * ux, geometry.ball_radius
        )
        cols.append(f * r_ / np.maximum(d_, 1e-9))
    tops = []
    for towards in (-1.0, 1.0):  # near and far points of the top rim
        _, u_, d_ = camera.to_camera(ox + towards * rad * ux, oy + towards * rad * uy,
                                     geometry.obstacle_height)  # fmt: skip
        tops.append(np.where(d_ > 0.0, f * u_ / np.maximum(d_, 1e-9), -np.inf))
    in_front = (dist - rad < ball_range) & (dist > rad)
    x0 = np.maximum(np.minimum(cols[0], cols[1]), -HALF_WIDTH_PX)
    x1 = np.minimum(np.maximum(cols[0], cols[1]), HALF_WIDTH_PX)
    y1 = np.minimum(np.maximum(tops[0], tops[1]), HALF_HEIGHT_PX)
    x1 = np.where(in_front, x1, x0)
    return disc_rectangle_area(cx, cy, radius, x0, x1, -HALF_HEIGHT_PX, y1)


def locate(camera: CameraPose, geometry: Geometry, ball_x: FloatArray, ball_y: FloatArray) -> tuple[
    FloatArray, FloatArray, BoolArray
]:  # fmt: skip
    """Image offsets of the ball's centre by projection (as ``BallCamera.locate``)."""
    right, up, depth = camera.to_camera(ball_x, ball_y, geometry.ball_radius)
    safe = np.where(depth > 0.0, depth, 1.0)
    ox, oy = right / safe, up / safe
    inside = (
        (depth > 0.0)
        & (np.abs(ox) <= HALF_WIDTH_PX / geometry.focal)
        & (np.abs(oy) <= HALF_HEIGHT_PX / geometry.focal)
    )
    return ox, oy, inside


# -- head servo ---------------------------------------------------------------------------
def eased(u: FloatArray | float) -> FloatArray:
    """The gait's cosine progress over a command, for times ``u`` in [0, 1]."""
    return 0.5 - 0.5 * np.cos(np.pi * np.clip(np.asarray(u, dtype=float), 0.0, 1.0))


@dataclass(frozen=True)
class SegmentResponse:
    """Exact response of a servo over one interval between tracker updates.

    ``state_end = A @ state + B * (target + sag) + G * yaw_change`` for the state
    ``(angle, rate)``; ``G`` is the drag of the command's eased yaw over this interval.
    """

    a: FloatArray
    b: FloatArray
    g: FloatArray


def segment_responses(
    servo: Servo, boundaries: list[int], total_ticks: int, substeps: int = 40
) -> list[SegmentResponse]:
    """Precompute the servo's response over each interval ``[t_i, t_{i+1}]`` (ticks).

    Integrated with a fine semi-implicit Euler scheme (``substeps`` per tick); the yaw
    drag is that of ``eased(t / total_ticks)`` per unit yaw change.
    """
    w2, c = servo.omega**2, 2.0 * servo.zeta * servo.omega
    dt = CONTROL_PERIOD / substeps
    period = total_ticks * CONTROL_PERIOD

    def run(state: FloatArray, target: float, yaw: float, t0: int, t1: int) -> FloatArray:
        q, v = float(state[0]), float(state[1])
        for step in range((t1 - t0) * substeps):
            t = t0 * CONTROL_PERIOD + (step + 0.5) * dt
            yaw_acc = yaw * 0.5 * (math.pi / period) ** 2 * math.cos(math.pi * t / period)
            v += dt * (w2 * (target - q) - c * v - servo.yaw_coupling * yaw_acc)
            q += dt * v
        return np.array([q, v])

    out = []
    for t0, t1 in zip(boundaries[:-1], boundaries[1:]):
        zero = np.zeros(2)
        a = np.stack([run(np.array([1.0, 0.0]), 0.0, 0.0, t0, t1),
                      run(np.array([0.0, 1.0]), 0.0, 0.0, t0, t1)], axis=1)  # fmt: skip
        b, g = run(zero, 1.0, 0.0, t0, t1), run(zero, 0.0, 1.0, t0, t1)
        out.append(
            SegmentResponse(a.astype(np.float32), b.astype(np.float32), g.astype(np.float32))
        )
    return out


def update_ticks(head_updates: int, ticks: int = TICKS_PER_COMMAND) -> list[int]:
    """Tick boundaries of the head's updates within a command, as the MuJoCo env places them.

    The env re-aims after ticks ``round(linspace(0, ticks, h + 1)[1:-1]) - 1`` (0-based),
    i.e. at times ``round(...)`` ticks, and looks once more at the command's end.
    """
    marks = np.linspace(0, ticks, head_updates + 1)[1:-1]
    times = sorted({int(round(t)) for t in marks if 0 < int(round(t)) < ticks})
    return [0, *times, ticks]


def clip_pan(pan: FloatArray) -> FloatArray:
    """Pan targets within the joint's range."""
    return np.minimum(np.maximum(pan, -PAN_LIMIT), PAN_LIMIT)  # cheaper than np.clip


def body_frame(
    x: FloatArray, y: FloatArray, yaw: FloatArray, px: FloatArray, py: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """World points in the torso's planar frame."""
    dx, dy = px - x, py - y
    c, s = np.cos(yaw), np.sin(yaw)
    return c * dx + s * dy, -s * dx + c * dy


__all__ = [
    "CALIBRATION_FILE",
    "CALIBRATION_VERSION",
    "N_COMMANDS",
    "Calibration",
    "CameraPose",
    "Geometry",
    "Servo",
    "ball_disc",
    "ball_pixels",
    "body_frame",
    "calibration_from_json",
    "camera_pose",
    "disc_rectangle_area",
    "load_calibration",
    "locate",
    "segment_responses",
    "update_ticks",
]
