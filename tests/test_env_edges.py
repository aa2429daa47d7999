"""The env's edges: stepping after the end, rendering without a display, tiny frames."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import envs
from aibo_common import spec
from aibo_common.task import ENDING_RULES
from envs import AiboApproachBallEnv
from envs.aibo_approach_ball_v0 import ResetNeededError
from envs.rendering import choose_headless_gl, display_unavailable_reason

NEAR_BALL = {"ball_xy": (0.45, 0.0)}  # straight ahead: reached in a few forward commands
ROOT = Path(__file__).resolve().parents[1]


def run_python(
    code: str, *, unset: tuple[str, ...] = (), **extra: str
) -> subprocess.CompletedProcess:
    """Run ``code`` in a fresh interpreter (a crash there cannot take pytest with it)."""
    environ = {k: v for k, v in os.environ.items() if k not in unset}
    environ.update(extra)
    environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), environ.get("PYTHONPATH")]))
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True, text=True, env=environ, cwd=ROOT, timeout=300,
    )  # fmt: skip


HEADLESS = ("DISPLAY", "WAYLAND_DISPLAY")
"""Unset in a subprocess, these make a Linux machine headless."""
linux_only = pytest.mark.skipif(
    not sys.platform.startswith("linux"), reason="a display is DISPLAY/WAYLAND_DISPLAY on Linux"
)


# -- stepping after the end ------------------------------------------------------------
def test_step_before_the_first_reset_is_refused() -> None:
    env = AiboApproachBallEnv()
    with pytest.raises(ResetNeededError, match=r"before reset\(\); call reset\(\)"):
        env.step(0)


@pytest.mark.parametrize(
    "ending", [e for e in spec.EPISODE_ENDINGS if ENDING_RULES[e].terminates_on_goal]
)
def test_step_after_reaching_the_ball_is_refused_until_reset(ending: str) -> None:
    env = AiboApproachBallEnv(episode_ending=ending)
    env.reset(seed=0, options=NEAR_BALL)
    for _ in range(40):
        _, _, terminated, _, _ = env.step(0)
        if terminated:
            break
    assert terminated
    # Before the fix a second step paid the absorbing bonus again and said terminated=False.
    with pytest.raises(ResetNeededError, match=r"terminated \(the ball was reached\).*reset\(\)"):
        env.step(0)
    env.reset(seed=1)
    assert env.step(0)[4]["commands"] == 1


def test_step_after_a_fall_is_refused_and_is_a_gymnasium_reset_needed() -> None:
    env = AiboApproachBallEnv(fall_tilt=0.01)  # any sway counts as a fall
    env.reset(seed=0)
    assert env.step(3)[2]
    with pytest.raises(gym.error.ResetNeeded, match="the robot fell"):
        env.step(3)
    with pytest.raises(RuntimeError):
        env.step(3)


def test_stepping_on_after_truncation_continues_the_episode() -> None:
    # Truncation is the TimeLimit's, not the task's: the state stays valid (documented).
    env = gym.make(envs.ENV_ID, max_episode_steps=2)
    env.reset(seed=0, options={"ball_xy": (-3.0, 0.0)})
    flags = [env.step(3)[3] for _ in range(3)]
    assert flags == [False, True, True]


def test_vector_envs_reset_terminated_episodes_for_you() -> None:
    from stable_baselines3.common.env_util import make_vec_env

    kwargs = {"fall_tilt": 0.01}  # every step terminates
    vec = gym.make_vec(envs.ENV_ID, num_envs=2, vectorization_mode="sync", **kwargs)
    vec.reset(seed=0)
    for _ in range(4):
        _, _, terminated, _, _ = vec.step(np.array([3, 4]))
    vec.close()
    sb3 = make_vec_env(envs.ENV_ID, n_envs=2, seed=0, env_kwargs=kwargs)
    sb3.reset()
    for _ in range(4):
        _, _, dones, _ = sb3.step(np.array([3, 4]))
        assert dones.all()
    sb3.close()


# -- rendering without a display ---------------------------------------------------------
def test_display_detection() -> None:
    assert display_unavailable_reason({}, "linux") == "neither DISPLAY nor WAYLAND_DISPLAY is set"
    assert display_unavailable_reason({"DISPLAY": ":0"}, "linux") is None
    assert display_unavailable_reason({"WAYLAND_DISPLAY": "wayland-0"}, "linux") is None
    reason = display_unavailable_reason({"DISPLAY": ":0", "MUJOCO_GL": "egl"}, "linux")
    assert reason is not None and "MUJOCO_GL=egl" in reason
    assert display_unavailable_reason({}, "darwin") is None


@linux_only
@pytest.mark.parametrize(
    ("environ", "expected"),
    [({"MUJOCO_GL": "glfw"}, "'glfw'"), ({"MUJOCO_GL": ""}, "''"), ({"DISPLAY": ":0"}, "None")],
)
def test_a_chosen_backend_or_a_display_is_left_alone(environ: dict, expected: str) -> None:
    result = run_python(
        "import os, sys, envs; print(repr(os.environ.get('MUJOCO_GL')), 'mujoco' in sys.modules)",
        unset=(*HEADLESS, "MUJOCO_GL"),
        **environ,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == [expected, "False"]  # import envs needs no MuJoCo


@linux_only
@pytest.mark.render  # needs libEGL, as MUJOCO_GL=egl does
def test_headless_choice_prefers_egl() -> None:
    environ: dict[str, str] = {}
    chosen = choose_headless_gl(environ, "linux", mujoco_imported=False)
    assert chosen == "egl" and environ == {"MUJOCO_GL": "egl"}  # libEGL is on this machine
    assert choose_headless_gl({}, "linux", mujoco_imported=True) is None  # too late
    assert choose_headless_gl({}, "win32", mujoco_imported=False) is None


@linux_only
def test_human_mode_without_a_display_is_a_python_error() -> None:
    result = run_python(
        """
        import envs
        try:
            envs.AiboApproachBallEnv(render_mode="human")
        except RuntimeError as error:
            print("refused:", error)
        """,
        unset=HEADLESS,
    )
    # Before the fix GLFW ended the process ("could not initialize GLFW", exit 1).
    assert result.returncode == 0, result.stderr
    assert "refused: render_mode='human' needs a display" in result.stdout
    assert "render_mode='rgb_array'" in result.stdout


@linux_only
@pytest.mark.render
def test_gymnasium_check_env_with_default_arguments_passes_headless() -> None:
    result = run_python(
        """
        import gymnasium as gym
        from gymnasium.utils.env_checker import check_env
        import envs
        env = gym.make(envs.ENV_ID)
        check_env(env.unwrapped)  # default arguments: every render mode it lists
        print("render modes here:", env.unwrapped.metadata["render_modes"])
        """,
        unset=(*HEADLESS, "MUJOCO_GL"),
    )
    assert result.returncode == 0, result.stderr
    assert "render modes here: ['rgb_array']" in result.stdout


@linux_only
@pytest.mark.render
def test_rgb_array_without_mujoco_gl_picks_a_headless_backend() -> None:
    result = run_python(
        """
        import os
        import envs
        env = envs.AiboApproachBallEnv(render_mode="rgb_array", width=64, height=120)
        env.reset(seed=0)
        frame = env.render()
        print(os.environ["MUJOCO_GL"], frame.shape, int(frame.std() > 5))
        """,
        unset=(*HEADLESS, "MUJOCO_GL"),
    )
    # Before the fix: mujoco.FatalError "an OpenGL platform library has not been loaded".
    assert result.returncode == 0, result.stderr
    backend, *rest = result.stdout.split()
    assert backend in ("egl", "osmesa") and " ".join(rest) == "(120, 240, 3) 1"


@linux_only
def test_rgb_array_without_a_context_names_mujoco_gl() -> None:
    # MuJoCo imported first, so its default (GLFW) back-end is fixed before envs can help.
    result = run_python(
        """
        import mujoco
        import envs
        env = envs.AiboApproachBallEnv(render_mode="rgb_array", width=64, height=48)
        env.reset(seed=0)
        try:
            env.render()
        except RuntimeError as error:
            print("refused:", error)
        """,
        unset=(*HEADLESS, "MUJOCO_GL"),
    )
    assert result.returncode == 0, result.stderr
    assert "refused: rgb_array rendering needs an OpenGL context" in result.stdout
    assert "MUJOCO_GL=egl" in result.stdout


# -- small frames ------------------------------------------------------------------------
@pytest.mark.render
@pytest.mark.parametrize("height", [16, 30, 59])
@pytest.mark.parametrize("camera", ["robot", "side_by_side"])
def test_robot_view_below_the_camera_height(camera: str, height: int) -> None:
    env = AiboApproachBallEnv(
        render_mode="rgb_array", render_camera=camera, width=64, height=height
    )
    env.reset(seed=0, options={"ball_xy": (0.4, 0.0)})
    frame = env.render()  # before the fix: "could not broadcast" for height < 60
    robot_width = round(88 * height / 60)
    width = robot_width if camera == "robot" else 64 + robot_width
    assert frame is not None and frame.shape == (height, width, 3)
    robot = frame[:, -robot_width:].astype(int)
    orange = (robot[..., 0] > 150) & (robot[..., 1] < 150) & (robot[..., 2] < 80)
    assert orange.any()  # the scaled-down image still shows the ball
    env.close()
