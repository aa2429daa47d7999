"""The ray-cast camera against MuJoCo's own segmentation rendering, and rendering itself."""

from __future__ import annotations

import shutil
from pathlib import Path

import mujoco
import numpy as np
import pytest
from gymnasium.wrappers import TimeLimit

from aibo_common import spec
from assets import ROBOT_XML, SCENE_XML, asset_path
from envs import AiboApproachBallEnv
from envs.evaluation import evaluation_seeds, run_episode
from fuzzy_agent.handcrafted import handcrafted_actor
from fuzzy_agent.policy import as_policy


def varied_poses(env: AiboApproachBallEnv, count: int, seed: int):  # noqa: ANN201
    """Ball near and far, straight ahead and to the side, obstacles, a few random commands."""
    rng = np.random.default_rng(seed)
    for index in range(count):
        distance = rng.uniform(0.12, 2.5) if index % 2 else rng.uniform(0.12, 0.6)
        bearing = rng.uniform(-0.6, 0.6) if index % 5 else rng.uniform(-np.pi, np.pi)
        env.reset(
            seed=index, options={"ball_xy": distance * np.array([np.cos(bearing), np.sin(bearing)])}
        )
        for _ in range(int(rng.integers(0, 4))):
            env.step(int(rng.integers(spec.N_COMMANDS)))
        mujoco.mj_kinematics(env.model, env.data)
        mujoco.mj_camlight(env.model, env.data)
        yield env.data


def test_broad_phase_never_changes_the_count() -> None:
    env = AiboApproachBallEnv(num_obstacles=3)
    visible = 0
    for data in varied_poses(env, 120, seed=3):
        fast = env.head.camera.observe(data)
        cast = env.head.camera.observe(data, force_cast=True)
        assert fast == cast
        visible += fast.visible
    assert visible > 40


@pytest.mark.render
def test_ray_cast_matches_segmentation_rendering() -> None:
    env = AiboApproachBallEnv(num_obstacles=3)
    renderer = mujoco.Renderer(env.model, height=60, width=88)
    renderer.enable_segmentation_rendering()
    ball = env.head.camera.ball_geom
    counts = []
    for data in varied_poses(env, 200, seed=0):
        view = env.head.camera.observe(data)
        renderer.update_scene(data, camera="head_camera")
        seg = renderer.render()
        rendered = int(((seg[..., 0] == ball) & (seg[..., 1] == mujoco.mjtObj.mjOBJ_GEOM)).sum())
        assert view.visible == (rendered > 0)
        if rendered:
            # Within 2 %; a ball of a few pixels may differ by one edge pixel.
            assert abs(view.pixels - rendered) <= max(0.02 * rendered, 1), (view.pixels, rendered)
            counts.append(rendered)
    renderer.close()
    assert len(counts) > 60 and min(counts) < 20 and max(counts) > 1500  # near and far balls


@pytest.mark.render
@pytest.mark.parametrize(
    ("camera", "shape"),
    [("overview", (120, 160, 3)), ("robot", (120, 176, 3)), ("side_by_side", (120, 336, 3))],
)
def test_rgb_rendering(camera: str, shape: tuple[int, int, int]) -> None:
    env = AiboApproachBallEnv(render_mode="rgb_array", render_camera=camera, width=160, height=120)
    env.reset(seed=0, options={"ball_xy": (0.6, 0.0)})
    frame = env.render()
    assert frame is not None and frame.shape == shape and frame.dtype == np.uint8
    assert frame.std() > 5  # an image, not a blank
    env.close()


@pytest.mark.render
def test_robot_view_shows_the_orange_ball() -> None:
    env = AiboApproachBallEnv(render_mode="rgb_array", render_camera="robot", height=60)
    _, info = env.reset(seed=0, options={"ball_xy": (0.4, 0.0)})
    image = env.render().astype(int)
    orange = (image[..., 0] > 150) & (image[..., 1] < 150) & (image[..., 2] < 80)
    assert abs(orange.sum() - info["ball_pixels"]) < 0.2 * info["ball_pixels"]
    env.close()


def test_render_without_mode_warns_and_returns_none() -> None:
    env = AiboApproachBallEnv()
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None


@pytest.fixture(scope="module")
def small_camera_scene(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The shipped scene with a 44 x 30 head camera (nothing else changed)."""
    folder = tmp_path_factory.mktemp("scene_44x30")
    for name in (SCENE_XML, ROBOT_XML):
        shutil.copy(asset_path(name), folder / name)
    robot = folder / ROBOT_XML
    text = robot.read_text()
    assert text.count('resolution="88 60"') == 1
    robot.write_text(text.replace('resolution="88 60"', 'resolution="44 30"'))
    return folder / SCENE_XML


def test_camera_resolution_comes_from_the_model(small_camera_scene: Path) -> None:
    pixels = 44 * 30
    small = AiboApproachBallEnv(xml_file=small_camera_scene)
    shipped = AiboApproachBallEnv()
    assert (small.head.camera.width, small.head.camera.height) == (44, 30)
    np.testing.assert_array_equal(small.observation_space.high, np.float32([1.6, pixels]))
    assert small.task.camera_pixels == pixels
    # The same task: the default goal is the same share of the image, and so its value.
    assert (shipped.goal_ball_pixels, small.goal_ball_pixels) == (1500, 375)
    assert small.goal_ball_pixels / pixels == shipped.goal_ball_pixels / spec.CAMERA_PIXELS
    assert small.task.goal_value == shipped.task.goal_value
    with pytest.raises(ValueError, match=f"goal_ball_pixels must be in 1..{pixels}, got 1500"):
        AiboApproachBallEnv(xml_file=small_camera_scene, goal_ball_pixels=1500)
    ratios = []
    for seed, bearing in enumerate((-0.3, 0.0, 0.3)):
        options = {"ball_xy": (0.8 * np.cos(bearing), 0.8 * np.sin(bearing))}
        small_obs, small_info = small.reset(seed=seed, options=options)
        shipped_obs, _ = shipped.reset(seed=seed, options=options)
        small_obs, reward, _, _, small_info = small.step(0)
        shipped_obs, *_ = shipped.step(0)
        assert small.observation_space.contains(small_obs) and 0 < small_obs[1] <= pixels
        assert reward == small_info["reward_ball_size"] == small_obs[1] / pixels
        ratios.append(shipped_obs[1] / small_obs[1])  # same scene, a quarter of the pixels
    np.testing.assert_allclose(ratios, 4.0, rtol=0.15)


def test_another_resolution_gives_the_same_task_to_the_handcrafted_controller(
    small_camera_scene: Path,
) -> None:
    """Its goal and its ball-size breakpoints are shares of the image: the same episodes."""
    small = TimeLimit(AiboApproachBallEnv(xml_file=small_camera_scene), spec.MAX_EPISODE_STEPS)
    shipped = TimeLimit(AiboApproachBallEnv(), spec.MAX_EPISODE_STEPS)
    small_actor, shipped_actor = handcrafted_actor(44 * 30), handcrafted_actor()
    assert shipped_actor == handcrafted_actor(spec.CAMERA_PIXELS)
    assert small_actor.inputs[1].maximum == 44 * 30 and small_actor != shipped_actor
    for seed in evaluation_seeds(4):
        on_small = run_episode(small, as_policy(small_actor), seed)
        on_shipped = run_episode(shipped, as_policy(shipped_actor), seed)
        assert on_small.success and on_shipped.success
        assert on_small.commands_to_ball == on_shipped.commands_to_ball


def test_head_reaims_only_while_locked_on_the_ball() -> None:
    env = AiboApproachBallEnv()
    head, data = env.head, env.data
    _, info = env.reset(seed=0, options={"ball_xy": (1.0, 0.3)})
    assert info["ball_visible"] and head.locked
    data.ctrl[head.pan_actuator] = 0.0  # knock the pan target off the ball
    head.reaim(data)  # projection alone re-centres it
    assert data.ctrl[head.pan_actuator] == pytest.approx(info["ball_bearing"], abs=0.1)
    # Hidden behind an obstacle: in the image by projection, but not seen, so not locked.
    hidden = AiboApproachBallEnv(num_obstacles=1)
    head, data = hidden.head, hidden.data
    for seed in range(20):
        _, info = hidden.reset(seed=seed, options={"ball_xy": (2.0, 0.0)})
        if not info["ball_visible"] and head.camera.locate(data) is not None:
            break
    assert not info["ball_visible"] and not head.locked
    data.ctrl[head.pan_actuator] = 0.3
    before = data.ctrl.copy()
    head.reaim(data)
    np.testing.assert_array_equal(data.ctrl, before)  # holds its angles


# -- the pixel count without OpenGL: geometry as the oracle ------------------------------
@pytest.fixture
def lone_ball_env() -> AiboApproachBallEnv:
    """The env with the ball parked far away: tests then float it in front of the camera.

    One per test, so that mutation testing sees each test construct the camera.
    """
    env = AiboApproachBallEnv()
    env.reset(seed=0, options={"ball_xy": (3.0, 3.0)})
    return env


def focal_from_model(model: mujoco.MjModel, camera: int) -> float:
    """Focal length (px) from the camera's fovy and image height, as a pinhole camera has it."""
    height = int(model.cam_resolution[camera][1])
    return 0.5 * height / np.tan(0.5 * np.radians(model.cam_fovy[camera]))


def float_ball(env: AiboApproachBallEnv, distance: float, u: float = 0.0, v: float = 0.0) -> None:
    """Put the ball's centre ``distance`` from the camera, along image direction (u, v)/f."""
    model, data, camera = env.model, env.data, env.head.camera.camera_id
    mujoco.mj_kinematics(model, data)
    mujoco.mj_camlight(model, data)
    local = np.array([u, v, -1.0]) / np.linalg.norm([u, v, -1.0])
    rot = data.cam_xmat[camera].reshape(3, 3)
    adr = env.field.ball_qpos_adr
    data.qpos[adr : adr + 3] = data.cam_xpos[camera] + distance * (rot @ local)
    mujoco.mj_kinematics(model, data)
    mujoco.mj_camlight(model, data)


def brute_force_count(env: AiboApproachBallEnv) -> int:
    """Pixels whose centre ray meets the ball: every pixel tested, no bounding box, no bisection."""
    model, data, camera = env.model, env.data, env.head.camera.camera_id
    width, height = (int(n) for n in model.cam_resolution[camera])
    focal = focal_from_model(model, camera)
    xs, ys = np.meshgrid(np.arange(width) + 0.5 - width / 2, np.arange(height) + 0.5 - height / 2)
    rays = np.stack([xs / focal, ys / focal, -np.ones_like(xs)], axis=-1)
    rays /= np.linalg.norm(rays, axis=-1, keepdims=True)
    rot = data.cam_xmat[camera].reshape(3, 3)
    ball = (data.geom_xpos[env.head.camera.ball_geom] - data.cam_xpos[camera]) @ rot
    distance = np.linalg.norm(ball)
    cos_angle = rays @ (ball / distance)
    radius = env.field.ball_radius
    return int(np.sum(cos_angle >= np.sqrt(1.0 - (radius / distance) ** 2)))


def band_disc_area(radius: float, half_height: float) -> float:
    """Area of a disc of ``radius`` (centred) inside the band |y| <= half_height."""
    y = min(radius, half_height)
    return 2.0 * (y * np.sqrt(radius**2 - y**2) + radius**2 * np.arcsin(y / radius))


# Ball distances (m) from the camera along its axis: far (a few pixels) to the image clipped.
AXIS_DISTANCES = (3.0, 1.0, 0.5, 0.3, 0.2, 0.15, 0.1)


@pytest.mark.parametrize("force_cast", [False, True])
def test_pixel_count_of_a_ball_straight_ahead_is_the_projected_disc(
    lone_ball_env: AiboApproachBallEnv, force_cast: bool
) -> None:
    """Straight ahead, the ball projects to a disc of radius R = f r / sqrt(D^2 - r^2) px.

    Each counted pixel's unit square lies inside the disc of radius R + sqrt(2)/2, and the
    counted squares cover the disc of radius R - sqrt(2)/2 (clipped by the image's rows
    when R exceeds half the height): those areas bound the count.
    """
    env = lone_ball_env
    camera = env.head.camera
    focal = focal_from_model(env.model, camera.camera_id)
    half_height = 0.5 * int(env.model.cam_resolution[camera.camera_id][1])
    radius, slack = env.field.ball_radius, np.sqrt(0.5)
    for distance in AXIS_DISTANCES:
        float_ball(env, distance)
        disc = focal * radius / np.sqrt(distance**2 - radius**2)
        count = camera.observe(env.data, force_cast=force_cast).pixels
        low = band_disc_area(disc - slack, half_height) if disc > slack else 0.0
        high = band_disc_area(disc + slack, half_height)
        assert low <= count <= high, (distance, count, low, high)
        assert count == brute_force_count(env), distance
    assert disc > half_height  # the nearest case is clipped by the image's top and bottom


def test_pixel_count_of_a_ball_filling_the_image(lone_ball_env: AiboApproachBallEnv) -> None:
    camera = lone_ball_env.head.camera
    float_ball(lone_ball_env, 0.06)  # disc radius ~67 px, beyond the image's corners (53 px)
    assert camera.observe(lone_ball_env.data).pixels == camera.pixels == spec.CAMERA_PIXELS
    float_ball(lone_ball_env, 0.5 * lone_ball_env.field.ball_radius)  # camera inside the ball
    assert not camera.observe(lone_ball_env.data).visible
    # Almost touching, 45 deg off axis: the ball's image reaches beyond 90 deg on one side.
    for u, v in [(0.0, 1.0), (0.0, -1.0), (1.0, 0.0), (-1.0, 0.0), (1.0, 1.0)]:
        float_ball(lone_ball_env, 1.06 * lone_ball_env.field.ball_radius, u=u, v=v)
        count = camera.observe(lone_ball_env.data).pixels
        assert count == brute_force_count(lone_ball_env) > 0.25 * camera.pixels, (u, v)


@pytest.mark.parametrize("side", [-1.0, 1.0])
def test_pixel_count_of_a_ball_cut_by_the_image_border(
    lone_ball_env: AiboApproachBallEnv, side: float
) -> None:
    """Centred on the left or right border, half the ball's (oblique) image is inside."""
    env = lone_ball_env
    camera = env.head.camera
    focal = focal_from_model(env.model, camera.camera_id)
    width = int(env.model.cam_resolution[camera.camera_id][0])
    u = side * 0.5 * width / focal
    float_ball(env, 0.5, u=u)
    count = camera.observe(env.data).pixels
    assert count == brute_force_count(env)
    # Off axis by alpha the image of a small sphere is the axial disc stretched by 1/cos^3.
    disc = focal * env.field.ball_radius / np.sqrt(0.5**2 - env.field.ball_radius**2)
    half_oblique = 0.5 * np.pi * disc**2 / np.cos(np.arctan(u)) ** 3
    assert count == pytest.approx(half_oblique, rel=0.1)
    # Centre outside the image by half the ball's angular radius: its near edge is inside.
    outside = np.tan(np.arctan(u) + side * 0.5 * np.arcsin(env.field.ball_radius / 0.5))
    float_ball(env, 0.5, u=outside)
    assert 0 < camera.observe(env.data).pixels == brute_force_count(env) < 0.5 * count


def test_pixel_count_matches_the_brute_force_count_anywhere_in_view(
    lone_ball_env: AiboApproachBallEnv,
) -> None:
    env = lone_ball_env
    camera = env.head.camera
    focal = focal_from_model(env.model, camera.camera_id)
    rng = np.random.default_rng(0)
    seen = 0
    for _ in range(60):
        u, v = rng.uniform(-0.7, 0.7), rng.uniform(-0.5, 0.5)  # a little beyond the borders
        float_ball(env, rng.uniform(0.08, 2.0), u=u, v=v)
        view = camera.observe(env.data)
        assert view.pixels == brute_force_count(env), (u, v)
        seen += view.visible
        disc = np.sqrt(view.pixels / np.pi) / focal  # its image's radius, over f
        if view.visible and abs(u) + disc < 0.25 and abs(v) + disc < 0.25:  # well inside
            # The mean offset is the ball's centre, up to the pixel grid.
            assert view.offset_x == pytest.approx(u, abs=0.01)
            assert view.offset_y == pytest.approx(v, abs=0.01)
    assert seen > 30


def test_broad_phase_never_changes_the_count_next_to_an_obstacle() -> None:
    """An obstacle near the camera-ball line, the camera even inside its bounding sphere."""
    env = AiboApproachBallEnv(num_obstacles=1)
    env.reset(seed=0, options={"ball_xy": (3.0, 3.0)})
    camera, model, data = env.head.camera, env.model, env.data
    obstacle = model.geom("obstacle_0").id
    mocap = env.field.obstacle_mocap[0]
    rng = np.random.default_rng(0)
    partial = hidden = camera_inside = beside = 0
    for _ in range(200):
        float_ball(env, rng.uniform(0.2, 1.5), u=rng.uniform(-0.5, 0.5), v=rng.uniform(-0.35, 0))
        eye, ball = data.cam_xpos[camera.camera_id].copy(), data.geom_xpos[camera.ball_geom]
        xy = eye[:2] + rng.uniform(0.0, 1.1) * (ball[:2] - eye[:2]) + rng.uniform(-0.15, 0.15, 2)
        data.mocap_pos[mocap] = [xy[0], xy[1], 0.0]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_camlight(model, data)
        count = camera.observe(data).pixels
        assert count == camera.observe(data, force_cast=True).pixels
        unoccluded = brute_force_count(env)
        if count < unoccluded:
            partial += count > 0
            hidden += count == 0
            to_obstacle = np.linalg.norm(data.geom_xpos[obstacle] - eye)
            camera_inside += to_obstacle <= model.geom_rbound[obstacle]
            # The obstacle's centre is no nearer than the ball's near side, yet it hides.
            beside += to_obstacle + model.geom_rbound[obstacle] >= np.linalg.norm(ball - eye)
    assert partial > 20 and hidden > 20 and camera_inside > 5 and beside > 5


def test_locate_projects_the_ball_centre(lone_ball_env: AiboApproachBallEnv) -> None:
    """Between frames the head follows the ball's projected centre (no rays, no occlusion)."""
    env = lone_ball_env
    camera = env.head.camera
    focal = focal_from_model(env.model, camera.camera_id)
    half_w, half_h = 0.5 * 88 / focal, 0.5 * 60 / focal
    for distance, u, v in [(0.5, 0.0, 0.0), (2.0, 0.3, -0.2), (0.3, -0.5, 0.3)]:
        float_ball(env, distance, u=u, v=v)
        assert camera.locate(env.data) == pytest.approx((u, v), abs=1e-9)
    for u, v in [
        (1.02 * half_w, 0.0),
        (-1.02 * half_w, 0.1),
        (0.0, 1.02 * half_h),
        (0.1, -1.02 * half_h),
    ]:
        float_ball(env, 1.0, u=u, v=v)  # centre just outside the image
        assert camera.locate(env.data) is None, (u, v)
        float_ball(env, 1.0, u=0.98 * u, v=0.98 * v)  # just inside
        assert camera.locate(env.data) == pytest.approx((0.98 * u, 0.98 * v), abs=1e-9)
    float_ball(env, -1.0)  # behind the camera
    assert camera.locate(env.data) is None


def test_tracker_gain_must_be_in_its_range() -> None:
    from envs.camera import HeadTracker

    for gain in (0.0, -0.5, 1.5):
        with pytest.raises(ValueError, match=rf"gain must be in \(0, 1\], got {gain}"):
            HeadTracker(gain)
    assert HeadTracker(1.0).gain == 1.0


def test_the_ball_must_be_a_sphere() -> None:
    from envs.camera import BallCamera

    model = AiboApproachBallEnv().model
    with pytest.raises(ValueError, match="ball geom 'obstacle_0' must be a sphere"):
        BallCamera(model, ball_geom="obstacle_0")


# Ball (distance, u, v) and obstacle (x, y) where the obstacle hides only the ball's rim
# and its centre lies outside the ball's viewing cone widened by its bounding sphere
# minus the ball's own angular radius: a broad phase with too narrow a cone misses it.
RIM_OCCLUSIONS = [
    ((0.518, 0.081, -0.316), (0.5764, 0.0614)),
    ((0.314, 0.299, -0.201), (0.1014, -0.0775)),
    ((0.513, 0.343, -0.332), (0.5448, -0.2518)),
]


def test_broad_phase_finds_an_obstacle_that_hides_only_the_ball_rim() -> None:
    env = AiboApproachBallEnv(num_obstacles=1)
    env.reset(seed=0, options={"ball_xy": (3.0, 3.0)})
    camera, model, data = env.head.camera, env.model, env.data
    for (distance, u, v), (x, y) in RIM_OCCLUSIONS:
        float_ball(env, distance, u=u, v=v)
        data.mocap_pos[env.field.obstacle_mocap[0]] = [x, y, 0.0]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_camlight(model, data)
        count = camera.observe(data).pixels
        assert 0 < count == camera.observe(data, force_cast=True).pixels
        assert count < brute_force_count(env)  # partly hidden
