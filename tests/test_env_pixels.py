"""The pixel observation modes: the ray-cast ball mask, its Dict variant, the RGB view."""

from __future__ import annotations

import pickle
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
import pytest
import torch
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3 import PPO
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import envs
from aibo_common import spec
from baselines.sb3.extractors import SmallCNN, SmallCombinedExtractor, resolve_policy_kwargs
from envs import AiboApproachBallEnv
from envs.aibo_approach_ball_v0 import OBSERVATION_MODES
from envs.camera import BallCamera

ROOT = Path(__file__).resolve().parents[1]
# Ball ahead, within the camera's reach, so the mask is rarely blank.
AHEAD = {"ball_distance_range": (0.4, 1.5), "ball_bearing_range": (-0.6, 0.6)}


def image_of(observation: Any) -> np.ndarray:
    """The image of a "pixels" or "pixels_pan" observation."""
    return observation["image"] if isinstance(observation, dict) else observation


def masks_and_counts(mode: str, seeds: range, steps: int, **kwargs: Any):  # noqa: ANN201
    """(mask, ball_pixels) after each reset and command of seeded episodes."""
    env = gym.make(envs.ENV_ID, observation_mode=mode, **kwargs)
    rng = np.random.default_rng(0)
    for seed in seeds:
        observation, info = env.reset(seed=seed)
        yield image_of(observation), info["ball_pixels"]
        for _ in range(steps):
            observation, _, terminated, truncated, info = env.step(int(rng.integers(3)))
            yield image_of(observation), info["ball_pixels"]
            if terminated or truncated:
                break
    env.close()


@pytest.mark.parametrize("mode", ["pixels", "pixels_pan"])
def test_mask_count_equals_the_ball_pixels(mode: str) -> None:
    counts = []
    for mask, pixels in masks_and_counts(mode, range(4), 25, num_obstacles=3, **AHEAD):
        assert mask.shape == (spec.CAMERA_HEIGHT, spec.CAMERA_WIDTH, 1)
        assert mask.dtype == np.uint8 and set(np.unique(mask)) <= {0, 255}
        assert int(mask.sum()) // 255 == pixels
        counts.append(pixels)
    assert min(counts) == 0 and max(counts) > 500  # blank and large balls both checked


def test_mask_is_upright_and_not_mirrored() -> None:
    """The mask's centroid is where the camera says the ball is (x right, y up)."""
    env = AiboApproachBallEnv(observation_mode="pixels")
    camera = env.head.camera
    env.reset(seed=0, options={"ball_xy": (0.7, 0.0)})
    pan0, tilt0 = env.head.pan(env.data), env.head.tilt(env.data)  # aimed at the ball
    checked = 0
    for pan, tilt in ((0.15, 0.0), (-0.15, 0.0), (0.0, 0.12), (0.0, -0.12)):
        env.data.qpos[env.head.pan_qpos_adr] = pan0 + pan
        env.data.qpos[env.head.tilt_qpos_adr] = tilt0 + tilt
        mujoco.mj_kinematics(env.model, env.data)
        mujoco.mj_camlight(env.model, env.data)
        mask = np.zeros((camera.height, camera.width), dtype=np.uint8)
        view = camera.observe(env.data, mask=mask)
        rows, cols = np.nonzero(mask)
        assert view.visible and rows.size == view.pixels
        centre_x = float(np.mean(cols + 0.5 - 0.5 * camera.width)) / camera.focal
        centre_y = float(np.mean(0.5 * camera.height - rows - 0.5)) / camera.focal
        assert centre_x == pytest.approx(view.offset_x, abs=1e-9)
        assert centre_y == pytest.approx(view.offset_y, abs=1e-9)
        checked += abs(view.offset_x) > 0.05 or abs(view.offset_y) > 0.05
    assert checked == 4  # the ball was off centre each time


def test_mask_with_broad_phase_equals_the_fully_cast_mask() -> None:
    """Also where an obstacle hides part of the ball (rays cast through the scene)."""
    env = AiboApproachBallEnv(num_obstacles=1, observation_mode="pixels")
    camera = env.head.camera
    unoccluded = BallCamera(env.model, occluder_groups=())
    fast, cast = (np.zeros((camera.height, camera.width), dtype=np.uint8) for _ in range(2))
    env.reset(seed=0, options={"ball_xy": (1.0, 0.0)})
    partly_hidden = 0
    for lateral in np.linspace(-0.3, 0.3, 13):  # an obstacle slid across the line of sight
        env.field.place_obstacles(env.data, np.array([[0.6, lateral]]))
        mujoco.mj_kinematics(env.model, env.data)
        camera.observe(env.data, mask=fast)
        view = camera.observe(env.data, force_cast=True, mask=cast)
        np.testing.assert_array_equal(fast, cast)
        assert int(cast.sum()) // 255 == view.pixels
        partly_hidden += 0 < view.pixels < unoccluded.observe(env.data).pixels
    assert partly_hidden >= 2


def test_mask_refuses_a_wrong_buffer() -> None:
    env = AiboApproachBallEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"mask must be a uint8 array of shape \(60, 88\)"):
        env.head.camera.observe(env.data, mask=np.zeros((88, 60), dtype=np.uint8))


def test_episodes_are_the_same_in_every_mask_mode() -> None:
    """Same seeds and commands: same rewards, endings and info; the state is the mask's."""
    runs: dict[str, list[tuple[Any, ...]]] = {}
    for mode in ("state", "pixels", "pixels_pan"):
        env = gym.make(envs.ENV_ID, observation_mode=mode, **AHEAD)
        rng = np.random.default_rng(1)
        rows: list[tuple[Any, ...]] = []
        for seed in range(3):
            observation, info = env.reset(seed=seed)
            for _ in range(30):
                observation, reward, terminated, truncated, info = env.step(int(rng.integers(5)))
                info = {k: v for k, v in info.items()}
                rows.append((reward, terminated, truncated, info, observation))
                if terminated or truncated:
                    break
        runs[mode] = rows
        env.close()
    assert len(runs["state"]) == len(runs["pixels"]) == len(runs["pixels_pan"])
    assert sum(row[0] for row in runs["state"]) > 1.0  # the ball was seen
    for state, pixels, both in zip(runs["state"], runs["pixels"], runs["pixels_pan"]):
        assert state[:4] == pixels[:4] == both[:4]
        theta, d = state[4]
        assert int(pixels[4].sum()) // 255 == d
        np.testing.assert_array_equal(pixels[4], both[4]["image"])
        assert both[4]["pan"][0] == theta


def test_state_mode_is_the_default_and_unchanged() -> None:
    env = AiboApproachBallEnv()
    assert env.observation_mode == "state"
    assert env.observation_space == AiboApproachBallEnv(observation_mode="state").observation_space
    assert env.observation_space.shape == (len(spec.OBSERVATION_NAMES),)


@pytest.mark.parametrize("bad", ["image", "", None, 1])
def test_unknown_observation_mode_is_refused(bad: object) -> None:
    expected = re.escape(f"observation_mode must be one of {OBSERVATION_MODES}, got {bad!r}")
    with pytest.raises(ValueError, match=expected):
        AiboApproachBallEnv(observation_mode=bad)  # type: ignore[arg-type]


@pytest.mark.parametrize("mode", ["pixels", "pixels_pan"])
def test_pixel_modes_pass_both_env_checkers(mode: str) -> None:
    gym_check_env(AiboApproachBallEnv(observation_mode=mode), skip_render_check=True)
    sb3_check_env(AiboApproachBallEnv(observation_mode=mode), warn=True)
    gym_check_env(gym.make(envs.ENV_ID, observation_mode=mode).unwrapped)


@pytest.mark.render
def test_rgb_mode_is_the_head_camera_image() -> None:
    env = AiboApproachBallEnv(observation_mode="rgb")
    observation, info = env.reset(seed=0, options={"ball_xy": (0.4, 0.0)})
    assert env.observation_space.contains(observation)
    assert observation.shape == (spec.CAMERA_HEIGHT, spec.CAMERA_WIDTH, 3)
    image = observation.astype(int)
    orange = (image[..., 0] > 150) & (image[..., 1] < 150) & (image[..., 2] < 80)
    assert abs(orange.sum() - info["ball_pixels"]) < 0.2 * info["ball_pixels"]
    gym_check_env(env, skip_render_check=True)
    sb3_check_env(AiboApproachBallEnv(observation_mode="rgb"), warn=True)
    env.close()


def test_small_cnn_features_for_the_camera_image() -> None:
    image = gym.spaces.Box(0, 255, (1, spec.CAMERA_HEIGHT, spec.CAMERA_WIDTH), dtype=np.uint8)
    extractor = SmallCNN(image, features_dim=32)
    features = extractor(torch.zeros((2, *image.shape)))
    assert features.shape == (2, 32)
    space = gym.spaces.Dict({"image": image, "pan": gym.spaces.Box(-1.6, 1.6, (1,))})
    combined = SmallCombinedExtractor(space, cnn_output_dim=16)
    assert combined.features_dim == 17
    out = combined({"image": torch.zeros((3, *image.shape)), "pan": torch.ones((3, 1))})
    assert out.shape == (3, 17) and torch.all(out[:, -1] == 1)


def test_resolve_policy_kwargs_imports_the_extractor() -> None:
    resolved = resolve_policy_kwargs(
        {"features_extractor_class": "baselines.sb3.extractors.SmallCNN"}
    )
    assert resolved["features_extractor_class"] is SmallCNN
    with pytest.raises(ValueError, match="must be a dotted path, got 'SmallCNN'"):
        resolve_policy_kwargs({"features_extractor_class": "SmallCNN"})


def test_ppo_multi_input_policy_trains_on_pixels_pan() -> None:
    env = AiboApproachBallEnv(observation_mode="pixels_pan")
    kwargs = {"features_extractor_class": SmallCombinedExtractor}
    model = PPO(
        "MultiInputPolicy", env, n_steps=64, batch_size=32, n_epochs=1, seed=0,
        policy_kwargs=kwargs, device="cpu",
    )  # fmt: skip
    model.learn(total_timesteps=64)
    observation, _ = env.reset(seed=1)
    action, _ = model.predict(observation, deterministic=True)
    assert 0 <= int(action) < spec.N_COMMANDS


@pytest.mark.slow
def test_ppo_pixels_example_trains_and_evaluates(tmp_path: Path) -> None:
    """The documented command, with a CI-sized budget (a few hundred steps)."""
    result = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "ppo_pixels.py"),
         "--timesteps", "256", "--episodes", "2"],
        capture_output=True, text=True, cwd=tmp_path, timeout=300,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "trained 256 steps (seed 0)" in result.stdout
    assert "held-out 2 episodes: success" in result.stdout


def test_pixel_mode_survives_pickling() -> None:
    """EzPickle records observation_mode (vector envs and SB3 copy envs this way)."""
    env = pickle.loads(pickle.dumps(AiboApproachBallEnv(observation_mode="pixels_pan")))
    assert env.observation_mode == "pixels_pan"
    assert isinstance(env.observation_space, gym.spaces.Dict)


def test_image_spaces_have_the_cameras_shape_and_hold_the_observations() -> None:
    """GL-free (no reset in rgb mode): 1 channel for the masks, 3 for the colour image."""
    assert AiboApproachBallEnv(observation_mode="rgb").observation_space.shape == (60, 88, 3)
    for mode in ("pixels", "pixels_pan"):
        env = AiboApproachBallEnv(observation_mode=mode)
        observation, _ = env.reset(seed=0, options={"ball_xy": (0.6, 0.0)})
        image_space = env.observation_space if mode == "pixels" else env.observation_space["image"]
        assert image_space.shape == (60, 88, 1) and image_space.dtype == np.uint8
        assert (image_space.low.min(), image_space.high.max()) == (0, 255)
        assert env.observation_space.contains(observation), mode
        env.close()
