"""A built wheel (not the checkout) carries the env and its model files."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHECK = """
import gymnasium as gym, envs, assets, fuzzy_agent, baselines
env = gym.make("AiboApproachBall-v0")
obs, info = env.reset(seed=0)
obs, reward, *_ = env.step(0)
print(envs.__file__)
print(assets.asset_path())
print(obs.shape, reward >= 0)
"""


def test_installed_wheel_makes_the_env_from_another_directory(tmp_path: Path) -> None:
    wheels, target, elsewhere = tmp_path / "wheels", tmp_path / "site", tmp_path / "elsewhere"
    elsewhere.mkdir()
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check", "--quiet"]
    subprocess.run(
        [*pip, "wheel", "--no-deps", "--no-build-isolation", "-w", str(wheels), str(ROOT)],
        check=True, capture_output=True, timeout=600,
    )  # fmt: skip
    (wheel,) = wheels.glob("aibo_approach_ball-*.whl")
    subprocess.run(
        [*pip, "install", "--no-deps", "--target", str(target), str(wheel)],
        check=True, capture_output=True, timeout=600,
    )  # fmt: skip
    env = {**os.environ, "PYTHONPATH": str(target)}
    result = subprocess.run(
        [sys.executable, "-c", CHECK], cwd=elsewhere, env=env,
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    module, scene, shape = result.stdout.strip().splitlines()[-3:]
    assert module.startswith(str(target)) and scene.startswith(str(target))
    assert scene.endswith("scene.xml") and shape == "(2,) True"
    assert (target / "assets" / "aibo.xml").is_file() and (target / "envs" / "py.typed").is_file()
