"""The ray-cast camera against MuJoCo's own segmentation rendering, and rendering itself."""

from __future__ import annotations

import shutil
from pathlib import Path

import mujoco
import numpy as np
import pytest

from assets import ROBOT_XML, SCENE_XML, asset_path
from envs import AiboApproachBallEnv, spec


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
    small = AiboApproachBallEnv(xml_file=small_camera_scene, goal_ball_pixels=pixels // 4)
    shipped = AiboApproachBallEnv()
    assert (small.head.camera.width, small.head.camera.height) == (44, 30)
    np.testing.assert_array_equal(small.observation_space.high, np.float32([1.6, pixels]))
    assert small.task.camera_pixels == pixels
    with pytest.raises(ValueError, match=f"goal_ball_pixels must be in 1..{pixels}, got 1500"):
        AiboApproachBallEnv(xml_file=small_camera_scene)  # the default goal does not fit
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
