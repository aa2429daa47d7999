"""How often the twin v0's one deviation happens: a step that reaches the goal and falls.

``AiboApproachBallKinematic-v0`` counts a step that fills the goal size *and* falls as a
success; ``AiboApproachBall-v0`` and ``AiboApproachBallKinematic-v1`` count it as a fall.
This plays the same episodes (seeds ``0 .. episodes - 1``, default kwargs or
``--num-obstacles``) on v0 and v1
for each policy and counts them: the episodes must agree step for step in everything
but ``is_success`` / ``commands_to_success`` (checked), and differ exactly on those
edge cases.

    python benchmarks/twin_goal_fall.py                    # 10,000 episodes per policy
    python benchmarks/twin_goal_fall.py --num-obstacles 3  # falls at obstacles too
    python benchmarks/twin_goal_fall.py --episodes 200
"""

from __future__ import annotations

import argparse
import platform
import time
from collections.abc import Callable
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

import envs
from aibo_common.spec import MAX_EPISODE_STEPS, N_COMMANDS
from envs.scripted import greedy_policy
from fuzzy_agent.handcrafted import handcrafted_actor

BatchPolicy = Callable[[NDArray[np.float32]], NDArray[np.int64]]


@dataclass(frozen=True)
class Outcome:
    """The first episode of every env of a batch."""

    success: NDArray[np.bool_]
    fell: NDArray[np.bool_]
    commands: NDArray[np.int64]
    returns: NDArray[np.float64]


def play(env_id: str, policy: BatchPolicy, episodes: int, **kwargs: object) -> Outcome:
    """One episode per seed ``0 .. episodes - 1``, all stepped together."""
    vec = gym.make_vec(env_id, num_envs=episodes, vectorization_mode="vector_entry_point", **kwargs)
    obs, _ = vec.reset(seed=list(range(episodes)))
    running = np.ones(episodes, dtype=bool)
    success = np.zeros(episodes, dtype=bool)
    fell = np.zeros(episodes, dtype=bool)
    commands = np.zeros(episodes, dtype=np.int64)
    returns = np.zeros(episodes)
    for _ in range(MAX_EPISODE_STEPS):
        obs, reward, terminated, truncated, info = vec.step(policy(obs))
        returns[running] += reward[running]
        ended = running & (terminated | truncated)
        success[ended] = info["is_success"][ended]
        fell[ended] = info["fell"][ended]
        commands[ended] = info["commands"][ended]
        running &= ~ended
        if not running.any():
            break
    vec.close()
    return Outcome(success, fell, commands, returns)


def policies(seed: int) -> dict[str, BatchPolicy]:
    """The policies measured: handcrafted fuzzy, greedy script, uniform random commands."""
    actor = handcrafted_actor()
    rng = np.random.default_rng(seed)

    def random_commands(obs: NDArray[np.float32]) -> NDArray[np.int64]:
        return rng.integers(N_COMMANDS, size=len(obs))

    return {
        "handcrafted": lambda obs: actor.command_batch(obs).astype(np.int64),
        "greedy": lambda obs: np.array([greedy_policy(o) for o in obs], dtype=np.int64),
        "random": random_commands,
    }


def main(argv: list[str] | None = None) -> int:
    """Print the table; exit 1 if v0 and v1 disagree on anything but the edge cases."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--episodes", type=int, default=10_000, help="episodes per policy")
    parser.add_argument("--num-obstacles", type=int, default=0, help="the env's num_obstacles")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    kwargs = {"num_obstacles": args.num_obstacles}
    print(f"{args.episodes} episodes per policy (seeds 0..{args.episodes - 1}, {kwargs})")
    print(f"machine: {platform.processor() or platform.machine()}, {time.strftime('%Y-%m-%d')}")
    print()
    print("| policy | v0 success | v1 success | goal step that fell | falls |")
    print("|---|---|---|---|---|")
    agree = True
    for name in ("handcrafted", "greedy", "random"):
        v0 = play(envs.KINEMATIC_ENV_ID, policies(0)[name], args.episodes, **kwargs)
        v1 = play(envs.KINEMATIC_V1_ENV_ID, policies(0)[name], args.episodes, **kwargs)
        edge = v0.success & ~v1.success
        same = (
            np.array_equal(v0.fell, v1.fell)
            and np.array_equal(v0.commands, v1.commands)
            and np.array_equal(v0.returns, v1.returns)
            and not np.any(v1.success & ~v0.success)
            and np.all(v0.fell[edge])
        )
        agree &= bool(same)
        print(
            f"| {name} | {v0.success.mean():.2%} | {v1.success.mean():.2%} | "
            f"{int(edge.sum())} ({edge.mean():.2%}) | {int(v0.fell.sum())} ({v0.fell.mean():.1%}) |"
            + ("" if same else " v0 and v1 DISAGREE beyond the edge case")
        )
    print(f"\n{time.perf_counter() - start:.0f} s")
    return 0 if agree else 1


if __name__ == "__main__":
    raise SystemExit(main())
