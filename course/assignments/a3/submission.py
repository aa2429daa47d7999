"""Assignment 3: tune the controller's membership functions with a genetic algorithm.

Fill in the TODOs; run ``python submission.py --tune`` to tune and write ``actor.json``,
then grade yourself on the public seeds::

    python -m course.grade a3 path/to/this/folder      # or: python submission.py

The handout is README.md beside this file.
"""

from __future__ import annotations

import sys
from collections.abc import Callable

import numpy as np

from aibo_common.spec import MAX_EPISODE_STEPS  # noqa: F401
from envs.evaluation import evaluate_policy  # noqa: F401
from fuzzy_agent import FuzzyActor, as_policy, handcrafted_actor, save  # noqa: F401
from fuzzy_agent.genetic import gaussian_mutation, next_generation, repair  # noqa: F401


def tune(
    template: FuzzyActor,
    fitness: Callable[[FuzzyActor], float],
    *,
    generations: int,
    population: int,
    rng: np.random.Generator,
) -> FuzzyActor:
    """Maximise ``fitness`` over the template's membership functions with a GA.

    Args:
        template: The controller whose rules and commands stay; its ``parameters`` (the
            flat vector of every quadruple) are the genes.
        fitness: Higher is better.
        generations: Generations to run.
        population: Individuals per generation.
        rng: The only source of randomness (so a run is reproducible).

    Returns:
        The fittest actor found (``template.with_parameters(best_genes)``).
    """
    # TODO(3a): a first population (e.g. the template and mutated, repaired copies), then
    # per generation: score every individual, keep the best seen, breed the next one
    # (fuzzy_agent.genetic.next_generation: roulette, crossover, mutation, repair).
    raise NotImplementedError(
        "TODO(3a) in tune: run a GA over template.parameters and return the fittest actor"
    )


def speed_fitness(seeds: list[int]) -> Callable[[FuzzyActor], float]:
    """A fitness that rewards reaching the ball, and reaching it in few commands."""
    # TODO(3b): evaluate the actor on the training seeds (evaluate_policy(as_policy(actor),
    # seeds=seeds)) and combine its success rate and its commands to the ball.
    raise NotImplementedError(
        "TODO(3b) in speed_fitness: score an actor by success and commands on training seeds"
    )


if __name__ == "__main__":
    from course.checks.a3 import tune_main

    sys.exit(tune_main(__file__, tune, speed_fitness))
