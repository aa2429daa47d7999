"""Assignment 3 reference solution: a GA over the membership functions.

``python teacher/solutions/a3/submission.py --tune --seed 1`` runs the GA on training seeds
and writes ``actor.json`` beside this file (8 generations of 8 on 24 training episodes:
about 5 minutes on the busy 2-core VM, 2026-12-17); the shipped ``actor.json`` came from
exactly that command. Measured: 25.64 commands to the ball against the handcrafted
25.70 on the 50 public seeds, 25.05 against 25.11 on 100 further held-out seeds, both
100 % success: a small gain, since the handcrafted controller is close to the best its
nine rules allow (most commands are forward steps toward a far ball). The gain is not
sure for every GA seed: with seed 0 the tuned controller tied on the public seeds
(25.70), which is why the hints ask for many training episodes and selection on ranks;
``python -m course.grade a3 teacher/solutions/a3`` grades it.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

from aibo_common.spec import MAX_EPISODE_STEPS
from envs.evaluation import evaluate_policy
from fuzzy_agent import FuzzyActor, as_policy
from fuzzy_agent.genetic import gaussian_mutation, next_generation, repair

HERE = Path(__file__).resolve().parent
P_C = 0.7
"""Crossover probability per parent pair."""
P_M = 0.3
"""Mutation probability per gene."""
ELITE = 2
"""Fittest individuals copied unchanged into the next generation."""
THETA_SIGMA = 0.15
"""Mutation standard deviation of the pan-angle genes (rad)."""
SIZE_SIGMA_SHARE = 0.3
"""Mutation standard deviation of a ball-size gene, as a share of its value (px).

The ball-size axis is very skewed (breakpoints at 3 px and at 1000 px), so one
sigma for all its genes would wipe out the small breakpoints; a relative one keeps
the search on each gene's own scale."""


def _sigmas(template: FuzzyActor) -> np.ndarray:
    genes = template.parameters
    theta_genes = 4 * template.inputs[0].n_sets
    sigma = SIZE_SIGMA_SHARE * np.abs(genes) + 1.0
    sigma[:theta_genes] = THETA_SIGMA
    return sigma


def tune(
    template: FuzzyActor,
    fitness: Callable[[FuzzyActor], float],
    *,
    generations: int,
    population: int,
    rng: np.random.Generator,
) -> FuzzyActor:
    """Maximise ``fitness`` over the template's membership functions with a real-coded GA.

    The first population is the template and mutated copies of it; each generation keeps
    the elite, breeds the rest by roulette reproduction, one-point crossover and Gaussian
    mutation (``fuzzy_agent.genetic.next_generation``, repaired onto valid partitions).

    Returns:
        The fittest actor seen.
    """
    sigma = _sigmas(template)
    start = template.parameters
    genes = np.stack(
        [start]
        + [
            repair(template, gaussian_mutation(start, sigma, 0.5, rng))
            for _ in range(population - 1)
        ]
    )
    best_fitness, best = -np.inf, start
    for _ in range(generations):
        scores = np.array([fitness(template.with_parameters(g)) for g in genes])
        if scores.max() > best_fitness:
            best_fitness, best = float(scores.max()), genes[int(np.argmax(scores))]
        # Roulette on ranks (the worst 1, the best n), not on the scores: every controller
        # that reaches the ball scores about the same (160-180), so roulette on scores
        # would pick almost uniformly and select nothing.
        weights = np.argsort(np.argsort(scores)) + 1.0
        genes = next_generation(
            genes,
            weights,
            template,
            rng,
            p_c=P_C,
            p_m=P_M,
            sigma=sigma,
            elite=min(ELITE, population - 1),
        )
    return template.with_parameters(best)


def speed_fitness(seeds: list[int]) -> Callable[[FuzzyActor], float]:
    """Success rate x (commands left of the episode's 200) on fixed training seeds."""

    def fitness(actor: FuzzyActor) -> float:
        result = evaluate_policy(as_policy(actor), seeds=seeds)
        if result.success_rate == 0.0:
            return 0.0
        return result.success_rate * (MAX_EPISODE_STEPS - result.mean_commands_to_ball)

    return fitness


if __name__ == "__main__":
    from course.checks.a3 import tune_main

    sys.exit(tune_main(__file__, tune, speed_fitness))
