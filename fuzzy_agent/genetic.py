r"""The real-coded genetic algorithm of Gu & Hu (2002), section IV and figure 5.

An individual is an actor's flat parameter vector
(:attr:`~fuzzy_agent.actor.FuzzyActor.parameters`): every quadruple
:math:`(a, b, c, d)` of every input set, :math:`4 (l_1 + l_2)` genes. The rule
table and the command singletons are not genes.

Operators, each followed by a **repair** onto valid partitions
(:func:`~fuzzy_agent.variables.repair_partition`: clip into the range, shared
slopes averaged, breakpoints sorted, minimum overlap, shoulders pinned), so
every individual always decodes to a valid actor:

- **Reproduction** proportional to fitness (roulette wheel):
  :math:`P(i) = f_i^+ / \sum_j f_j^+` with :math:`f^+ = \max(f, 0)`; a
  non-positive fitness gets probability 0, and if every fitness is
  non-positive the draw is uniform. A NaN or infinite fitness raises.
- **Crossover**: the roulette-selected parents (high fitness is selected more
  often) are paired in draw order; with probability :math:`p_c` a pair
  exchanges its tails after one cut point :math:`k \sim U\{1, n-1\}`.
- **Mutation**: each gene independently with probability :math:`p_m`,
  :math:`x_i \leftarrow x_i + \sigma_i\, \mathcal{N}(0, 1)`, with
  :math:`\sigma_i` = ``sigma_fraction`` times the range of gene :math:`i`'s input.
- **Elitism** (option, ``elite`` >= 0): the ``elite`` fittest individuals are
  copied unchanged into the next generation (ties broken by index).

All randomness comes from the ``numpy.random.Generator`` passed in, so a
generation is reproducible from its seed.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzy_agent.actor import FuzzyActor
from fuzzy_agent.terms import FloatArray
from fuzzy_agent.variables import partition_from_breakpoints


def check_probability(name: str, value: float) -> None:
    """Raise a ValueError unless ``value`` is a probability.

    Args:
        name: The parameter's name, for the message.
        value: Its value.

    Raises:
        ValueError: If ``value`` is not in ``[0, 1]``.
    """
    if not (isinstance(value, (int, float)) and 0.0 <= value <= 1.0):
        raise ValueError(f"{name} must be a probability in [0, 1], got {value!r}")


def repair(template: FuzzyActor, vector: ArrayLike) -> FloatArray:
    """Project a gene vector onto the nearest valid actor's parameters (see module docstring).

    Args:
        template: Gives the inputs' ranges and set counts.
        vector: Any real vector of the right length (NaN raises).

    Returns:
        The repaired vector; a valid one is returned unchanged.
    """
    return template.with_parameters(np.asarray(vector, dtype=np.float64), repair=True).parameters


def mutation_sigmas(template: FuzzyActor, sigma_fraction: float) -> FloatArray:
    r"""Per-gene standard deviations :math:`\sigma_i` = ``sigma_fraction`` x the gene's input range.

    Args:
        template: The actor whose parameter bounds give the ranges.
        sigma_fraction: Fraction of the range, ``> 0``.

    Returns:
        ``sigma``, same length as the parameters.
    """
    if not (math.isfinite(sigma_fraction) and sigma_fraction > 0.0):
        raise ValueError(f"sigma_fraction must be finite and > 0, got {sigma_fraction!r}")
    low, high = template.parameter_bounds
    return sigma_fraction * (high - low)


def random_individual(template: FuzzyActor, rng: np.random.Generator) -> FloatArray:
    """A random valid actor: each input's breakpoints drawn uniformly on its range, sorted.

    Args:
        template: Gives the inputs' ranges and set counts.
        rng: Random source.

    Returns:
        A valid parameter vector.
    """
    parts = []
    for variable in template.inputs:
        points = np.sort(rng.uniform(variable.minimum, variable.maximum, 2 * (variable.n_sets - 1)))
        try:
            quads = partition_from_breakpoints(points, variable.minimum, variable.maximum)
        except ValueError:  # a vanishing overlap: let repair widen it
            ends = np.concatenate([[variable.minimum] * 2, points, [variable.maximum] * 2])
            quads = np.lib.stride_tricks.sliding_window_view(ends, 4)[::2]
        parts.append(np.asarray(quads).ravel())
    return repair(template, np.concatenate(parts))


def roulette_select(fitness: ArrayLike, n: int, rng: np.random.Generator) -> NDArray[np.int64]:
    """Draw ``n`` indices with probability proportional to the positive part of fitness.

    Args:
        fitness: One finite value per individual.
        n: Number of draws.
        rng: Random source.

    Returns:
        Integer array of ``n`` indices (as int64).

    Raises:
        ValueError: On an empty, NaN or infinite fitness.
    """
    f = np.asarray(fitness, dtype=np.float64)
    if f.ndim != 1 or f.size == 0 or not np.all(np.isfinite(f)):
        raise ValueError(f"fitness must be a non-empty 1-D array of finite values, got {f!r}")
    weights = np.maximum(f, 0.0)
    total = weights.sum()
    p = weights / total if total > 0 else np.full(f.size, 1.0 / f.size)
    return rng.choice(f.size, size=n, p=p)


def one_point_crossover(
    first: ArrayLike, second: ArrayLike, rng: np.random.Generator
) -> tuple[FloatArray, FloatArray]:
    """Swap the tails of two gene vectors after a uniform cut point ``k`` in ``1..n-1``.

    Args:
        first: Parent gene vector.
        second: Parent gene vector of the same length (>= 2).
        rng: Random source.

    Returns:
        The two children (not yet repaired).
    """
    a = np.asarray(first, dtype=np.float64)
    b = np.asarray(second, dtype=np.float64)
    if a.shape != b.shape or a.ndim != 1 or a.size < 2:
        raise ValueError(f"parents must be 1-D of one length >= 2, got {a.shape} and {b.shape}")
    cut = int(rng.integers(1, a.size))
    return np.concatenate([a[:cut], b[cut:]]), np.concatenate([b[:cut], a[cut:]])


def gaussian_mutation(
    vector: ArrayLike, sigma: ArrayLike, p_m: float, rng: np.random.Generator
) -> FloatArray:
    r"""Mutate each gene with probability ``p_m``: :math:`x_i + \sigma_i \mathcal{N}(0, 1)`.

    Args:
        vector: Gene vector.
        sigma: Per-gene standard deviations, same length.
        p_m: Per-gene mutation probability.
        rng: Random source (draws a mask and a normal for every gene, whatever ``p_m``).

    Returns:
        The mutated vector (not yet repaired).
    """
    check_probability("p_m", p_m)
    x = np.asarray(vector, dtype=np.float64)
    mask = rng.random(x.size) < p_m
    noise = rng.standard_normal(x.size)
    return np.where(mask, x + np.asarray(sigma, dtype=np.float64) * noise, x)


def next_generation(
    population: ArrayLike,
    fitness: ArrayLike,
    template: FuzzyActor,
    rng: np.random.Generator,
    *,
    p_c: float,
    p_m: float,
    sigma: ArrayLike,
    elite: int = 0,
) -> FloatArray:
    """Breed the next generation: elitism, roulette reproduction, crossover, mutation, repair.

    Args:
        population: ``(P, n)`` valid gene vectors.
        fitness: ``(P,)`` finite fitness values (higher is better).
        template: Actor giving the encoding (ranges, set counts).
        rng: Random source.
        p_c: Crossover probability per parent pair.
        p_m: Mutation probability per gene.
        sigma: Per-gene mutation standard deviations ``(n,)``.
        elite: Number of fittest individuals copied unchanged (``0 <= elite < P``).

    Returns:
        ``(P, n)`` valid gene vectors.
    """
    pop = np.asarray(population, dtype=np.float64)
    f = np.asarray(fitness, dtype=np.float64)
    if pop.ndim != 2 or f.shape != (pop.shape[0],):
        raise ValueError(f"population {pop.shape} and fitness {f.shape} do not match")
    size = pop.shape[0]
    check_probability("p_c", p_c)
    check_probability("p_m", p_m)
    if not 0 <= elite < size:
        raise ValueError(f"elite must be in 0..{size - 1} (population {size}), got {elite}")
    order = np.argsort(-f, kind="stable")
    children = [pop[i].copy() for i in order[:elite]]
    n_offspring = size - elite
    parents = roulette_select(f, n_offspring + n_offspring % 2, rng)
    offspring: list[FloatArray] = []
    for k in range(0, parents.size, 2):
        a, b = pop[parents[k]], pop[parents[k + 1]]
        if rng.random() < p_c:
            a, b = one_point_crossover(a, b, rng)
            a, b = repair(template, a), repair(template, b)
        offspring.extend([a, b])
    for child in offspring[:n_offspring]:
        children.append(repair(template, gaussian_mutation(child, sigma, p_m, rng)))
    return np.stack(children)
