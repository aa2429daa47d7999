r"""The kinematic twin's model: gait, head, camera, walls, obstacles and ball.

This module holds the fitted data (:class:`Calibration`), its precomputed forms (the
head servos' responses) and vectorised faces of the camera model (``camera_pose``,
``ball_pixels``, ``disc_rectangle_area``) over ``(n,)`` arrays; the model itself, one
env at a time, is compiled scalar code in :mod:`envs.kinematic.kernel`, which both the
batch's step and these functions run. What each part models, and what it is fitted to
(``python -m envs.kinematic.calibrate``):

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
from dataclasses import dataclass, fields
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from aibo_common import spec
from assets import model_digest
from envs.constants import CONTROL_PERIOD, TICKS_PER_COMMAND
from envs.kinematic import kernel as K

FloatArray = NDArray[np.floating[Any]]
"""A float array (float32 in the batch, float64 in the fits)."""
BoolArray = NDArray[np.bool_]

CALIBRATION_FILE = "calibration_v2.json"
"""The calibration data shipped in this package (written by ``envs.kinematic.calibrate``)."""
CALIBRATION_VERSION = 2
"""Format version of the calibration file this code reads (2: with ``measured_on``)."""
RECALIBRATE = "python -m envs.kinematic.calibrate"
"""The command that re-measures the twin (and writes the shipped calibration file)."""


class CalibrationError(ValueError):
    """A calibration that cannot be used: malformed, or measured on another env."""


@dataclass(frozen=True)
class MeasuredOn:
    """What a calibration was measured on; the twin refuses it when the code differs.

    Attributes:
        command_names: The commands, in action order (``aibo_common.spec.COMMAND_NAMES``).
        camera_resolution: The head camera's ``(width, height)`` in pixels.
        model_digest: :func:`assets.model_digest` of the MuJoCo scene it was fitted to.
    """

    command_names: tuple[str, ...]
    camera_resolution: tuple[int, int]
    model_digest: str

    @classmethod
    def current(cls) -> MeasuredOn:
        """What the code describes now: the spec's commands and camera, the shipped model."""
        return cls(spec.COMMAND_NAMES, (spec.CAMERA_WIDTH, spec.CAMERA_HEIGHT), model_digest())

    def check_current(self) -> None:
        """Raise :class:`CalibrationError`, naming the difference and the fix, unless current.

        Raises:
            CalibrationError: If the commands, the camera resolution or the model differ
                from :meth:`current`'s.
        """
        now = self.current()
        fix = f"re-measure the twin with {RECALIBRATE}"
        if self.command_names != now.command_names:
            raise CalibrationError(
                f"the twin's calibration was measured with the commands {self.command_names}, "
                f"but aibo_common.spec.COMMAND_NAMES is {now.command_names}: {fix}"
            )
        if self.camera_resolution != now.camera_resolution:
            raise CalibrationError(
                f"the twin's calibration was measured with a {self.camera_resolution[0]} x "
                f"{self.camera_resolution[1]} camera, but aibo_common.spec's camera is "
                f"{now.camera_resolution[0]} x {now.camera_resolution[1]}: {fix}"
            )
        if self.model_digest != now.model_digest:
            raise CalibrationError(
                f"the twin's calibration was measured on another MuJoCo model (digest "
                f"{self.model_digest[:12]}..., the shipped assets/ are {now.model_digest[:12]}"
                f"...): {fix}"
            )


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

    @property
    def ball_limit(self) -> float:
        """How far from the centre, per axis, the ball's centre can be (m): inside the walls."""
        return self.field_half_size - self.ball_radius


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

    The arrays are per command, for the ``c`` commands of ``measured_on`` (checked on
    construction).

    Attributes:
        measured_on: The commands, camera and model it was measured on.
        geometry: Lengths from the MuJoCo model.
        gait_mean: ``(c, 3)`` mean displacement per command (forward m, lateral m, yaw rad).
        gait_cov: ``(c, 3, 3)`` its covariance (nominal dynamics).
        random_gait_mean: ``(c, 3)`` the same with randomised dynamics.
        random_within_cov: ``(c, 3, 3)`` covariance within an episode (randomised).
        random_between_cov: ``(c, 3, 3)`` covariance of the per-episode mean (randomised).
        pair_mean: ``(c, c, 3)`` mean displacement of command ``k`` after command ``j``,
            ``[j, k]`` (nominal dynamics): most of a command's spread is how it follows
            the previous one (ten left turns in a row vary by under 1 mm).
        pair_cov: ``(c, c, 3, 3)`` its covariance.
        random_pair_mean: ``(c, c, 3)`` the same with randomised dynamics (episode bias
            removed).
        random_pair_cov: ``(c, c, 3, 3)`` its covariance.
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

    Raises:
        CalibrationError: If an array's shape does not fit the command count.
    """

    measured_on: MeasuredOn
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

    def __post_init__(self) -> None:
        commands = len(self.measured_on.command_names)
        for name, shape in array_shapes(commands).items():
            actual = np.shape(getattr(self, name))
            if actual != shape:
                raise CalibrationError(
                    f"calibration array {name!r} must have the shape {shape} of its "
                    f"{commands} commands, got {actual}"
                )

    def to_json(self) -> dict[str, Any]:
        """The calibration as a JSON-ready dict (inverse of :func:`calibration_from_json`)."""
        out: dict[str, Any] = {"version": CALIBRATION_VERSION}
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            if isinstance(value, np.ndarray):
                value = value.tolist()
            elif isinstance(value, (Geometry, Servo, MeasuredOn)):
                value = {
                    k: list(v) if isinstance(v := getattr(value, k), tuple) else v
                    for k in value.__dataclass_fields__
                }
            out[name] = value
        return out


def array_shapes(commands: int) -> dict[str, tuple[int, ...]]:
    """The shape of each of a calibration's arrays for ``commands`` commands."""
    c = commands
    return {
        "gait_mean": (c, 3), "gait_cov": (c, 3, 3), "random_gait_mean": (c, 3),
        "random_within_cov": (c, 3, 3), "random_between_cov": (c, 3, 3),
        "pair_mean": (c, c, 3), "pair_cov": (c, c, 3, 3), "random_pair_mean": (c, c, 3),
        "random_pair_cov": (c, c, 3, 3),
    }  # fmt: skip


def _section(data: dict[str, Any], key: str, cls: type[Any], numbers: bool) -> dict[str, Any]:
    """``data[key]``: a dict with exactly the fields of dataclass ``cls``.

    With ``numbers`` every entry must be a finite number, or a pair or triple of them.
    """
    value = data.get(key)
    expected = {f.name for f in fields(cls)}
    if not isinstance(value, dict) or set(value) != expected:
        shown = sorted(value) if isinstance(value, dict) else value
        raise CalibrationError(
            f"calibration field {key!r} must be a dict with the keys {sorted(expected)}, "
            f"got {shown!r}"
        )
    section = dict(value)
    if numbers:
        for name, entry in section.items():
            if isinstance(entry, list) and len(entry) in (2, 3):
                section[name] = tuple(_finite(f"{key}.{name}", v) for v in entry)
            else:
                section[name] = _finite(f"{key}.{name}", entry)
    return section


def _finite(name: str, value: object) -> float:
    number, shown = None, repr(value)
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        try:
            number = float(value)
        except OverflowError:  # an integer beyond float's range
            shown = "an integer beyond 1e308"
    if number is None or not math.isfinite(number):
        raise CalibrationError(f"calibration field {name!r} must be a finite number, got {shown}")
    return number


def _meta(value: object) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise CalibrationError(f"calibration field 'meta' must be a dict, got {value!r}")
    return dict(value)


def _number(data: dict[str, Any], key: str) -> float:
    return _finite(key, data.get(key))


def calibration_from_json(data: dict[str, Any]) -> Calibration:
    """Build a :class:`Calibration` from the dict a calibration file holds.

    Every field is checked: its presence, its type, and each array's shape against the
    file's own command count (:meth:`MeasuredOn.check_current` then compares what it was
    measured on with the code, when a twin is made with it).

    Raises:
        CalibrationError: If the format version is not :data:`CALIBRATION_VERSION`, or a
            field is missing, malformed, not finite or of the wrong shape.
    """
    if not isinstance(data, dict):
        raise CalibrationError(f"a calibration must be a JSON object, got {type(data).__name__}")
    version = data.get("version")
    if version != CALIBRATION_VERSION:
        older = (
            " (format 1 does not record the commands, camera and model it was measured on)"
            if version == 1
            else ""
        )
        raise CalibrationError(
            f"calibration format version must be {CALIBRATION_VERSION}, got {version!r}{older}; "
            f"re-measure the twin with {RECALIBRATE}"
        )
    measured = _section(data, "measured_on", MeasuredOn, numbers=False)
    names, resolution = measured["command_names"], measured["camera_resolution"]
    if not (
        isinstance(names, list)
        and names
        and all(isinstance(n, str) for n in names)
        and isinstance(resolution, list)
        and len(resolution) == 2
        and all(isinstance(r, int) and not isinstance(r, bool) and r > 0 for r in resolution)
        and isinstance(measured["model_digest"], str)
    ):
        raise CalibrationError(
            "calibration field 'measured_on' must hold command_names (a list of names), "
            f"camera_resolution ([width, height]) and model_digest (a string), got {measured!r}"
        )
    geometry = _section(data, "geometry", Geometry, numbers=True)
    for key, size in (
        ("neck_offset", 3),
        ("camera_offset", 2),
        ("tilt_range", 2),
        ("footprint", 2),
    ):
        if not isinstance(geometry[key], tuple) or len(geometry[key]) != size:
            raise CalibrationError(
                f"calibration field 'geometry.{key}' must be {size} numbers, got {geometry[key]!r}"
            )
    arrays = {}
    for key in array_shapes(len(names)):
        try:
            arrays[key] = np.array(data[key], dtype=float)
        except (KeyError, TypeError, ValueError) as error:
            raise CalibrationError(
                f"calibration field {key!r} is not an array ({error})"
            ) from error
        if not np.all(np.isfinite(arrays[key])):
            raise CalibrationError(f"calibration field {key!r} has values that are not finite")
    contact = data.get("ball_contact")
    if not isinstance(contact, list) or len(contact) != 2:
        raise CalibrationError(f"calibration field 'ball_contact' must be a pair, got {contact!r}")
    return Calibration(
        measured_on=MeasuredOn(
            tuple(names), (resolution[0], resolution[1]), measured["model_digest"]
        ),
        geometry=Geometry(**geometry),
        pan=Servo(**_section(data, "pan", Servo, numbers=True)),
        tilt=Servo(**_section(data, "tilt", Servo, numbers=True)),
        pixel_scale=_number(data, "pixel_scale"),
        pixel_offset=_number(data, "pixel_offset"),
        obstacle_contact=_number(data, "obstacle_contact"),
        obstacle_fall_probability=_number(data, "obstacle_fall_probability"),
        ball_contact=(_finite("ball_contact", contact[0]), _finite("ball_contact", contact[1])),
        kick_distance=_number(data, "kick_distance"),
        kick_speed=_number(data, "kick_speed"),
        kick_decay=_number(data, "kick_decay"),
        meta=_meta(data.get("meta", {})),
        **arrays,
    )


def load_calibration(path: str | Path | None = None) -> Calibration:
    """Load a calibration file (default: the one shipped in this package).

    Raises:
        CalibrationError: If the file is not a valid calibration (naming the file).
    """
    if path is None:
        where = f"envs/kinematic/{CALIBRATION_FILE}"
        text = resources.files("envs.kinematic").joinpath(CALIBRATION_FILE).read_text()
    else:
        where, text = str(path), Path(path).read_text()
    try:
        return calibration_from_json(json.loads(text))
    except json.JSONDecodeError as error:
        raise CalibrationError(f"{where}: not JSON ({error})") from error
    except CalibrationError as error:
        raise CalibrationError(f"{where}: {error}") from error


# -- camera -------------------------------------------------------------------------------
# The camera model itself is scalar code in envs.kinematic.kernel (compiled, shared with
# the batch's step); these are its vectorised faces for the calibration and the tests.
def geometry_parameters(geometry: Geometry) -> dict[str, float]:
    """The kernel parameters (:data:`envs.kinematic.kernel.PARAMETERS`) that the geometry sets."""
    nx, _, nz = geometry.neck_offset
    along, above = geometry.camera_offset
    half_length, half_width = geometry.footprint
    return {
        "focal": geometry.focal,
        "ball_radius": geometry.ball_radius,
        "obstacle_radius": geometry.obstacle_radius,
        "obstacle_height": geometry.obstacle_height,
        "pan_axis_height": geometry.torso_height + nz + geometry.head_offset,
        "neck_forward": nx,
        "camera_along": along,
        "camera_above": above,
        "tilt_low": geometry.tilt_range[0],
        "tilt_high": geometry.tilt_range[1],
        "home_tilt": geometry.home_tilt,
        "field_half_size": geometry.field_half_size,
        "footprint_length": half_length,
        "footprint_width": half_width,
    }


def calibration_parameters(calibration: Calibration) -> dict[str, float]:
    """The kernel parameters that the calibration (geometry and camera included) sets."""
    front, half_width = calibration.ball_contact
    width, height = calibration.measured_on.camera_resolution
    return {
        **geometry_parameters(calibration.geometry),
        "half_width_px": 0.5 * width,
        "half_height_px": 0.5 * height,
        "pixel_scale": calibration.pixel_scale,
        "pixel_offset": calibration.pixel_offset,
        "obstacle_contact": calibration.obstacle_contact,
        "ball_contact_front": front,
        "ball_contact_half_width": half_width,
        "kick_distance": calibration.kick_distance,
        "kick_speed": calibration.kick_speed,
        "kick_decay": calibration.kick_decay,
        "tilt_sag": calibration.tilt.sag,
    }


@dataclass
class CameraPose:
    """Batched camera poses: position and the forward, right and up unit axes (world).

    ``right`` is horizontal: its z part is 0 and not stored.
    """

    pos: tuple[FloatArray, FloatArray, FloatArray]
    forward: tuple[FloatArray, FloatArray, FloatArray]
    right: tuple[FloatArray, FloatArray]
    up: tuple[FloatArray, FloatArray, FloatArray]

    def columns(self) -> NDArray[np.float64]:
        """The poses as the kernel's ``(n, 11)`` camera rows."""
        parts = (*self.pos, *self.forward, *self.right, *self.up)
        return np.ascontiguousarray(np.stack(np.broadcast_arrays(*parts), axis=-1).reshape(-1, 11))


def _flat(*arrays: FloatArray | float) -> list[NDArray[np.float64]]:
    """Broadcast to one shape and flatten to contiguous float64 (the kernel's loops' input)."""
    return [a.astype(np.float64).ravel() for a in np.broadcast_arrays(*map(np.asarray, arrays))]


def camera_pose(
    geometry: Geometry, x: FloatArray, y: FloatArray, yaw: FloatArray, pan: FloatArray,
    tilt: FloatArray,
) -> CameraPose:  # fmt: skip
    """Head camera poses of a standing, level torso at ``(x, y, yaw)`` with head angles."""
    shape = np.broadcast(x, y, yaw, pan, tilt).shape
    cams = K.camera_poses(
        K.parameter_vector(geometry_parameters(geometry)), *_flat(x, y, yaw, pan, tilt)
    )
    c = [cams[:, j].reshape(shape) for j in range(11)]
    return CameraPose((c[0], c[1], c[2]), (c[3], c[4], c[5]), (c[6], c[7]), (c[8], c[9], c[10]))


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
    :math:`C(a, b)` is the disc's area in :math:`\{u \ge a, v \ge b\}`
    (:func:`envs.kinematic.kernel.corner_area`). Broadcasts.
    """
    shape = np.broadcast(cx, cy, radius, x0, x1, y0, y1).shape
    return K.disc_rectangle_of(*_flat(cx, cy, radius, x0, x1, y0, y1)).reshape(shape)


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
    cams = camera.columns()
    n = cams.shape[0]
    bx, by = (
        np.broadcast_to(np.asarray(b, dtype=np.float64), (n,)).copy() for b in (ball_x, ball_y)
    )
    if obstacles is None:
        obstacles = np.zeros((n, 0, 2))
    centres = np.array(np.broadcast_to(obstacles, (n, *np.shape(obstacles)[1:])), dtype=np.float64)
    p = K.parameter_vector(calibration_parameters(calibration))
    return K.ball_pixels_of(p, cams, bx, by, centres)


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
        out.append(SegmentResponse(a, b, g))
    return out


def head_schedule(
    calibration: Calibration, boundaries: list[int], total_ticks: int
) -> NDArray[np.float64]:
    """The kernel's head schedule over the intervals between ``boundaries`` (ticks).

    Row ``k`` (:data:`envs.kinematic.kernel.SCHEDULE_COLUMNS`): the pan and tilt servos'
    responses over interval ``k``, then, at its end, the gait's eased progress and the
    elapsed fraction of ``total_ticks``.
    """
    pans = segment_responses(calibration.pan, boundaries, total_ticks)
    tilts = segment_responses(calibration.tilt, boundaries, total_ticks)
    rows = []
    for pan, tilt, end in zip(pans, tilts, boundaries[1:]):
        time = end / total_ticks
        servos = [np.concatenate([s.a.ravel(), s.b, s.g]) for s in (pan, tilt)]
        rows.append(np.concatenate([*servos, [float(eased(time)), time]]))
    return np.array(rows, dtype=np.float64)


def update_ticks(head_updates: int, ticks: int = TICKS_PER_COMMAND) -> list[int]:
    """Tick boundaries of the head's updates within a command, as the MuJoCo env places them.

    The env re-aims after ticks ``round(linspace(0, ticks, h + 1)[1:-1]) - 1`` (0-based),
    i.e. at times ``round(...)`` ticks, and looks once more at the command's end.
    """
    marks = np.linspace(0, ticks, head_updates + 1)[1:-1]
    times = sorted({int(round(t)) for t in marks if 0 < int(round(t)) < ticks})
    return [0, *times, ticks]


__all__ = [
    "CALIBRATION_FILE",
    "CALIBRATION_VERSION",
    "RECALIBRATE",
    "Calibration",
    "CalibrationError",
    "CameraPose",
    "Geometry",
    "MeasuredOn",
    "Servo",
    "array_shapes",
    "ball_pixels",
    "calibration_from_json",
    "camera_pose",
    "disc_rectangle_area",
    "head_schedule",
    "load_calibration",
    "segment_responses",
    "update_ticks",
]
