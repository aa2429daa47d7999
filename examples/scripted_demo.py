"""A scripted ball-chasing episode, narrated command by command.

The policy (``envs.scripted.greedy_policy``) reads only the observation ``[theta, d]``:
search by turning toward the side the ball was last seen (the pan angle holds it), turn
in place when the ball is far to the side, arc when it is a little off, walk forward
when it is ahead.

    python examples/scripted_demo.py --seed 3
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import envs  # noqa: F401  (registers AiboApproachBall-v0)
from aibo_common.spec import COMMAND_NAMES, ENV_ID
from envs.scripted import greedy_policy


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seed", type=int, default=3, help="episode seed")
    parser.add_argument("--quiet", action="store_true", help="print only the summary")
    args = parser.parse_args()

    env = gym.make(ENV_ID)
    observation, info = env.reset(seed=args.seed)
    print(f"ball {info['ball_distance']:.2f} m away at bearing "
          f"{np.degrees(info['ball_bearing']):+.0f} deg; visible: {info['ball_visible']}")  # fmt: skip
    total = 0.0
    while True:
        action = greedy_policy(observation)
        observation, reward, terminated, truncated, info = env.step(action)
        total += float(reward)
        if not args.quiet:
            print(f"{info['commands']:3d} {COMMAND_NAMES[action]:>13}: theta {observation[0]:+.2f} rad, "
                  f"d {observation[1]:5.0f} px, ball {info['ball_distance']:.2f} m, reward {reward:.4f}")  # fmt: skip
        if terminated or truncated:
            break
    outcome = "reached the ball" if info["is_success"] else "did not reach the ball"
    print(f"{outcome} after {info['commands']} commands ({info['commands'] * env.unwrapped.dt:.1f} s "
          f"simulated); return {total:.2f}; fell: {info['fell']}")  # fmt: skip
    env.close()


if __name__ == "__main__":
    main()
