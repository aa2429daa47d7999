r"""The real-coded genetic algorithm of Gu & Hu (2002), section IV and figure 5.

An individual is an actor's flat parameter vector
(:attr:`~fuzzy_agent.actor.FuzzyActor.parameters`): every quadruple
:math:`(a, b, c, d)` of every input set, :math:`4 (l_1 + l_2)` genes; or the gene
vector of another encoding (:mod:`fuzzy_agent.encodings`, e.g. only the free
breakpoints), passed to :func:`next_generation` in place of the template. The rule
table and the command singletons are not genes.

Operators, each followed by a **repair** onto valid partitions
(:func:`~fuzzy_agent.variables.repair_partition`: clip into the range, shared
slopes averaged, breakpoints sorted, minimum overlap, shoulders pinned), so
every individual always decodes to a valid actor:

- **Reproduction** proportional to fitness (roulette wheel):
  :math:`P(i) = f_i^+ / \sum_j f_j^+` with :math:`f^+ = \max(f, 0)`; a
  non-positive fitness gets probability 0, and if every fitness is
  non-positive the draw is uniform. A NaN or infinite fitness raises.
  Alternatives (``selection``): linear **rank** selection
  :math:`P(i) = 2 r_i / (P (P + 1))` (:func:`rank_probabilities`) and **tournament**
  selection of size :math:`k` (:func:`tournament_select`); both depend only on the
  order of the fitness, so they work with a negative fitness or a large common offset.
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
from collections.abc import Callable
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzy_agent.actor import FuzzyActor
from fuzzy_agent.terms import FloatArray
from fuzzy_agent.variables import partition_from_breakpoints


class Repairer(Protocol):
    """Anything that projects a gene vector onto valid genes (an encoding)."""

    def repair(self, genes: ArrayLike) -> FloatArray:
        """Valid genes nearest to ``genes``."""
        ...


def _actor_repair(template: FuzzyActor) -> Callable[[ArrayLike], FloatArray]:
    return lambda genes: repair(template, genes)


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
    f = _check_selection_fitness(fitness)
    weights = np.maximum(f, 0.0)
    total = weights.sum()
    p = weights / total if total > 0 else np.full(f.size, 1.0 / f.size)
    return rng.choice(f.size, size=n, p=p)


SELECTION_KINDS: tuple[str, ...] = ("roulette", "rank", "tournament")
"""The selectable reproduction rules of :func:`next_generation`."""


def _check_selection_fitness(fitness: ArrayLike) -> FloatArray:
    f = np.asarray(fitness, dtype=np.float64)
    if f.ndim != 1 or f.size == 0 or not np.all(np.isfinite(f)):
        raise ValueError(f"fitness must be a non-empty 1-D array of finite values, got {f!r}")
    return f


def rank_probabilities(fitness: ArrayLike) -> FloatArray:
    r"""Linear-ranking selection probabilities :math:`P(i) = 2 r_i / (P (P + 1))`.

    :math:`r_i` is individual :math:`i`'s rank from the worst (:math:`r = 1`) to the best
    (:math:`r = P`), tied values sharing their mean rank. Only the order of the fitness
    matters, so any fitness scale (negative, or with a large common offset) gives the
    same odds; the best is :math:`P` times as likely as the worst.

    Args:
        fitness: One finite value per individual.

    Returns:
        The probabilities, summing to 1.
    """
    f = _check_selection_fitness(fitness)
    order = np.argsort(f, kind="stable")
    ranks = np.empty(f.size)
    ranks[order] = np.arange(1, f.size + 1, dtype=np.float64)
    for value in np.unique(f):  # ties share their mean rank
        tied = f == value
        ranks[tied] = ranks[tied].mean()
    return ranks / ranks.sum()


def rank_select(fitness: ArrayLike, n: int, rng: np.random.Generator) -> NDArray[np.int64]:
    """:func:`roulette_select` (same arguments) with the odds of :func:`rank_probabilities`."""
    return rng.choice(np.asarray(fitness).size, size=n, p=rank_probabilities(fitness))


def tournament_select(
    fitness: ArrayLike, n: int, rng: np.random.Generator, size: int = 2
) -> NDArray[np.int64]:
    r"""Draw ``n`` winners of tournaments of ``size`` individuals drawn with replacement.

    The fittest entrant wins (the first drawn among equals). With distinct fitness and
    :math:`r_i` the rank from the worst (1) to the best (:math:`P`),
    :math:`P(i) = (r_i^k - (r_i - 1)^k) / P^k` for :math:`k` = ``size``.

    Args:
        fitness: One finite value per individual.
        n: Number of draws.
        rng: Random source.
        size: Entrants per tournament, :math:`k \ge 1` (1: uniform).

    Returns:
        Integer array of ``n`` indices.
    """
    f = _check_selection_fitness(fitness)
    if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or size < 1:
        raise ValueError(f"tournament size must be an integer >= 1, got {size!r}")
    entrants = rng.integers(0, f.size, size=(n, size))
    winners = entrants[np.arange(n), np.argmax(f[entrants], axis=1)]
    return winners.astype(np.int64)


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
    template: FuzzyActor | Repairer,
    rng: np.random.Generator,
    *,
    p_c: float,
    p_m: float,
    sigma: ArrayLike,
    elite: int = 0,
    selection: str = "roulette",
    tournament_size: int = 2,
) -> FloatArray:
    """Breed the next generation: elitism, reproduction, crossover, mutation, repair.

    Args:
        population: ``(P, n)`` valid gene vectors.
        fitness: ``(P,)`` finite fitness values (higher is better).
        template: Actor giving the paper's encoding (ranges, set counts), or any
            encoding with a ``repair(genes)`` method (:mod:`fuzzy_agent.encodings`).
        rng: Random source.
        p_c: Crossover probability per parent pair.
        p_m: Mutation probability per gene.
        sigma: Per-gene mutation standard deviations ``(n,)``.
        elite: Number of fittest individuals copied unchanged (``0 <= elite < P``).
        selection: Reproduction rule, one of :data:`SELECTION_KINDS`: ``"roulette"`` (the
            paper's, :func:`roulette_select`), ``"rank"`` (:func:`rank_select`) or
            ``"tournament"`` (:func:`tournament_select`).
        tournament_size: Entrants per tournament (``"tournament"`` only).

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
    if selection not in SELECTION_KINDS:
        raise ValueError(f"selection must be one of {SELECTION_KINDS}, got {selection!r}")
    fix = template.repair if not isinstance(template, FuzzyActor) else _actor_repair(template)
    order = np.argsort(-f, kind="stable")
    children = [pop[i].copy() for i in order[:elite]]
    n_offspring = size - elite
    n_parents = n_offspring + n_offspring % 2
    if selection == "rank":
        parents = rank_select(f, n_parents, rng)
    elif selection == "tournament":
        parents = tournament_select(f, n_parents, rng, tournament_size)
    else:
        parents = roulette_select(f, n_parents, rng)
    offspring: list[FloatArray] = []
    for k in range(0, parents.size, 2):
        a, b = pop[parents[k]], pop[parents[k + 1]]
        if rng.random() < p_c:
            a, b = one_point_crossover(a, b, rng)
            a, b = fix(a), fix(b)
        offspring.extend([a, b])
    for child in offspring[:n_offspring]:
        children.append(fix(gaussian_mutation(child, sigma, p_m, rng)))
    return np.stack(children)
