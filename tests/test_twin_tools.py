"""The twin's command, benchmarks and example run (briefly) and produce what they promise."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from envs.kinematic import model as M

ROOT = Path(__file__).resolve().parents[1]


def _run(*args: str) -> str:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run(
        [sys.executable, *args], cwd=ROOT, env=env, capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_calibrate_quick_writes_a_loadable_file(tmp_path):
    out = tmp_path / "cal.json"
    stdout = _run("-m", "envs.kinematic.calibrate", "--quick", "--output", str(out))
    assert "wrote" in stdout
    cal = M.calibration_from_json(json.loads(out.read_text()))
    assert cal.meta["camera_fit"]["visibility_agreement"] > 0.9
    assert cal.gait_mean.shape == (5, 3) and cal.gait_mean[0, 0] == pytest.approx(0.08, abs=0.01)


def test_calibration_file_has_the_right_version():
    data = json.loads((ROOT / "envs" / "kinematic" / M.CALIBRATION_FILE).read_text())
    with pytest.raises(ValueError, match="version must be 1"):
        M.calibration_from_json({**data, "version": 2})


def test_throughput_benchmark_runs():
    stdout = _run("benchmarks/twin_throughput.py", "--quick", "--num-envs", "64")
    assert "native vector env, N = 64" in stdout and "bytes per env" in stdout


def test_transfer_benchmark_runs(tmp_path):
    stdout = _run(
        "benchmarks/twin_transfer.py", "--episodes", "2", "--no-ppo", "--out", str(tmp_path)
    )
    assert "| greedy |" in stdout
    assert (tmp_path / "twin_transfer.md").exists() and (
        tmp_path / "twin_transfer_pixels.png"
    ).exists()


def test_population_example_runs():
    stdout = _run("examples/twin_population.py", "--population", "3", "--episodes", "4")
    assert "3 controllers x 4 episodes" in stdout and "handcrafted" in stdout


def test_wheel_ships_the_twin_and_its_calibration(tmp_path):
    import zipfile

    command = [sys.executable, "-m", "pip", "--disable-pip-version-check", "--quiet", "wheel"]
    command += ["--no-deps", "--no-build-isolation", "-w", str(tmp_path), str(ROOT)]
    subprocess.run(command, check=True, capture_output=True, timeout=600)
    (wheel,) = tmp_path.glob("aibo_approach_ball-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    assert {"envs/kinematic/calibration_v1.json", "envs/kinematic/vector_env.py"} <= names
