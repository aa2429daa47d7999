"""Commands per second of the kinematic twin against the MuJoCo env, in one run, one core.

1. MuJoCo ``AiboApproachBall-v0`` through ``gym.make``, random commands.
2. The twin through ``gym.make`` (the single env), random commands.
3. The twin's native vector env, ``num_envs`` envs (default 4096), random commands.

Prints commands per second of CPU time (``time.process_time``: on a shared machine the
wall clock also counts other processes' turns; the wall-clock rates are printed too),
the ratios to MuJoCo, the twin's state memory per env, and the CPU time of the twin's
first reset and step in the process (its kernel compiled by numba, or loaded from
numba's cache; a fresh ``NUMBA_CACHE_DIR`` forces the compile).
Targets (issue 12): batch >= 1,000,000 commands/s and >= 2000x MuJoCo; single >= 30x.

    python benchmarks/twin_throughput.py                    # about 30 s
    python benchmarks/twin_throughput.py --quick            # a smoke run
    NUMBA_CACHE_DIR=$(mktemp -d) python benchmarks/twin_throughput.py --quick  # compile time
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import envs


class Clock:
    """CPU and wall time of a block."""

    def __enter__(self) -> Clock:
        self.cpu, self.wall = time.process_time(), time.perf_counter()
        return self

    def __exit__(self, *exc: object) -> None:
        self.cpu = time.process_time() - self.cpu
        self.wall = time.perf_counter() - self.wall


def first_use() -> tuple[float, str]:
    """CPU seconds of the twin's first reset and step in this process, and what they did."""
    from envs.kinematic import kernel

    with Clock() as clock:
        env = gym.make(envs.KINEMATIC_ENV_ID)
        env.reset(seed=0)
        env.step(0)
    env.close()
    loaded = sum(kernel.step_rows.stats.cache_hits.values())  # type: ignore[attr-defined]
    return clock.cpu, "kernel loaded from numba's cache" if loaded else "kernel compiled"


def single_rate(env_id: str, commands: int, seed: int = 0) -> tuple[float, float]:
    """Commands per CPU second and per wall second of one env made with ``gym.make``."""
    env = gym.make(env_id)
    rng = np.random.default_rng(seed)
    actions = rng.integers(0, 5, size=commands)
    env.reset(seed=seed)
    with Clock() as clock:
        for action in actions:
            _, _, terminated, truncated, _ = env.step(int(action))
            if terminated or truncated:
                env.reset()
    env.close()
    return commands / clock.cpu, commands / clock.wall


def batch_rate(num_envs: int, steps: int, seed: int = 0) -> tuple[float, float, float]:
    """Commands per CPU and per wall second of the native vector env; state bytes per env."""
    vec = gym.make_vec(
        envs.KINEMATIC_ENV_ID, num_envs=num_envs, vectorization_mode="vector_entry_point"
    )
    vec.reset(seed=seed)
    actions = np.random.default_rng(seed).integers(0, 5, size=(steps, num_envs))
    vec.step(actions[0])  # warm-up
    with Clock() as clock:
        for row in actions:
            vec.step(row)
    state = vec.unwrapped.batch.state_bytes()  # type: ignore[attr-defined]
    vec.close()
    done = steps * num_envs
    return done / clock.cpu, done / clock.wall, state / num_envs


def cpu_model() -> str:
    """The CPU's model name (Linux), else the platform's machine type."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.machine()


def main(argv: list[str] | None = None) -> None:
    """Run the three measurements and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--num-envs", type=int, default=4096, help="batch size")
    parser.add_argument("--quick", action="store_true", help="tiny sample (smoke test)")
    args = parser.parse_args(argv)
    mujoco_cmds, twin_cmds, steps = (40, 400, 3) if args.quick else (1500, 30000, 60)
    first_cpu, first_what = first_use()  # before anything else runs the kernel
    mujoco, mujoco_wall = single_rate(envs.ENV_ID, mujoco_cmds)
    single, single_wall = single_rate(envs.KINEMATIC_ENV_ID, twin_cmds)
    batch, batch_wall, bytes_per_env = batch_rate(args.num_envs, steps)
    print(f"machine: {cpu_model()}, {os.cpu_count()} cores, "
          f"python {platform.python_version()}, numpy {np.__version__}")  # fmt: skip
    print(f"load average: {os.getloadavg()[0]:.1f}")
    print("| env | commands per CPU s | x MuJoCo | commands per wall s | x MuJoCo |")
    print("|---|---|---|---|---|")
    rows = [
        ("MuJoCo AiboApproachBall-v0 (gym.make)", mujoco, mujoco_wall),
        ("twin, gym.make (single env)", single, single_wall),
        (f"twin, native vector env, N = {args.num_envs}", batch, batch_wall),
    ]
    for name, cpu, wall in rows:
        print(
            f"| {name} | {cpu:,.0f} | {cpu / mujoco:,.0f} | {wall:,.0f} | {wall / mujoco_wall:,.0f} |"
        )
    print(f"twin state memory: {bytes_per_env:,.0f} bytes per env")
    print(f"twin's first reset and step: {first_cpu:.2f} CPU s ({first_what})")


if __name__ == "__main__":
    main()
