"""Score a whole population of fuzzy controllers on the kinematic twin in one batch.

A GA generation's fitness on the held-out protocol: the handcrafted controller and
``--population - 1`` random perturbations of its parameters, each on the same
``--episodes`` held-out seeds, all stepped together on ``AiboApproachBallKinematic-v0``
(``population x episodes`` envs in one NumPy batch; each actor decides for its own rows
with ``FuzzyActor.command_batch``). Also shows the native vector env.

    python examples/twin_population.py --population 32 --episodes 100
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import envs
from envs.evaluation import evaluation_seeds
from envs.kinematic.evaluation import evaluate_batched
from fuzzy_agent.handcrafted import handcrafted_actor


def main(argv: list[str] | None = None) -> None:
    """Evaluate the population and print its best members."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--population", type=int, default=32, help="controllers")
    parser.add_argument("--episodes", type=int, default=100, help="held-out episodes each")
    parser.add_argument("--seed", type=int, default=0, help="seed of the perturbations")
    args = parser.parse_args(argv)

    base = handcrafted_actor()
    low, high = base.parameter_bounds
    rng = np.random.default_rng(args.seed)
    actors = [base]
    for _ in range(args.population - 1):
        noise = rng.normal(0.0, 0.1, size=base.parameters.shape) * (high - low)
        actors.append(base.with_parameters(base.parameters + noise, repair=True))

    start = time.perf_counter()
    results = evaluate_batched(
        [actor.command_batch for actor in actors], evaluation_seeds(args.episodes)
    )
    elapsed = time.perf_counter() - start
    order = sorted(
        range(len(actors)),
        key=lambda i: (-results[i].success_rate, results[i].mean_commands_to_ball),
    )
    print(f"{len(actors)} controllers x {args.episodes} episodes in {elapsed:.2f} s")
    for rank, i in enumerate(order[:5]):
        name = "handcrafted" if i == 0 else f"mutant {i}"
        print(f"{rank + 1}. {name}: success {results[i].success_rate:.0%}, "
              f"{results[i].mean_commands_to_ball:.1f} commands to the ball")  # fmt: skip

    vec = gym.make_vec(envs.KINEMATIC_ENV_ID, num_envs=8, vectorization_mode="vector_entry_point")
    observations, _ = vec.reset(seed=0)
    observations, rewards, terminated, truncated, infos = vec.step(base.command_batch(observations))
    print(
        "vector env: observations", observations.shape, "ball pixels", infos["ball_pixels"].tolist()
    )


if __name__ == "__main__":
    main()
