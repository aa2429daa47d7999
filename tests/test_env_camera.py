"""The ray-cast camera against MuJoCo's own segmentation rendering, and rendering itself."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from envs import AiboApproachBallEnv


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
            env.step(int(rng.integers(5)))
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
