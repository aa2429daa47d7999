r"""The twin's model, compiled: one env's camera, head, gait, walls, obstacles and ball.

Every function here is scalar code for one env, compiled with numba
(:mod:`envs.kinematic.model` has the formulas and the fits). :func:`step_rows` and
:func:`reset_rows` loop it over the rows of a batch, in place on the state matrices
of :class:`envs.kinematic.simulator.TwinBatch`; a batch of one env is the single env,
so the batch and the single env run the same code. The vectorised NumPy functions of
:mod:`envs.kinematic.model` (``camera_pose``, ``ball_pixels``, ``disc_rectangle_area``,
used by the calibration) are loops over the same scalar functions, so the camera model
is in this one place.

All compiled code is in this one module on purpose: numba's on-disk cache
(``cache=True``) is keyed on the source of the file that defines a function, not on the
files of the functions it calls or the modules it imports. For the same reason this
module imports nothing of the project: every fact of the task (the command count, the
image size, the pan limit, the goal, the ending's rule) reaches the compiled code at run
time, in the parameter vector or as an array's shape, so a cached kernel can never hold
a stale copy of :mod:`aibo_common.spec` (a test checks the imports).

State layout: ``state[field, env]`` (float64, the rows of :data:`FLOAT_FIELDS`) and
``ints[field, env]`` (int64, :data:`INT_FIELDS`); each field's row is a contiguous
``(n,)`` array, which the simulator exposes by name. The model's constants travel in one
float64 vector (:data:`PARAMETERS`), the gait in a ``(c (c + 1), 12)`` table for ``c``
commands (mean and Cholesky factor per previous and current command), the head servos and the tracker's update
times in a ``(updates, 18)`` schedule (:data:`SCHEDULE_COLUMNS`): a handful of arrays, so
a call costs a few microseconds of dispatch.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any, TypeVar, cast

import numba
import numpy as np
from numpy.typing import NDArray

F = TypeVar("F", bound=Callable[..., Any])


def _compiled(func: F) -> F:
    """Compile ``func`` with numba, cached on disk where a cache directory is writable.

    numba caches next to the source (``__pycache__``) or, for a read-only install, in the
    user's cache directory (or ``NUMBA_CACHE_DIR``); where none is writable it cannot
    cache at all and the function is compiled in each process on first use (seconds).
    ``error_model="numpy"``: a division by zero gives inf or nan as in NumPy (the old
    vectorised model's semantics) instead of a Python exception check per division.
    """
    try:
        return cast(F, numba.njit(cache=True, error_model="numpy")(func))
    except RuntimeError:  # "cannot cache function ...: no locator available"
        return cast(F, numba.njit(error_model="numpy")(func))


FLOAT_FIELDS = (
    "x", "y", "yaw", "pan", "pan_rate", "tilt", "tilt_rate", "pan_target", "tilt_target",
    "ball_x", "ball_y", "ball_vx", "ball_vy", "offset_x", "offset_y",
    "reward_ball_size", "reward_terminal_bonus", "ball_distance", "ball_bearing",
)  # fmt: skip
"""Rows of the float state: torso pose, head angles, rates and targets, ball position and
velocity, the ball's last image offsets, the last step's reward terms, the ball's distance
and bearing from the torso (for ``info``)."""
(X, Y, YAW, PAN, PAN_RATE, TILT, TILT_RATE, PAN_TARGET, TILT_TARGET, BALL_X, BALL_Y, BALL_VX,
 BALL_VY, OFFSET_X, OFFSET_Y, REWARD_BALL_SIZE, REWARD_TERMINAL_BONUS, BALL_DISTANCE,
 BALL_BEARING) = range(len(FLOAT_FIELDS))  # fmt: skip
INT_FIELDS = ("pixels", "commands", "previous", "commands_to_success", "fell", "terminated")
"""Rows of the integer state: ball pixels, commands so far, the last command (the gait
depends on it; the command count before the first), commands to success (-1: not yet), and
whether the last step was a fall and ended the episode (0 or 1)."""
PIXELS, COMMANDS, PREVIOUS, TO_SUCCESS, FELL, TERMINATED = range(len(INT_FIELDS))

PARAMETERS = (
    "focal", "ball_radius", "obstacle_radius", "obstacle_height", "pan_axis_height",
    "neck_forward", "camera_along", "camera_above", "tilt_low", "tilt_high", "home_tilt",
    "field_half_size", "footprint_length", "footprint_width", "pixel_scale", "pixel_offset",
    "obstacle_contact", "contact_margin", "contact_fall_quantile", "ball_contact_front",
    "ball_contact_half_width", "kick_distance", "kick_speed", "kick_decay", "tilt_sag",
    "tracker_gain", "randomize_dynamics", "goal_ball_pixels", "camera_pixels", "goal_value",
    "pays_absorbing_value", "terminates_on_goal", "pan_limit", "half_width_px",
    "half_height_px", "n_commands", "goal_fall_succeeds",
)  # fmt: skip
"""Entries of the parameter vector (lengths in m, angles in rad, pixels, flags 0 or 1).

The task's facts among them: ``goal_ball_pixels``, ``camera_pixels`` and ``goal_value``
(:class:`aibo_common.task.BallApproachTask`), one entry per field of the ending's rule
(:class:`aibo_common.task.EndingRule`: ``pays_absorbing_value``, ``terminates_on_goal``),
``pan_limit``, the image's half width and height in pixels, the command count, and
``goal_fall_succeeds`` (1: a goal step that falls still counts as reaching the ball, the
twin v0's rule; 0: it does not, the MuJoCo env's and the twin v1's)."""
(P_FOCAL, P_BALL_RADIUS, P_OBSTACLE_RADIUS, P_OBSTACLE_HEIGHT, P_PAN_AXIS_HEIGHT,
 P_NECK_FORWARD, P_CAMERA_ALONG, P_CAMERA_ABOVE, P_TILT_LOW, P_TILT_HIGH, P_HOME_TILT,
 P_FIELD_HALF_SIZE, P_FOOTPRINT_LENGTH, P_FOOTPRINT_WIDTH, P_PIXEL_SCALE, P_PIXEL_OFFSET,
 P_OBSTACLE_CONTACT, P_CONTACT_MARGIN, P_CONTACT_FALL_QUANTILE, P_BALL_CONTACT_FRONT,
 P_BALL_CONTACT_HALF_WIDTH, P_KICK_DISTANCE, P_KICK_SPEED, P_KICK_DECAY, P_TILT_SAG,
 P_TRACKER_GAIN, P_RANDOMIZE_DYNAMICS, P_GOAL_BALL_PIXELS, P_CAMERA_PIXELS, P_GOAL_VALUE,
 P_PAYS_ABSORBING_VALUE, P_TERMINATES_ON_GOAL, P_PAN_LIMIT, P_HALF_WIDTH_PX, P_HALF_HEIGHT_PX,
 P_N_COMMANDS, P_GOAL_FALL_SUCCEEDS) = range(len(PARAMETERS))  # fmt: skip

SCHEDULE_COLUMNS = 18
"""Columns of a head schedule row ``k`` (the interval before the tracker's update ``k``):
pan servo ``A`` (4, row-major), ``B`` (2), ``G`` (2); the same for tilt; the gait's eased
progress and the command's elapsed fraction at the update."""
SERVO_PAN, SERVO_TILT, S_PROGRESS, S_TIME = 0, 8, 16, 17
GAIT_COLUMNS = 12
"""Columns of a gait table row: mean displacement (3), its covariance's Cholesky factor (9)."""
BAD_ACTION, BAD_TABLES = -1, -2
""":func:`step_rows`' refusals: an action that is not a command; a gait table or gait bias
whose size is not the parameters' command count's."""


def parameter_vector(values: Mapping[str, float]) -> NDArray[np.float64]:
    """The parameter vector with the given entries (absent ones are NaN, so never silently 0).

    Raises:
        KeyError: If a name is not one of :data:`PARAMETERS`.
    """
    unknown = set(values) - set(PARAMETERS)
    if unknown:
        raise KeyError(f"unknown kernel parameters {sorted(unknown)}; allowed: {PARAMETERS}")
    return np.array([values.get(name, math.nan) for name in PARAMETERS], dtype=np.float64)


# -- camera ---------------------------------------------------------------------------------
# A camera is an 11-tuple: position (3), forward axis (3), right axis (2: it is horizontal),
# up axis (3), all in world coordinates.
@_compiled
def camera(p: Any, x: float, y: float, yaw: float, pan: float, tilt: float) -> Any:
    """The head camera of a standing, level torso at ``(x, y, yaw)`` with head angles."""
    cos_yaw, sin_yaw = math.cos(yaw), math.sin(yaw)
    cos_h, sin_h = math.cos(yaw + pan), math.sin(yaw + pan)
    cos_t, sin_t = math.cos(tilt), math.sin(tilt)
    along, above = p[P_CAMERA_ALONG], p[P_CAMERA_ABOVE]
    reach = along * cos_t + above * sin_t  # camera ahead of the pan axis, horizontally
    return (
        x + p[P_NECK_FORWARD] * cos_yaw + reach * cos_h,
        y + p[P_NECK_FORWARD] * sin_yaw + reach * sin_h,
        p[P_PAN_AXIS_HEIGHT] - along * sin_t + above * cos_t,
        cos_t * cos_h, cos_t * sin_h, -sin_t,
        sin_h, -cos_h,
        sin_t * cos_h, sin_t * sin_h, cos_t,
    )  # fmt: skip


@_compiled
def to_camera(cam: Any, px: float, py: float, pz: float) -> tuple[float, float, float]:
    """A world point in camera coordinates: (right, up, depth)."""
    dx, dy, dz = px - cam[0], py - cam[1], pz - cam[2]
    depth = dx * cam[3] + dy * cam[4] + dz * cam[5]
    right = dx * cam[6] + dy * cam[7]
    up = dx * cam[8] + dy * cam[9] + dz * cam[10]
    return right, up, depth


@_compiled
def _primitive(u: float, radius: float, r2: float) -> float:
    r""":math:`S(u) = \tfrac12(u\sqrt{R^2-u^2} + R^2\arcsin(u/R))`."""
    ratio = min(max(u / max(radius, 1e-12), -1.0), 1.0)
    return 0.5 * (u * math.sqrt(max(r2 - u * u, 0.0)) + r2 * math.asin(ratio))


@_compiled
def corner_area(a: float, b: float, radius: float) -> float:
    r"""Area of the disc of ``radius`` at the origin inside :math:`\{u \ge a, v \ge b\}`.

    Reduced by reflection to :math:`a, b \ge 0`, where the area is
    :math:`S(u_1) - S(a) - b(u_1 - a)` with :math:`u_1 = \sqrt{R^2 - b^2}` (0 if
    :math:`a^2 + b^2 \ge R^2`).
    """
    r2 = radius * radius
    big_a, big_b = min(abs(a), radius), min(abs(b), radius)
    prim_a, prim_b = _primitive(big_a, radius, r2), _primitive(big_b, radius, r2)
    corner = 0.0
    if big_a * big_a + big_b * big_b < r2:
        u1 = math.sqrt(max(r2 - big_b * big_b, 0.0))
        corner = _primitive(u1, radius, r2) - prim_a - big_b * (u1 - big_a)
    quarter = 0.25 * math.pi * r2
    half_a, half_b = 2.0 * (quarter - prim_a), 2.0 * (quarter - prim_b)
    neg_a, neg_b = a < 0.0, b < 0.0
    if neg_a == neg_b:
        area = corner
        if neg_a:
            area += 4.0 * quarter - half_a - half_b
        return area
    return -corner + (half_b if neg_a else half_a)


@_compiled
def disc_rectangle(
    cx: float, cy: float, radius: float, x0: float, x1: float, y0: float, y1: float
) -> float:
    r"""Exact area of a disc inside an axis-aligned rectangle (0 for an empty rectangle).

    By inclusion-exclusion over the four corner regions,
    :math:`A = C(x_0, y_0) - C(x_1, y_0) - C(x_0, y_1) + C(x_1, y_1)`.
    """
    x1, y1 = max(x1, x0), max(y1, y0)
    if radius <= 0.0 or x1 <= cx - radius or x0 >= cx + radius:
        return 0.0  # the rectangle misses the disc's bounding box: exactly nothing
    if y1 <= cy - radius or y0 >= cy + radius:
        return 0.0
    a0, a1, b0, b1 = x0 - cx, x1 - cx, y0 - cy, y1 - cy
    area = corner_area(a0, b0, radius) - corner_area(a0, b1, radius)
    area += corner_area(a1, b1, radius) - corner_area(a1, b0, radius)
    return max(area, 0.0)


@_compiled
def ball_disc(p: Any, right: float, up: float, depth: float) -> tuple[float, float, float]:
    """The ball's equal-area disc in the image: centre (x right, y up) and radius, in px.

    The radius is 0 where the ball is behind the camera or so far off-axis that its image
    is not an ellipse.
    """
    f, r = p[P_FOCAL], p[P_BALL_RADIUS]
    dist_sq = right * right + up * up + depth * depth
    sin2_a = r * r / max(dist_sq, r * r)
    cos2_g = depth * abs(depth) / max(dist_sq, 1e-12)
    denom = cos2_g - sin2_a
    if not (depth > 0.0 and denom > 0.05):
        return 0.0, 0.0, 0.0
    sin_a = math.sqrt(sin2_a)
    semi_major = f * sin_a * math.sqrt(1.0 - sin2_a) / denom
    semi_minor = f * sin_a / math.sqrt(denom)
    scale = f * cos2_g / denom / depth
    return right * scale, up * scale, math.sqrt(semi_major * semi_minor)


@_compiled
def image_area(p: Any, cx: float, cy: float, radius: float) -> float:
    """Area of the disc inside the image (the exact clipping only for a disc on the border)."""
    half_w, half_h = p[P_HALF_WIDTH_PX], p[P_HALF_HEIGHT_PX]
    if abs(cx) + radius <= half_w and abs(cy) + radius <= half_h:
        return math.pi * radius * radius
    if abs(cx) - radius >= half_w or abs(cy) - radius >= half_h:
        return 0.0
    return disc_rectangle(cx, cy, radius, -half_w, half_w, -half_h, half_h)


@_compiled
def occluded_area(
    p: Any, cam: Any, ox: float, oy: float, ball_range: float, cx: float, cy: float,
    radius: float,
) -> float:  # fmt: skip
    """Area of the ball's disc hidden by the obstacle at ``(ox, oy)``.

    The obstacle's silhouette below its top rim, if it stands between camera and ball.
    """
    hx, hy = ox - cam[0], oy - cam[1]
    dist = max(math.hypot(hx, hy), 1e-9)
    rad = p[P_OBSTACLE_RADIUS]
    if not (dist - rad < ball_range and dist > rad):
        return 0.0
    ux, uy = hx / dist, hy / dist
    f, ball_z, top_z = p[P_FOCAL], p[P_BALL_RADIUS], p[P_OBSTACLE_HEIGHT]
    # Silhouette edges at the ball's height, and the near and far points of the top rim.
    r0, _, d0 = to_camera(cam, ox + rad * uy, oy - rad * ux, ball_z)
    r1, _, d1 = to_camera(cam, ox - rad * uy, oy + rad * ux, ball_z)
    col0, col1 = f * r0 / max(d0, 1e-9), f * r1 / max(d1, 1e-9)
    _, u0, e0 = to_camera(cam, ox - rad * ux, oy - rad * uy, top_z)
    _, u1, e1 = to_camera(cam, ox + rad * ux, oy + rad * uy, top_z)
    top0 = f * u0 / max(e0, 1e-9) if e0 > 0.0 else -math.inf
    top1 = f * u1 / max(e1, 1e-9) if e1 > 0.0 else -math.inf
    half_w, half_h = p[P_HALF_WIDTH_PX], p[P_HALF_HEIGHT_PX]
    x0 = max(min(col0, col1), -half_w)
    x1 = min(max(col0, col1), half_w)
    y1 = min(max(top0, top1), half_h)
    return disc_rectangle(cx, cy, radius, x0, x1, -half_h, y1)


@_compiled
def ball_pixels(
    p: Any, cam: Any, ball_x: float, ball_y: float, obstacles: Any
) -> tuple[int, float, float]:
    """Ball pixels and the image offsets of its disc's centre (over the focal length).

    ``obstacles`` is a ``(k, 2)`` array of obstacle centres. Offsets are 0 when not seen.
    """
    right, up, depth = to_camera(cam, ball_x, ball_y, p[P_BALL_RADIUS])
    cx, cy, radius = ball_disc(p, right, up, depth)
    if radius <= 0.0:
        return 0, 0.0, 0.0
    area = image_area(p, cx, cy, radius)
    if obstacles.shape[0] and area > 0.0:
        ball_range = math.sqrt(right * right + up * up + depth * depth)
        for k in range(obstacles.shape[0]):
            area -= occluded_area(p, cam, obstacles[k, 0], obstacles[k, 1], ball_range, cx, cy,
                                  radius)  # fmt: skip
    if area <= 0.0:
        return 0, 0.0, 0.0
    count = p[P_PIXEL_SCALE] * area + p[P_PIXEL_OFFSET] * math.sqrt(area)
    pixels = int(np.rint(count))
    if pixels <= 0:
        return pixels, 0.0, 0.0
    return pixels, cx / p[P_FOCAL], cy / p[P_FOCAL]


@_compiled
def locate(p: Any, cam: Any, ball_x: float, ball_y: float) -> tuple[float, float, bool]:
    """Image offsets of the ball's centre by projection, and whether it is in the image."""
    right, up, depth = to_camera(cam, ball_x, ball_y, p[P_BALL_RADIUS])
    if depth <= 0.0:
        return right, up, False
    ox, oy = right / depth, up / depth
    f = p[P_FOCAL]
    return ox, oy, abs(ox) <= p[P_HALF_WIDTH_PX] / f and abs(oy) <= p[P_HALF_HEIGHT_PX] / f


# -- head -----------------------------------------------------------------------------------
@_compiled
def aim(p: Any, pan: float, tilt: float, ox: float, oy: float) -> tuple[float, float]:
    r"""The tracker's targets :math:`q - g\arctan(\text{offset})`, within the joint ranges."""
    gain, limit = p[P_TRACKER_GAIN], p[P_PAN_LIMIT]
    pan_t = min(max(pan - gain * math.atan(ox), -limit), limit)
    tilt_t = min(max(tilt - gain * math.atan(oy), p[P_TILT_LOW]), p[P_TILT_HIGH])
    return pan_t, tilt_t


@_compiled
def servo(row: Any, j: int, q: float, v: float, target: float, drive: float) -> tuple[float, float]:
    """One servo over one interval: ``(q, v) <- A (q, v) + B target + G drive``."""
    return (
        row[j] * q + row[j + 1] * v + row[j + 4] * target + row[j + 6] * drive,
        row[j + 2] * q + row[j + 3] * v + row[j + 5] * target + row[j + 7] * drive,
    )


@_compiled
def look(p: Any, state: Any, ints: Any, obstacles: Any, i: int) -> int:
    """A full look of env ``i``: its pixels, offsets, and new targets where the ball is seen."""
    cam = camera(p, state[X, i], state[Y, i], state[YAW, i], state[PAN, i], state[TILT, i])
    pixels, ox, oy = ball_pixels(p, cam, state[BALL_X, i], state[BALL_Y, i], obstacles[i])
    state[OFFSET_X, i], state[OFFSET_Y, i] = ox, oy
    ints[PIXELS, i] = pixels
    if pixels > 0:
        state[PAN_TARGET, i], state[TILT_TARGET, i] = aim(p, state[PAN, i], state[TILT, i], ox, oy)
    return pixels


@_compiled
def store_head(
    p: Any, state: Any, i: int, pan: float, pan_rate: float, tilt: float, tilt_rate: float,
    pan_t: float, tilt_t: float,
) -> None:  # fmt: skip
    """Write env ``i``'s head state, the angles within the joint ranges."""
    state[PAN, i] = min(max(pan, -p[P_PAN_LIMIT]), p[P_PAN_LIMIT])
    state[TILT, i] = min(max(tilt, p[P_TILT_LOW]), p[P_TILT_HIGH])
    state[PAN_RATE, i], state[TILT_RATE, i] = pan_rate, tilt_rate
    state[PAN_TARGET, i], state[TILT_TARGET, i] = pan_t, tilt_t


@_compiled
def finish(p: Any, state: Any, ints: Any, i: int, fell: bool) -> None:
    """Env ``i``'s success count, episode end, reward terms and ball relations after a look.

    The task's rule (:meth:`aibo_common.task.BallApproachTask.step_reward`): ``d / N``, plus
    ``V* - d / N`` at a goal that pays the absorbing value without a fall; the first step
    at the goal size is the success, unless it falls (with ``goal_fall_succeeds`` 0).
    """
    pixels = ints[PIXELS, i]
    reached = pixels >= p[P_GOAL_BALL_PIXELS]
    success = reached and (not fell or p[P_GOAL_FALL_SUCCEEDS] != 0.0)
    if success and ints[TO_SUCCESS, i] < 0:
        ints[TO_SUCCESS, i] = ints[COMMANDS, i]
    ints[FELL, i] = fell
    ints[TERMINATED, i] = fell or (reached and p[P_TERMINATES_ON_GOAL] != 0.0)
    ball_term = pixels / p[P_CAMERA_PIXELS]
    state[REWARD_BALL_SIZE, i] = ball_term
    pays = reached and not fell and p[P_PAYS_ABSORBING_VALUE] != 0.0
    state[REWARD_TERMINAL_BONUS, i] = p[P_GOAL_VALUE] - ball_term if pays else 0.0
    dx, dy = state[BALL_X, i] - state[X, i], state[BALL_Y, i] - state[Y, i]
    state[BALL_DISTANCE, i] = math.hypot(dx, dy)
    state[BALL_BEARING, i] = (math.atan2(dy, dx) - state[YAW, i] + math.pi) % math.tau - math.pi


# -- the batch ------------------------------------------------------------------------------
@_compiled
def reset_rows(state: Any, ints: Any, obstacles: Any, rows: Any, p: Any, schedule: Any) -> None:
    """Stand envs ``rows`` at the centre, then settle: a look, the head tracking, a look.

    The ball and obstacles are already placed. The settle's schedule has no yaw drag and
    re-aims after every interval (the MuJoCo env's 0.1 s of standing).
    """
    sag, first = p[P_TILT_SAG], int(p[P_N_COMMANDS])
    for i in rows:
        for field in (X, Y, YAW, PAN, PAN_RATE, TILT_RATE, PAN_TARGET, BALL_VX, BALL_VY):
            state[field, i] = 0.0
        state[TILT, i] = state[TILT_TARGET, i] = p[P_HOME_TILT]
        ints[COMMANDS, i], ints[PREVIOUS, i], ints[TO_SUCCESS, i] = 0, first, -1
        locked = look(p, state, ints, obstacles, i) > 0
        x, y, yaw = state[X, i], state[Y, i], state[YAW, i]
        q, v, tq, tv = state[PAN, i], state[PAN_RATE, i], state[TILT, i], state[TILT_RATE, i]
        pan_t, tilt_t = state[PAN_TARGET, i], state[TILT_TARGET, i]
        for k in range(schedule.shape[0]):
            row = schedule[k]
            q, v = servo(row, SERVO_PAN, q, v, pan_t, 0.0)
            tq, tv = servo(row, SERVO_TILT, tq, tv, tilt_t + sag, 0.0)
            if locked:
                ox, oy, inside = locate(p, camera(p, x, y, yaw, q, tq), state[BALL_X, i],
                                        state[BALL_Y, i])  # fmt: skip
                if inside:
                    pan_t, tilt_t = aim(p, q, tq, ox, oy)
        store_head(p, state, i, q, v, tq, tv, pan_t, tilt_t)
        look(p, state, ints, obstacles, i)
        finish(p, state, ints, i, False)
        state[REWARD_BALL_SIZE, i] = state[REWARD_TERMINAL_BONUS, i] = 0.0


@_compiled
def step_rows(
    state: Any, ints: Any, obstacles: Any, noise: Any, bias: Any, rows: Any, actions: Any,
    displacement: Any, p: Any, gait: Any, schedule: Any,
) -> int:  # fmt: skip
    """Execute command ``actions[i]`` in every env ``i`` of ``rows``, in place.

    Args:
        state: ``(len(FLOAT_FIELDS), n)`` float state.
        ints: ``(len(INT_FIELDS), n)`` integer state.
        obstacles: ``(n, k, 2)`` obstacle centres.
        noise: ``(n, steps, 4)`` standard normals per command of an episode of ``steps``
            commands: 3 for the gait, 1 for an obstacle fall.
        bias: ``(n, c, 3)`` per-episode gait bias (randomised dynamics) for ``c``
            commands (``p``'s ``n_commands``).
        rows: Envs to step.
        actions: ``(n,)`` commands.
        displacement: ``(n, 3)`` displacements to replay instead of drawing them, or
            ``(0, 3)``.
        p: Parameter vector (:data:`PARAMETERS`).
        gait: ``(c (c + 1), 12)`` gait table, row ``previous * c + command``.
        schedule: ``(updates, 18)`` head schedule of a command.

    Returns:
        :data:`BAD_TABLES` or :data:`BAD_ACTION` (and nothing stepped) if the gait arrays
        do not fit the command count or an action is not a command; else 1 if an env of
        the batch has used up its pre-drawn noise (its next step needs fresh draws), 0 if
        not.
    """
    n_commands, steps = int(p[P_N_COMMANDS]), noise.shape[1]
    if gait.shape[0] != n_commands * (n_commands + 1) or bias.shape[1] != n_commands:
        return BAD_TABLES
    for i in rows:
        if actions[i] < 0 or actions[i] >= n_commands:
            return BAD_ACTION
    replay = displacement.shape[0] > 0
    randomize = p[P_RANDOMIZE_DYNAMICS] != 0.0
    sag, last = p[P_TILT_SAG], schedule.shape[0] - 1
    reach, margin = p[P_OBSTACLE_CONTACT], p[P_CONTACT_MARGIN]
    for i in rows:
        command = actions[i]
        slot = ints[COMMANDS, i] % steps
        z0, z1, z2 = noise[i, slot, 0], noise[i, slot, 1], noise[i, slot, 2]
        g = gait[ints[PREVIOUS, i] * n_commands + command]
        ints[PREVIOUS, i] = command
        d0 = g[0] + g[3] * z0 + g[4] * z1 + g[5] * z2
        d1 = g[1] + g[6] * z0 + g[7] * z1 + g[8] * z2
        d2 = g[2] + g[9] * z0 + g[10] * z1 + g[11] * z2
        if randomize:
            d0, d1, d2 = (
                d0 + bias[i, command, 0],
                d1 + bias[i, command, 1],
                d2 + bias[i, command, 2],
            )
        if replay:
            d0, d1, d2 = displacement[i, 0], displacement[i, 1], displacement[i, 2]
        x0, y0, yaw0 = state[X, i], state[Y, i], state[YAW, i]
        cos0, sin0 = math.cos(yaw0), math.sin(yaw0)
        bx, by, bvx, bvy = state[BALL_X, i], state[BALL_Y, i], state[BALL_VX, i], state[BALL_VY, i]
        # The head over the command: exact servo responses between the tracker's updates,
        # which follow the ball seen at the last look while its centre is in the image.
        locked = ints[PIXELS, i] > 0
        q, v, tq, tv = state[PAN, i], state[PAN_RATE, i], state[TILT, i], state[TILT_RATE, i]
        pan_t, tilt_t = state[PAN_TARGET, i], state[TILT_TARGET, i]
        for k in range(last + 1):
            row = schedule[k]
            q, v = servo(row, SERVO_PAN, q, v, pan_t, d2)
            tq, tv = servo(row, SERVO_TILT, tq, tv, tilt_t + sag, 0.0)
            if k == last or not locked:
                continue
            progress, along = row[S_PROGRESS], row[S_TIME]  # torso eased, kicked ball uniform
            lx, ly = d0 * progress, d1 * progress
            cam = camera(p, x0 + cos0 * lx - sin0 * ly, y0 + sin0 * lx + cos0 * ly,
                         yaw0 + d2 * progress, q, tq)  # fmt: skip
            ox, oy, inside = locate(p, cam, bx + bvx * along, by + bvy * along)
            if inside:
                pan_t, tilt_t = aim(p, q, tq, ox, oy)
        store_head(p, state, i, q, v, tq, tv, pan_t, tilt_t)
        # The torso's end pose; an obstacle stops it at the contact distance.
        x1, y1 = x0 + cos0 * d0 - sin0 * d1, y0 + sin0 * d0 + cos0 * d1
        yaw1 = (yaw0 + d2 + math.pi) % math.tau - math.pi  # kept wrapped
        touching = False
        for k in range(obstacles.shape[1]):
            ox, oy = obstacles[i, k, 0], obstacles[i, k, 1]
            dx, dy = x1 - ox, y1 - oy
            dist = max(math.hypot(dx, dy), 1e-9)
            touching |= dist < reach + margin
            if dist < reach:
                x1, y1 = ox + dx * reach / dist, oy + dy * reach / dist
        state[X, i], state[Y, i], state[YAW, i] = x1, y1, yaw1
        # A kicked ball rolls on; walked into, it is kicked ahead; walls stop it.
        cos1, sin1 = math.cos(yaw1), math.sin(yaw1)
        bx, by, bvx, bvy = bx + bvx, by + bvy, bvx * p[P_KICK_DECAY], bvy * p[P_KICK_DECAY]
        fx = cos1 * (bx - x1) + sin1 * (by - y1)
        fy = -sin1 * (bx - x1) + cos1 * (by - y1)
        if 0.0 < fx < p[P_BALL_CONTACT_FRONT] and abs(fy) < p[P_BALL_CONTACT_HALF_WIDTH]:
            kick, speed = p[P_KICK_DISTANCE], p[P_KICK_SPEED]
            bx, by = x1 + cos1 * kick - sin1 * fy, y1 + sin1 * kick + cos1 * fy
            bvx, bvy = cos1 * speed, sin1 * speed
        limit = p[P_FIELD_HALF_SIZE] - p[P_BALL_RADIUS]
        if abs(bx) > limit:
            bx, bvx = min(max(bx, -limit), limit), 0.0
        if abs(by) > limit:
            by, bvy = min(max(by, -limit), limit), 0.0
        state[BALL_X, i], state[BALL_Y, i], state[BALL_VX, i], state[BALL_VY, i] = bx, by, bvx, bvy
        # A footprint corner beyond the field's edge is a fall (MuJoCo's robot topples over
        # the wall); so is, with the fitted probability, a command ending at an obstacle.
        c, s = abs(cos1), abs(sin1)
        length, width, edge = p[P_FOOTPRINT_LENGTH], p[P_FOOTPRINT_WIDTH], p[P_FIELD_HALF_SIZE]
        fell = abs(x1) + length * c + width * s >= edge or abs(y1) + length * s + width * c >= edge
        if touching and noise[i, slot, 3] < p[P_CONTACT_FALL_QUANTILE]:
            fell = True
        look(p, state, ints, obstacles, i)
        ints[COMMANDS, i] += 1
        finish(p, state, ints, i, fell)
    for i in range(ints.shape[1]):
        if ints[COMMANDS, i] >= steps:
            return 1
    return 0


@_compiled
def camera_poses(p: Any, x: Any, y: Any, yaw: Any, pan: Any, tilt: Any) -> Any:
    """:func:`camera` for arrays of poses: an ``(n, 11)`` array."""
    out = np.empty((x.size, 11))
    for i in range(x.size):
        cam = camera(p, x[i], y[i], yaw[i], pan[i], tilt[i])
        for j in range(11):
            out[i, j] = cam[j]
    return out


@_compiled
def ball_pixels_of(p: Any, cams: Any, ball_x: Any, ball_y: Any, obstacles: Any) -> Any:
    """:func:`ball_pixels` for ``(n, 11)`` cameras, ``(n,)`` balls and ``(n, k, 2)`` obstacles."""
    n = cams.shape[0]
    pixels, ox, oy = np.empty(n, dtype=np.int64), np.empty(n), np.empty(n)
    for i in range(n):
        cam = (cams[i, 0], cams[i, 1], cams[i, 2], cams[i, 3], cams[i, 4], cams[i, 5],
               cams[i, 6], cams[i, 7], cams[i, 8], cams[i, 9], cams[i, 10])  # fmt: skip
        pixels[i], ox[i], oy[i] = ball_pixels(p, cam, ball_x[i], ball_y[i], obstacles[i])
    return pixels, ox, oy


@_compiled
def disc_rectangle_of(cx: Any, cy: Any, radius: Any, x0: Any, x1: Any, y0: Any, y1: Any) -> Any:
    """:func:`disc_rectangle` for equal-sized 1-D arrays."""
    out = np.empty(cx.size)
    for i in range(cx.size):
        out[i] = disc_rectangle(cx[i], cy[i], radius[i], x0[i], x1[i], y0[i], y1[i])
    return out
