"""Every env example runs (briefly) as a user would run it."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run_example(
    name: str, *args: str, cwd: Path, unset: tuple[str, ...] = (), stderr: bool = False
) -> str:
    """The example's standard output (and its standard error after it, with ``stderr``)."""
    environ = {k: v for k, v in os.environ.items() if k not in unset}
    result = subprocess.run(
        [sys.executable, str(EXAMPLES / name), *args],
        capture_output=True, text=True, cwd=cwd, timeout=300, env=environ,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    return result.stdout + (result.stderr if stderr else "")


def test_minimal_loop(tmp_path: Path) -> None:
    out = run_example("minimal_loop.py", "--steps", "5", cwd=tmp_path)
    assert "5 commands, return" in out


def test_scripted_demo_reaches_the_ball(tmp_path: Path) -> None:
    out = run_example("scripted_demo.py", "--seed", "3", cwd=tmp_path)
    assert "reached the ball after" in out
    assert "forward" in out  # narrated command by command


@pytest.mark.render
def test_record_video_writes_a_gif(tmp_path: Path) -> None:
    target = tmp_path / "clip.gif"
    # As documented: no MUJOCO_GL and no display needed (the env picks a headless GL).
    out = run_example(
        "record_video.py", "--output", str(target), "--max-commands", "2", "--fps", "4",
        "--width", "160", "--height", "120", cwd=tmp_path,
        unset=("MUJOCO_GL", "DISPLAY", "WAYLAND_DISPLAY"), stderr=True,
    )  # fmt: skip
    assert "wrote" in out and target.stat().st_size > 1000
    # Progress in a log: plain lines (no carriage returns), the commands and frames
    # counted, then a line before the encoding.
    assert "\r" not in out and "encoding " in out
    assert "recording: 100% | " in out and "2 commands, " in out
    import imageio.v2 as imageio

    frames = imageio.mimread(target)
    assert len(frames) >= 4 and frames[0].shape[:2] == (120, 160 + 176)
    assert any((a != b).any() for a, b in zip(frames, frames[1:]))  # the robot moved
    assert not list(tmp_path.glob(".clip*"))  # written atomically, no temporary left


def test_record_video_rejects_a_bad_suffix(tmp_path: Path) -> None:
    result = subprocess.run(
        [sys.executable, str(EXAMPLES / "record_video.py"), "--output", "clip.avi"],
        capture_output=True, text=True, cwd=tmp_path,
    )  # fmt: skip
    assert result.returncode != 0 and "--output must end in .mp4 or .gif" in result.stderr


def test_env_benchmark_prints_every_figure(tmp_path: Path) -> None:
    script = EXAMPLES.parent / "benchmarks" / "env_throughput.py"
    result = subprocess.run(
        [sys.executable, str(script), "--commands", "40", "--frames", "4"],
        capture_output=True, text=True, cwd=tmp_path, timeout=300,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    for figure in ("commands/s through gym.make", "env/physics =", "ray cast", "async vector env"):
        assert figure in result.stdout


@pytest.mark.slow
def test_fuzzy_learner_example_trains_and_evaluates(tmp_path: Path) -> None:
    out = run_example("train_fuzzy_ahc.py", str(tmp_path / "ahc"), cwd=tmp_path)
    assert "generations" in out and "success_rate" in out
    assert (tmp_path / "ahc" / "actor.json").is_file()


def test_memory_observation_example_reports_sightings(tmp_path: Path) -> None:
    out = run_example("memory_observation.py", "--episodes", "2", "--show", "3",
                      "--env-id", "AiboApproachBallKinematic-v0", cwd=tmp_path)  # fmt: skip
    assert "episode 0 command 0: theta 0, d 0, seen_theta 0, seen_d 0" in out
    assert "mean commands to the first sighting:" in out
    assert "out of view after the first sighting: mean" in out
