"""Soak test of the MuJoCo env: many commands under randomised dynamics and obstacles.

Runs ``--commands`` commands of ``AiboApproachBall-v0`` with randomised dynamics and
``--obstacles`` obstacles, a seeded mix of the greedy script and random commands (so the
robot both walks up to balls and blunders into walls and obstacles), resetting whenever an
episode ends, and counts:

- commands, episodes, successes, falls, time-limit truncations;
- non-finite numbers anywhere in the observation, the reward or the simulation state
  (``qpos``, ``qvel``, ``qacc``);
- MuJoCo warnings (``data.warning``: instability, contact or constraint overflow, bad
  ``qacc``), summed over the episodes (``reset()`` clears MuJoCo's counters, so each
  episode's are added before it);
- the largest torso tilt of a step that did not end in a fall.

Then it checks determinism on the first ``--check-commands`` commands: a digest of every
observation and reward of this process against the same run in a fresh spawned process,
and against env 0 of a ``sync`` and an ``async`` vector env (``gym.make_vec``).

    python benchmarks/env_soak.py                       # 100,000 commands: ~3 min of one core
    python benchmarks/env_soak.py --commands 2000 --check-commands 300
"""

from __future__ import annotations

import argparse
import hashlib
import math
import multiprocessing
import time
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np

import envs
from aibo_common import spec
from envs.scripted import greedy_policy

RANDOM_SHARE = 0.25
"""Share of commands drawn at random instead of the greedy script's."""


@dataclass
class SoakCounts:
    """What a soak run counted."""

    commands: int = 0
    episodes: int = 0
    successes: int = 0
    falls: int = 0
    truncations: int = 0
    non_finite: int = 0
    warnings: int = 0
    max_tilt_standing: float = 0.0


def _make_kwargs(obstacles: int) -> dict[str, Any]:
    return {"randomize_dynamics": True, "num_obstacles": obstacles}


def _command(observation: np.ndarray, rng: np.random.Generator) -> int:
    if rng.random() < RANDOM_SHARE:
        return int(rng.integers(spec.N_COMMANDS))
    return greedy_policy(observation)


def _finite(*arrays: np.ndarray | float) -> bool:
    return all(bool(np.all(np.isfinite(a))) for a in arrays)


def _warnings(data: Any) -> int:
    """MuJoCo warnings of the current episode (``mjData.warning`` counts, all kinds)."""
    return int(sum(w.number for w in data.warning))


def soak(commands: int, seed: int, obstacles: int) -> SoakCounts:
    """Run ``commands`` commands and count what happened (see the module docstring)."""
    env = gym.make(envs.ENV_ID, **_make_kwargs(obstacles))
    data = env.unwrapped.data  # type: ignore[attr-defined]
    rng = np.random.default_rng(seed)
    counts = SoakCounts()
    observation, _ = env.reset(seed=seed)
    while counts.commands < commands:
        observation, reward, terminated, truncated, info = env.step(_command(observation, rng))
        counts.commands += 1
        if not _finite(observation, float(reward), data.qpos, data.qvel, data.qacc):
            counts.non_finite += 1
        if info["fell"]:
            counts.falls += 1
        elif info["torso_tilt"] > counts.max_tilt_standing:
            counts.max_tilt_standing = float(info["torso_tilt"])
        if terminated or truncated:
            counts.episodes += 1
            counts.successes += bool(info["is_success"])
            counts.truncations += bool(truncated)
            counts.warnings += _warnings(data)  # before reset() clears them
            observation, _ = env.reset()
    counts.warnings += _warnings(data)
    env.close()
    return counts


def trajectory_digest(commands: int, seed: int, obstacles: int) -> str:
    """SHA-256 of every observation and reward of a seeded run on one env."""
    env = gym.make(envs.ENV_ID, **_make_kwargs(obstacles))
    digest, rng = hashlib.sha256(), np.random.default_rng(seed)
    observation, _ = env.reset(seed=seed)
    digest.update(observation.tobytes())
    for _ in range(commands):
        observation, reward, terminated, truncated, _ = env.step(_command(observation, rng))
        digest.update(observation.tobytes() + np.float64(reward).tobytes())
        if terminated or truncated:
            observation, _ = env.reset()
            digest.update(observation.tobytes())
    env.close()
    return digest.hexdigest()


def vector_digest(commands: int, seed: int, obstacles: int, mode: str) -> str:
    """The same digest, of env 0 of a two-env vector env (``mode``: "sync" or "async").

    Gymnasium 1.x vector envs reset an ended episode on the next ``step`` (whose output
    is then the reset observation and no reward), so env 0's commands are replayed in
    that rhythm: the step after an episode's end is the reset and costs no command.
    """
    vec = gym.make_vec(envs.ENV_ID, num_envs=2, vectorization_mode=mode, **_make_kwargs(obstacles))
    digest, rng = hashlib.sha256(), np.random.default_rng(seed)
    observations, _ = vec.reset(seed=seed)  # env i gets seed + i
    digest.update(observations[0].tobytes())
    done_commands, ended = 0, False
    while done_commands < commands:
        actions = np.zeros(2, dtype=np.int64)
        if not ended:
            actions[0] = _command(observations[0], rng)
        observations, rewards, terminated, truncated, _ = vec.step(actions)
        if ended:  # this step was env 0's reset
            digest.update(observations[0].tobytes())
            ended = False
            continue
        done_commands += 1
        digest.update(observations[0].tobytes() + np.float64(rewards[0]).tobytes())
        ended = bool(terminated[0] or truncated[0])
    vec.close()
    return digest.hexdigest()


def _digest_in_child(args: tuple[int, int, int]) -> str:
    return trajectory_digest(*args)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--commands", type=int, default=100_000, help="commands to soak")
    parser.add_argument("--check-commands", type=int, default=2000,
                        help="commands of the determinism checks")  # fmt: skip
    parser.add_argument("--obstacles", type=int, default=3, help="obstacles per episode (0-3)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    if args.commands < 1 or args.check_commands < 1:
        parser.error(f"--commands and --check-commands must be >= 1, got "
                     f"{args.commands} and {args.check_commands}")  # fmt: skip

    start = time.perf_counter()
    counts = soak(args.commands, args.seed, args.obstacles)
    seconds = time.perf_counter() - start
    print(f"soak: {counts.commands} commands, {counts.episodes} episodes, "
          f"{counts.successes} successes, {counts.falls} falls, "
          f"{counts.truncations} time-limit truncations, {counts.non_finite} non-finite steps, "
          f"{counts.warnings} MuJoCo warnings, max torso tilt without a fall "
          f"{math.degrees(counts.max_tilt_standing):.1f} deg "
          f"({seconds:.0f} s, {counts.commands / seconds:.0f} commands/s; mujoco "
          f"{mujoco.__version__}, randomised dynamics, {args.obstacles} obstacles)")  # fmt: skip

    check = (args.check_commands, args.seed, args.obstacles)
    here = trajectory_digest(*check)
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        child = pool.apply(_digest_in_child, (check,))
    vectors = {mode: vector_digest(*check, mode=mode) for mode in ("sync", "async")}
    same = {"another process": child == here} | {
        f"{mode} vector env": digest == here for mode, digest in vectors.items()
    }
    verdict = ", ".join(
        f"{name}: {'identical' if ok else 'DIFFERENT'}" for name, ok in same.items()
    )
    print(f"determinism over {args.check_commands} commands (digest {here[:12]}): {verdict}")
    return 0 if all(same.values()) and counts.non_finite == 0 else 1


if __name__ == "__main__":
    raise SystemExit(main())
