"""The smallest use of the env: make it, reset with a seed, step random commands.

python examples/minimal_loop.py --steps 50
"""

from __future__ import annotations

import argparse

import gymnasium as gym

from envs import ENV_ID  # importing envs registers AiboApproachBall-v0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--steps", type=int, default=50, help="commands to run")
    parser.add_argument("--seed", type=int, default=0, help="seed of the first reset")
    args = parser.parse_args()

    env = gym.make(ENV_ID)
    env.action_space.seed(args.seed)
    observation, info = env.reset(seed=args.seed)
    total = 0.0
    for _ in range(args.steps):
        action = env.action_space.sample()
        observation, reward, terminated, truncated, info = env.step(action)
        total += float(reward)
        if terminated or truncated:
            print(f"episode ended after {info['commands']} commands: success={info['is_success']}")
            observation, info = env.reset()
    print(f"{args.steps} commands, return {total:.3f}, last observation "
          f"theta={observation[0]:+.3f} rad, d={observation[1]:.0f} px")  # fmt: skip
    env.close()


if __name__ == "__main__":
    main()
