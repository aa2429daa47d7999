"""The ask/tell optimisers: contract, determinism, state round trip, and that they optimise."""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import pytest

from fuzzy_agent import handcrafted_actor
from fuzzy_agent.encodings import Encoding, FreeEncoding, PaperEncoding
from fuzzy_agent.genetic import next_generation, random_individual
from fuzzy_agent.optimizers import (
    CMAESOptimizer,
    GeneticOptimizer,
    Optimizer,
    optimizer_from_state_dict,
)

TEMPLATE = handcrafted_actor()
TARGET = TEMPLATE.parameters
LOW, HIGH = TEMPLATE.parameter_bounds


def seed(n: int = 0) -> np.random.SeedSequence:
    return np.random.SeedSequence(n, spawn_key=(1,))


def random_population(size: int, n: int = 0) -> np.ndarray:
    rng = np.random.default_rng(n)
    return np.stack([random_individual(TEMPLATE, rng) for _ in range(size)])


KINDS = ["ga", "cmaes", "ga-rank-free", "ga-tournament-freelog", "cmaes-freelog"]
"""Optimiser, then optionally a GA selection rule and a free encoding (log: ball size on log1p)."""


def encoding_of(kind: str) -> Encoding:
    if kind.endswith("freelog"):
        return FreeEncoding(TEMPLATE, [False, True])
    return FreeEncoding(TEMPLATE) if kind.endswith("free") else PaperEncoding(TEMPLATE)


def make(kind: str, n: int = 0, size: int = 6) -> Optimizer:
    encoding = encoding_of(kind)
    if kind.startswith("ga"):
        selection = kind.split("-")[1] if "-" in kind else "roulette"
        return GeneticOptimizer(
            TEMPLATE, seed(n), initial=random_population(size), p_c=0.7, p_m=0.3,
            sigma_fraction=0.1, elite=1, selection=selection, encoding=encoding,
        )  # fmt: skip
    mean = random_population(size).mean(axis=0)
    return CMAESOptimizer(
        TEMPLATE, seed(n), mean=mean, population=size, sigma0=0.2, encoding=encoding
    )


def closeness(genes: np.ndarray) -> np.ndarray:
    """Fitness: minus the scaled distance to the handcrafted genes (higher is better)."""
    return -np.abs((genes - TARGET) / (HIGH - LOW)).sum(axis=1)


def run(optimizer: Optimizer, generations: int) -> list[np.ndarray]:
    asked = []
    for _ in range(generations):
        genes = optimizer.ask()
        asked.append(genes)
        optimizer.tell(closeness(genes))
    return asked


@pytest.mark.parametrize("kind", KINDS)
def test_ask_gives_valid_genes_and_is_stable_until_tell(kind: str) -> None:
    optimizer = make(kind)
    for _ in range(3):
        genes = optimizer.ask()
        assert genes.shape == (6, TARGET.size)
        np.testing.assert_array_equal(optimizer.ask(), genes)
        for row in genes:  # decodes to a valid actor, unchanged by repair
            np.testing.assert_array_equal(
                TEMPLATE.with_parameters(row, repair=True).parameters, row
            )
        optimizer.tell(closeness(genes))
    assert optimizer.generation == 3


@pytest.mark.parametrize("kind", KINDS)
def test_bad_fitness_is_refused(kind: str) -> None:
    optimizer = make(kind)
    with pytest.raises(ValueError, match="6 finite values"):
        optimizer.tell([1.0, 2.0])
    with pytest.raises(ValueError, match="6 finite values"):
        optimizer.tell([1.0, 2.0, np.nan, 0.0, 0.0, 0.0])
    assert optimizer.generation == 0


@pytest.mark.parametrize("kind", KINDS)
def test_same_seed_same_search_and_no_global_random_state(kind: str) -> None:
    np.random.seed(1)  # noqa: NPY002  (the legacy global state, on purpose)
    first = run(make(kind), 4)
    np.random.seed(2)  # noqa: NPY002  (the global state must not matter)
    second = run(make(kind), 4)
    for a, b in zip(first, second, strict=True):
        np.testing.assert_array_equal(a, b)
    other = run(make(kind, n=1), 4)
    assert not np.array_equal(first[-1], other[-1])


@pytest.mark.parametrize("kind", KINDS)
def test_state_dict_round_trip_continues_bit_for_bit(kind: str) -> None:
    uninterrupted = make(kind)
    run(uninterrupted, 3)
    interrupted = make(kind)
    run(interrupted, 3)
    state: dict[str, Any] = json.loads(json.dumps(interrupted.state_dict()))  # JSON-safe
    restored = optimizer_from_state_dict(state, TEMPLATE)
    assert type(restored) is type(uninterrupted) and restored.generation == 3
    for a, b in zip(run(uninterrupted, 3), run(restored, 3), strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("kind", KINDS)
def test_it_optimises_a_known_target(kind: str) -> None:
    optimizer = make(kind, size=10)
    asked = run(optimizer, 30)
    start, end = closeness(asked[0]).max(), closeness(asked[-1]).max()
    # a fitness sign error (minimising) or ignoring the fitness would not halve the distance
    assert end > start / 2, (start, end)


def test_ga_is_the_paper_generation_step() -> None:
    population = random_population(6)
    optimizer = GeneticOptimizer(
        TEMPLATE, seed(3), initial=population, p_c=0.7, p_m=0.3, sigma_fraction=0.1, elite=1
    )
    fitness = closeness(population)
    optimizer.tell(fitness)
    expected = next_generation(
        population,
        fitness,
        TEMPLATE,
        np.random.default_rng(np.random.SeedSequence(3, spawn_key=(1, 0))),
        p_c=0.7,
        p_m=0.3,
        sigma=0.1 * (HIGH - LOW),
        elite=1,
    )
    np.testing.assert_array_equal(optimizer.ask(), expected)


def test_cmaes_moves_its_mean_toward_better_genes() -> None:
    optimizer = make("cmaes", size=10)
    before = np.abs((optimizer.distribution_mean - TARGET) / (HIGH - LOW)).sum()
    run(optimizer, 20)
    after = np.abs((optimizer.distribution_mean - TARGET) / (HIGH - LOW)).sum()
    assert after < 0.7 * before


def test_bad_states_and_arguments_are_named() -> None:
    with pytest.raises(ValueError, match="kind must be one of"):
        optimizer_from_state_dict({"kind": "pso"}, TEMPLATE)
    state = make("cmaes").state_dict()
    state["progress"]["cma_version"] = "0.0"
    with pytest.raises(ValueError, match="cannot be restored exactly"):
        optimizer_from_state_dict(state, TEMPLATE)
    with pytest.raises(ValueError, match="sigma0 must be in"):
        CMAESOptimizer(TEMPLATE, seed(), mean=TARGET, population=6, sigma0=2.0)
    with pytest.raises(ValueError, match="CMA-ES population must be an integer >= 3, got 2"):
        CMAESOptimizer(TEMPLATE, seed(), mean=TARGET, population=2, sigma0=0.2)
    with pytest.raises(ValueError, match="initial population must be"):
        GeneticOptimizer(
            TEMPLATE, seed(), initial=TARGET, p_c=0.5, p_m=0.5, sigma_fraction=0.1, elite=0
        )
