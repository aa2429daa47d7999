"""The built wheel, installed into a fresh virtual environment outside the checkout.

The fresh environment sees the project's dependencies (through a ``.pth`` line naming
this interpreter's site-packages) but not the editable install of the checkout: a
``.pth`` file inside a directory added that way is not executed, so the editable
finder never runs and every project module must come from the wheel.
"""

from __future__ import annotations

import json
import os
import shutil
import site
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("aibo_common", "envs", "fuzzy_agent", "baselines", "assets", "course")
"""The distribution's top-level packages (pyproject's ``[tool.setuptools] packages``)."""
BUILD_LEFTOVERS = (
    ".git",
    ".venv",
    "build",
    "dist",
    "*.egg-info",
    "__pycache__",
    "results",
    "runs",
    "site",
)

CHECK = """
import importlib, json, sys
import gymnasium as gym
import envs, assets, fuzzy_agent, baselines
from envs.evaluation import evaluate_policy
from fuzzy_agent import handcrafted_actor
from fuzzy_agent.learner import as_policy
env = gym.make("AiboApproachBall-v0")
obs, info = env.reset(seed=0)
obs, reward, *_ = env.step(0)
result = evaluate_policy(as_policy(handcrafted_actor()), n_episodes=2)
twin = gym.make("AiboApproachBallKinematic-v0")  # its compiled kernel (numba) runs too
twin.reset(seed=0)
twin_obs, *_ = twin.step(0)
print(json.dumps({
    "files": {name: importlib.import_module(name).__file__ for name in sys.argv[1:]},
    "scene": str(assets.asset_path()),
    "shape": list(obs.shape),
    "twin_shape": list(twin_obs.shape),
    "success_rate": result.success_rate,
}))
"""


def _package_files(package: str) -> list[str]:
    """Every file of ``package`` in the checkout that the wheel must carry."""
    folder = ROOT / package
    return sorted(
        str(path.relative_to(ROOT))
        for path in folder.rglob("*")
        if path.is_file() and "__pycache__" not in path.parts and path.suffix != ".pyc"
    )


@pytest.fixture(scope="module")
def fresh_venv(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A new venv outside the checkout with the wheel installed and the deps visible."""
    base = tmp_path_factory.mktemp("packaging")
    source, wheels, venv = base / "source", base / "wheels", base / "venv"
    # A clean copy: setuptools would otherwise reuse a stale build/ folder of the checkout.
    shutil.copytree(ROOT, source, ignore=shutil.ignore_patterns(*BUILD_LEFTOVERS))
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check", "--quiet"]
    subprocess.run(
        [*pip, "wheel", "--no-deps", "--no-build-isolation", "-w", str(wheels), str(source)],
        check=True, capture_output=True, timeout=600,
    )  # fmt: skip
    (wheel,) = wheels.glob("aibo_approach_ball-*.whl")
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    purelib = Path(sysconfig.get_path("purelib", vars={"base": str(venv), "platbase": str(venv)}))
    (purelib / "project-deps.pth").write_text("\n".join(site.getsitepackages()) + "\n")
    subprocess.run(
        [*pip, "install", "--no-deps", "--target", str(purelib), str(wheel)],
        check=True, capture_output=True, timeout=600,
    )  # fmt: skip
    return venv


def test_wheel_carries_every_package_file(fresh_venv: Path) -> None:
    purelib = Path(
        sysconfig.get_path("purelib", vars={"base": str(fresh_venv), "platbase": str(fresh_venv)})
    )
    missing = [
        name
        for package in PACKAGES
        for name in _package_files(package)
        if not (purelib / name).is_file()
    ]
    assert not missing, f"files of the checkout missing from the wheel: {missing}"
    assert (purelib / "baselines" / "sb3" / "ppo.yml").is_file()  # data files, not only modules
    # The reference solutions stay with the teacher: no solution, model or answer in the wheel.
    assert (ROOT / "teacher" / "solutions" / "a4" / "models" / "absorbing.zip").is_file()
    assert not (purelib / "teacher").exists() and not (purelib / "course" / "solutions").exists()
    assert not list(purelib.rglob("*.zip")) and not list(purelib.rglob("actor.json"))


def test_installed_wheel_runs_the_env_and_the_controller_from_elsewhere(
    fresh_venv: Path, tmp_path: Path
) -> None:
    python = fresh_venv / "bin" / "python"
    env = {key: value for key, value in os.environ.items() if key != "PYTHONPATH"}
    result = subprocess.run(
        [str(python), "-c", CHECK, *PACKAGES], cwd=tmp_path, env=env,
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout.strip().splitlines()[-1])
    for name, module_file in report["files"].items():
        assert module_file.startswith(str(fresh_venv)), f"{name} imported from {module_file}"
    assert report["scene"].startswith(str(fresh_venv)) and report["scene"].endswith("scene.xml")
    assert report["shape"] == [2] and report["twin_shape"] == [2]
    assert report["success_rate"] == 1.0  # the handcrafted controller reaches the ball


def test_wheel_declares_the_compiled_kernels_dependency(fresh_venv: Path) -> None:
    purelib = Path(
        sysconfig.get_path("purelib", vars={"base": str(fresh_venv), "platbase": str(fresh_venv)})
    )
    (metadata,) = purelib.glob("aibo_approach_ball-*.dist-info/METADATA")
    requires = [
        line for line in metadata.read_text().splitlines() if line.startswith("Requires-Dist:")
    ]
    # The twin's kernel imports numba: a required dependency, not an extra.
    assert any(line.split()[1].startswith("numba") and "extra ==" not in line for line in requires)
