"""What the sighting memory (envs.memory) sees while the handcrafted controller plays.

Wraps the env in ``envs.memory.MemoryObservation`` (``[theta, d]``, the pan and ball
size at the last sighting, and a count of each command since then), lets the handcrafted
fuzzy controller play on its ``[theta, d]`` part, and reports per episode how many
commands the first sighting took and how many commands the ball was out of view after it
(the only moments a memory of the last sighting could change a decision). Episode ``i``
is reset with ``seed = seed + i`` (training seeds: below the held-out ones).

Usage::

    python examples/memory_observation.py --episodes 100 --env-id AiboApproachBall-v0
    python examples/memory_observation.py --episodes 300 --env-id AiboApproachBallKinematic-v0
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import envs  # noqa: F401  (registers the envs)
from aibo_common.spec import ENV_ID, MEMORY_OBSERVATION_NAMES
from envs.memory import MemoryObservation
from fuzzy_agent import handcrafted_actor


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=100, help="number of episodes")
    parser.add_argument("--seed", type=int, default=0, help="seed of the first episode")
    parser.add_argument("--env-id", default=ENV_ID, help="the env (MuJoCo or its twin)")
    parser.add_argument("--show", type=int, default=0, help="print the first N memory rows")
    args = parser.parse_args()

    actor = handcrafted_actor()
    env = MemoryObservation(gym.make(args.env_id))
    first_sightings, lost_after, successes, commands = [], [], 0, []
    shown = 0
    for episode in range(args.episodes):
        observation, info = env.reset(seed=args.seed + episode)
        first, lost, steps = None, 0, 0
        while True:
            if shown < args.show:
                row = ", ".join(f"{n} {v:g}" for n, v in zip(MEMORY_OBSERVATION_NAMES, observation))
                print(f"  episode {episode} command {steps}: {row}")
                shown += 1
            observation, _, terminated, truncated, info = env.step(actor.command(observation[:2]))
            steps += 1
            if observation[1] > 0 and first is None:
                first = steps
            elif first is not None and observation[1] == 0:
                lost += 1
            if terminated or truncated:
                break
        first_sightings.append(first if first is not None else steps)
        lost_after.append(lost)
        if info["is_success"]:
            successes += 1
            commands.append(steps)
    env.close()

    lost = np.array(lost_after)
    print(f"{args.env_id}, handcrafted controller, {args.episodes} episodes from seed {args.seed}")
    print(f"success rate: {successes / args.episodes:.1%}")
    print(f"mean commands to ball (successful episodes): {np.mean(commands):.2f}")
    print(f"mean commands to the first sighting: {np.mean(first_sightings):.2f}")
    print(
        f"commands with the ball out of view after the first sighting: mean {lost.mean():.2f}, "
        f"max {lost.max()}, in {np.mean(lost > 0):.1%} of the episodes"
    )


if __name__ == "__main__":
    main()
