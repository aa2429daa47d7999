"""Run the handcrafted fuzzy controller on the AIBO approach-the-ball env.

Reports the success rate and the mean number of commands per successful
episode over seeded episodes (episode ``i`` is reset with ``seed = seed + i``).

Usage::

    python examples/handcrafted_controller.py --episodes 100 --seed 0
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import envs  # noqa: F401  (registers AiboApproachBall-v0)
from aibo_common.spec import ENV_ID
from fuzzy_agent import handcrafted_actor


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=100, help="number of episodes")
    parser.add_argument("--seed", type=int, default=0, help="seed of the first episode")
    args = parser.parse_args()

    actor = handcrafted_actor()
    env = gym.make(ENV_ID)
    successes, commands_to_ball = 0, []
    for episode in range(args.episodes):
        observation, info = env.reset(seed=args.seed + episode)
        steps, done = 0, False
        while not done:
            command = actor.command(observation)
            observation, _reward, terminated, truncated, info = env.step(command)
            steps += 1
            done = terminated or truncated
        if info.get("is_success", False):
            successes += 1
            commands_to_ball.append(steps)
    env.close()

    mean_commands = float(np.mean(commands_to_ball)) if commands_to_ball else float("nan")
    print(f"episodes: {args.episodes}")
    print(f"success rate: {successes / args.episodes:.1%}")
    print(f"mean commands to ball (successful episodes): {mean_commands:.1f}")


if __name__ == "__main__":
    main()
