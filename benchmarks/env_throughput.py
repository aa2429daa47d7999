"""How much the env costs beyond its physics, and how fast its camera is.

Measured side by side in one run, one process (one core) unless stated:

1. Commands per second through ``gym.make`` with a ball-chasing scripted policy (the ball
   in view most of the time: the camera's worst case) and with random commands.
2. MuJoCo physics steps per command, and the time of those ``mj_step`` calls alone
   (replaying the same seeded episodes with ``mj_step`` timed), so
   ``env time / raw physics time`` is the whole cost of gait, camera, tracking and API.
3. The ray-cast camera against MuJoCo's segmentation rendering of the same frames
   (needs an OpenGL context; without a display the env picks ``MUJOCO_GL=egl``;
   skipped with a note if none).
4. Throughput of 2 envs in an async vector env against 1.

Targets: env <= 1.15x raw physics; ray cast >= 5x faster than the segmentation render;
2 async envs >= 1.7x one on 2 cores.

    python benchmarks/env_throughput.py
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from collections.abc import Callable

import gymnasium as gym
import mujoco
import numpy as np

import envs
from aibo_common import spec
from envs import constants as C
from envs.scripted import greedy_policy

Policy = Callable[[np.ndarray, np.random.Generator], int]


def chase(observation: np.ndarray, rng: np.random.Generator) -> int:
    """The scripted ball chaser (keeps the ball in view: the camera's worst case)."""
    return greedy_policy(observation)


def random_commands(observation: np.ndarray, rng: np.random.Generator) -> int:
    """Uniformly random commands."""
    return int(rng.integers(spec.N_COMMANDS))


def run(env: gym.Env, policy: Policy, commands: int, seed: int) -> int:
    """Run ``commands`` commands in seeded episodes; returns how many ran."""
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    for _ in range(commands):
        obs, _, terminated, truncated, _ = env.step(policy(obs, rng))
        if terminated or truncated:
            obs, _ = env.reset()
    return commands


def time_env_and_physics(policy: Policy, commands: int, seed: int) -> tuple[float, float, float]:
    """Per command: seconds through gym.make, and in one instrumented run total and physics.

    The instrumented run times every ``mj_step`` call inside the env while timing the whole
    loop, so the ratio compares the two under the same machine load.
    """
    env = gym.make(spec.ENV_ID)
    run(env, policy, 20, seed)  # warm up
    start = time.perf_counter()
    run(env, policy, commands, seed)
    plain = (time.perf_counter() - start) / commands

    real_step = mujoco.mj_step
    physics = [0.0]

    def timed_step(model: mujoco.MjModel, data: mujoco.MjData, nstep: int = 1) -> None:
        begin = time.perf_counter()
        real_step(model, data, nstep)
        physics[0] += time.perf_counter() - begin

    mujoco.mj_step = timed_step  # the same episodes again, timing the physics inside
    try:
        start = time.perf_counter()
        run(env, policy, commands, seed)
        total = time.perf_counter() - start
    finally:
        mujoco.mj_step = real_step
    env.close()
    return plain, total / commands, physics[0] / commands


def time_camera(frames: int, seed: int) -> tuple[float, float | None]:
    """Seconds per frame: ray-cast ball count, and segmentation render (None without GL)."""
    env = envs.AiboApproachBallEnv(num_obstacles=2)
    rng = np.random.default_rng(seed)
    states = []
    for index in range(frames):
        distance = rng.uniform(0.15, 2.5)
        bearing = rng.uniform(-0.4, 0.4)
        env.reset(
            seed=index, options={"ball_xy": distance * np.array([np.cos(bearing), np.sin(bearing)])}
        )
        env.step(int(rng.integers(spec.N_COMMANDS)))
        states.append((env.data.qpos.copy(), env.data.mocap_pos.copy()))
    data = env.data

    def load(state: tuple[np.ndarray, np.ndarray]) -> None:
        data.qpos[:], data.mocap_pos[:] = state
        mujoco.mj_kinematics(env.model, data)
        mujoco.mj_camlight(env.model, data)

    cast = 0.0
    for state in states:
        load(state)
        begin = time.perf_counter()
        env.head.camera.observe(data)
        cast += time.perf_counter() - begin
    try:
        camera = env.head.camera
        renderer = mujoco.Renderer(env.model, height=camera.height, width=camera.width)
    except Exception as error:  # no OpenGL context on this machine
        print(f"  (segmentation render skipped: {error})")
        return cast / frames, None
    renderer.enable_segmentation_rendering()
    render = 0.0
    for state in states:
        load(state)
        begin = time.perf_counter()
        renderer.update_scene(data, camera=C.HEAD_CAMERA)
        seg = renderer.render()
        int((seg[..., 0] == env.head.camera.ball_geom).sum())
        render += time.perf_counter() - begin
    renderer.close()
    return cast / frames, render / frames


def time_vector(num_envs: int, commands: int, seed: int) -> float:
    """Commands per second (all envs together) of an async vector env."""
    vec = gym.make_vec(spec.ENV_ID, num_envs=num_envs, vectorization_mode="async")
    vec.reset(seed=seed)
    rng = np.random.default_rng(seed)
    for _ in range(10):
        vec.step(rng.integers(spec.N_COMMANDS, size=num_envs))
    steps = commands // num_envs
    start = time.perf_counter()
    for _ in range(steps):
        vec.step(rng.integers(spec.N_COMMANDS, size=num_envs))
    elapsed = time.perf_counter() - start
    vec.close()
    return steps * num_envs / elapsed


def main() -> None:
    """Print the figures and their ratios against the targets."""
    parser = argparse.ArgumentParser(description="env throughput benchmark")
    parser.add_argument("--commands", type=int, default=2000, help="commands per measurement")
    parser.add_argument("--frames", type=int, default=300, help="camera frames to time")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    print(f"machine: {platform.machine()} {os.cpu_count()} cores, {platform.python_version()}, "
          f"mujoco {mujoco.__version__}, {time.strftime('%Y-%m-%d %H:%M')}")  # fmt: skip
    env = envs.AiboApproachBallEnv()
    print(f"physics steps per command: {env._ticks_per_command * env._substeps} "
          f"(timestep {env.model.opt.timestep * 1e3:.1f} ms, command {env.dt:.2f} s)")  # fmt: skip
    for name, policy in (("ball chaser", chase), ("random", random_commands)):
        plain, total, physics = time_env_and_physics(policy, args.commands, args.seed)
        print(f"{name:>12}: {1 / plain:5.0f} commands/s through gym.make ({plain * 1e3:.3f} ms); "
              f"instrumented: env {total * 1e3:.3f} ms/command of which raw mj_step "
              f"{physics * 1e3:.3f} ms; env/physics = {total / physics:.3f} (target <= 1.15)")  # fmt: skip
    cast, render = time_camera(args.frames, args.seed)
    line = f"camera: ray cast {cast * 1e6:.0f} us/frame"
    if render is not None:
        line += f", segmentation render {render * 1e6:.0f} us/frame, speed-up {render / cast:.1f}x (target >= 5)"
    print(line)
    one = time_vector(1, args.commands // 2, args.seed)
    two = time_vector(2, args.commands, args.seed)
    print(f"async vector env: 1 env {one:.0f} commands/s, 2 envs {two:.0f} commands/s, "
          f"ratio {two / one:.2f} (target >= 1.7 on 2 cores)")  # fmt: skip


if __name__ == "__main__":
    main()
