"""The twin's command, benchmarks and example run (briefly) and produce what they promise."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from aibo_common import spec
from envs.kinematic import model as M

ROOT = Path(__file__).resolve().parents[1]


def _run(*args: str) -> str:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run(
        [sys.executable, *args], cwd=ROOT, env=env, capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


@pytest.mark.slow
def test_calibrate_quick_writes_a_loadable_file(tmp_path):
    out = tmp_path / "cal.json"
    stdout = _run("-m", "envs.kinematic.calibrate", "--quick", "--output", str(out))
    assert "wrote" in stdout
    cal = M.calibration_from_json(json.loads(out.read_text()))
    assert cal.meta["camera_fit"]["visibility_agreement"] > 0.9
    assert cal.gait_mean.shape == (spec.N_COMMANDS, 3)
    assert cal.gait_mean[spec.FORWARD, 0] == pytest.approx(0.08, abs=0.01)
    assert cal.measured_on == M.MeasuredOn.current()  # what it was measured on, recorded


def test_calibration_file_has_the_right_version():
    data = json.loads((ROOT / "envs" / "kinematic" / M.CALIBRATION_FILE).read_text())
    assert data["version"] == M.CALIBRATION_VERSION
    with pytest.raises(ValueError, match=f"version must be {M.CALIBRATION_VERSION}, got 3"):
        M.calibration_from_json({**data, "version": 3})


def test_throughput_benchmark_runs():
    stdout = _run("benchmarks/twin_throughput.py", "--quick", "--num-envs", "64")
    assert "native vector env, N = 64" in stdout and "bytes per env" in stdout


def test_transfer_benchmark_runs(tmp_path):
    stdout = _run(
        "benchmarks/twin_transfer.py", "--episodes", "2", "--no-learners", "--out", str(tmp_path)
    )
    assert "| greedy |" in stdout
    assert (tmp_path / "twin_transfer.md").exists() and (
        tmp_path / "twin_transfer_pixels.png"
    ).exists()


def test_goal_fall_benchmark_runs_and_v0_v1_agree() -> None:
    stdout = _run("benchmarks/twin_goal_fall.py", "--episodes", "30", "--num-obstacles", "1")
    assert "30 episodes per policy" in stdout and "DISAGREE" not in stdout
    rows = [line for line in stdout.splitlines() if line.startswith(("| handcrafted", "| random"))]
    assert len(rows) == 2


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
    assert {f"envs/kinematic/{M.CALIBRATION_FILE}", "envs/kinematic/vector_env.py"} <= names


def test_finetune_table_by_hand() -> None:
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        from twin_finetune import SeedFigures, table
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))

    def run(agent: str, seed: int, steps: int | None, pretrain: int = 0) -> SeedFigures:
        return SeedFigures(agent, seed, steps, pretrain, 1.0 if steps is not None else 0.5, 26.0)

    figures = [run("ppo", 0, 2048), run("ppo", 1, 4096), run("ppo", 2, None),
               run("ppo_twin", 1, 1024, 30_000), run("ppo_twin", 0, 0, 30_000),
               run("ppo_twin", 2, 512, 31_000)]  # fmt: skip
    text = table(figures, ("ppo", "ppo_twin"))
    # Medians: ppo (2048, 4096, never) -> 4096; ppo_twin (0, 512, 1024) -> 512; 8x.
    assert "| ppo | 2048 / 4096 / never | 4096 | 0 | 83.3 % | 26.00 |" in text
    assert "| ppo_twin | 0 / 1024 / 512 | 512 | 30333 | 100.0 % | 26.00 |" in text
    assert "median ppo / median ppo_twin: 8.0x (target >= 5x: met)" in text
    slower = [run("ppo", 0, 2048), run("ppo_twin", 0, 1024, 30_000)]
    assert "2.0x (target >= 5x: not met)" in table(slower, ("ppo", "ppo_twin"))
    at_once = [run("ppo", 0, 2048), run("ppo_twin", 0, 0, 30_000)]
    assert "unbounded" in table(at_once, ("ppo", "ppo_twin"))


@pytest.mark.slow
def test_finetune_benchmark_runs_the_comparison(tmp_path: Path) -> None:
    stdout = _run("benchmarks/twin_finetune.py", "--preset", "micro", "--agents", "ppo",
                  "ppo_twin", "--output-dir", str(tmp_path), "--workers", "1")  # fmt: skip
    assert "| ppo_twin | " in stdout and "| 4096 |" in stdout  # the micro pre-training budget
    assert "Pre-training env steps" in (tmp_path / "summary.md").read_text()
