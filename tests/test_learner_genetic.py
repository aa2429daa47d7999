"""GA operators (section IV): every operator yields valid actors; roulette and crossover rules."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from fuzzy_agent import handcrafted_actor, partition_problem
from fuzzy_agent.genetic import (
    gaussian_mutation,
    mutation_sigmas,
    next_generation,
    one_point_crossover,
    random_individual,
    rank_probabilities,
    rank_select,
    repair,
    roulette_select,
    tournament_select,
)

TEMPLATE = handcrafted_actor()
N_GENES = TEMPLATE.parameters.size
LOW, HIGH = TEMPLATE.parameter_bounds
SIGMA = mutation_sigmas(TEMPLATE, 0.05)

genes = arrays(
    np.float64,
    N_GENES,
    elements=st.floats(-1e4, 1e4, allow_nan=False, allow_infinity=False),
)
seeds = st.integers(0, 2**32 - 1)


def assert_valid(vector: np.ndarray) -> None:
    actor = TEMPLATE.with_parameters(vector)  # raises if any input is not a valid partition
    for variable in actor.inputs:
        assert partition_problem(variable.quadruples, variable.minimum, variable.maximum) is None
    assert np.all(vector >= LOW) and np.all(vector <= HIGH)


@settings(max_examples=60, deadline=None)
@given(genes)
def test_repair_makes_any_vector_valid_and_keeps_valid_ones(vector: np.ndarray) -> None:
    repaired = repair(TEMPLATE, vector)
    assert_valid(repaired)
    np.testing.assert_array_equal(repair(TEMPLATE, repaired), repaired)


@settings(max_examples=40, deadline=None)
@given(seeds)
def test_random_individuals_are_valid(seed: int) -> None:
    rng = np.random.default_rng(seed)
    assert_valid(random_individual(TEMPLATE, rng))


def test_random_individuals_are_sorted_uniform_breakpoints() -> None:
    """The k-th of 4 sorted uniform draws on [-1.6, 1.6] has mean -1.6 + 3.2 k / 5."""
    rng = np.random.default_rng(0)
    theta = np.stack(
        [
            TEMPLATE.with_parameters(random_individual(TEMPLATE, rng)).inputs[0].breakpoints
            for _ in range(2000)
        ]
    )
    expected = [-1.6 + 3.2 * k / 5 for k in (1, 2, 3, 4)]  # -0.96, -0.32, 0.32, 0.96
    np.testing.assert_allclose(theta.mean(axis=0), expected, atol=0.04)  # se ~0.012


@settings(max_examples=60, deadline=None)
@given(genes, genes, seeds)
def test_crossover_swaps_tails_and_repair_restores_validity(
    a: np.ndarray, b: np.ndarray, seed: int
) -> None:
    c, d = one_point_crossover(a, b, np.random.default_rng(seed))
    cut = int(np.argmax(c != a)) if np.any(c != a) else None
    # each position comes from one parent and the children are complementary
    assert np.all((c == a) | (c == b)) and np.all((d == a) | (d == b))
    assert np.all(np.where(c == a, d == b, d == a) | (a == b))
    if cut is not None:
        np.testing.assert_array_equal(c[cut:], b[cut:])
    assert_valid(repair(TEMPLATE, c))
    assert_valid(repair(TEMPLATE, d))


@settings(max_examples=60, deadline=None)
@given(seeds, st.floats(0.0, 1.0))
def test_mutation_then_repair_is_valid(seed: int, p_m: float) -> None:
    rng = np.random.default_rng(seed)
    parent = random_individual(TEMPLATE, rng)
    child = gaussian_mutation(parent, SIGMA, p_m, rng)
    assert_valid(repair(TEMPLATE, child))


def test_mutation_probability_zero_and_one() -> None:
    rng = np.random.default_rng(0)
    parent = TEMPLATE.parameters
    np.testing.assert_array_equal(gaussian_mutation(parent, SIGMA, 0.0, rng), parent)
    assert np.all(gaussian_mutation(parent, SIGMA, 1.0, rng) != parent)
    with pytest.raises(ValueError, match="p_m must be a probability"):
        gaussian_mutation(parent, SIGMA, 1.5, rng)


@settings(max_examples=25, deadline=None)
@given(seeds, st.integers(2, 8), st.floats(0, 1), st.floats(0, 1), st.integers(0, 1))
def test_next_generation_is_valid_and_keeps_elites(
    seed: int, size: int, p_c: float, p_m: float, elite: int
) -> None:
    rng = np.random.default_rng(seed)
    population = np.stack([random_individual(TEMPLATE, rng) for _ in range(size)])
    fitness = rng.uniform(-1, 5, size)
    children = next_generation(
        population, fitness, TEMPLATE, rng, p_c=p_c, p_m=p_m, sigma=SIGMA, elite=elite
    )
    assert children.shape == population.shape
    for child in children:
        assert_valid(child)
    if elite:
        np.testing.assert_array_equal(children[0], population[np.argmax(fitness)])


def test_roulette_is_proportional_and_handles_non_positive_fitness() -> None:
    rng = np.random.default_rng(1)
    draws = roulette_select([1.0, 3.0, 0.0, -2.0], 20_000, rng)
    counts = np.bincount(draws, minlength=4) / draws.size
    np.testing.assert_allclose(counts, [0.25, 0.75, 0.0, 0.0], atol=0.015)
    uniform = np.bincount(roulette_select([0.0, -1.0], 10_000, rng), minlength=2) / 10_000
    np.testing.assert_allclose(uniform, [0.5, 0.5], atol=0.02)
    with pytest.raises(ValueError, match="finite"):
        roulette_select([1.0, np.nan], 2, rng)


def test_rank_selection_probabilities_by_hand() -> None:
    # ranks from the worst: [3, 1, 2] -> P = 2 r / (P (P + 1)) = r / 6
    np.testing.assert_allclose(rank_probabilities([3.0, 1.0, 2.0]), [3 / 6, 1 / 6, 2 / 6])
    # ties share their mean rank: ranks [1.5, 1.5, 3] of a sum of 6
    np.testing.assert_allclose(rank_probabilities([-4.0, -4.0, 7.0]), [0.25, 0.25, 0.5])
    # only the order matters: a negative fitness with a large common offset, as "commands"
    offset = rank_probabilities([-230.0, -225.0, -229.0, -226.0])
    np.testing.assert_allclose(offset, [0.1, 0.4, 0.2, 0.3])
    draws = rank_select([-230.0, -225.0, -229.0, -226.0], 40_000, np.random.default_rng(2))
    np.testing.assert_allclose(np.bincount(draws) / draws.size, [0.1, 0.4, 0.2, 0.3], atol=0.01)


def test_tournament_selection_by_hand() -> None:
    fitness = [10.0, 30.0, 20.0, 40.0]  # ranks from the worst: 1, 3, 2, 4
    rng = np.random.default_rng(3)
    for k in (1, 2, 3):
        draws = tournament_select(fitness, 40_000, rng, k)
        ranks = np.array([1, 3, 2, 4])
        expected = (ranks**k - (ranks - 1) ** k) / 4**k  # k = 2: [1, 5, 3, 7] / 16
        np.testing.assert_allclose(
            np.bincount(draws, minlength=4) / draws.size, expected, atol=0.01
        )
    # a tournament of 100 entrants (with replacement) practically always contains the best
    assert set(tournament_select(fitness, 500, rng, 100).tolist()) == {3}
    with pytest.raises(ValueError, match="tournament size must be an integer >= 1, got 0"):
        tournament_select(fitness, 2, rng, 0)


@pytest.mark.parametrize("selection", ["rank", "tournament"])
def test_selection_pressure_in_a_generation(selection: str) -> None:
    """Without crossover and mutation, children are copies of the selected parents."""
    population = np.stack([random_individual(TEMPLATE, np.random.default_rng(k)) for k in range(4)])
    fitness = np.array([-230.0, -225.0, -229.0, -226.0])  # negative: roulette would be uniform
    counts = np.zeros(4)
    for seed in range(1000):  # 4000 children: the shares' sd is <= 0.008
        children = next_generation(
            population, fitness, TEMPLATE, np.random.default_rng(seed), p_c=0.0, p_m=0.0,
            sigma=SIGMA, selection=selection, tournament_size=2,
        )  # fmt: skip
        for child in children:
            counts[np.flatnonzero((population == child).all(axis=1))[0]] += 1
    shares = counts / counts.sum()
    expected = [0.1, 0.4, 0.2, 0.3] if selection == "rank" else [1 / 16, 7 / 16, 3 / 16, 5 / 16]
    np.testing.assert_allclose(shares, expected, atol=0.03)


def test_generation_is_reproducible_from_its_seed() -> None:
    population = np.stack([random_individual(TEMPLATE, np.random.default_rng(k)) for k in range(6)])
    fitness = np.arange(6.0)
    kwargs = {"p_c": 0.7, "p_m": 0.2, "sigma": SIGMA, "elite": 1}
    first = next_generation(population, fitness, TEMPLATE, np.random.default_rng(7), **kwargs)
    second = next_generation(population, fitness, TEMPLATE, np.random.default_rng(7), **kwargs)
    np.testing.assert_array_equal(first, second)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"p_c": -0.1}, "p_c"),
        ({"p_m": 2.0}, "p_m"),
        ({"elite": 6}, "elite"),
        ({"selection": "uniform"}, "selection must be one of"),
    ],
)
def test_next_generation_rejects_bad_arguments(kwargs: dict[str, float], match: str) -> None:
    population = np.stack([TEMPLATE.parameters] * 6)
    arguments: dict[str, object] = {"p_c": 0.5, "p_m": 0.1, "sigma": SIGMA, "elite": 0}
    arguments.update(kwargs)
    with pytest.raises(ValueError, match=match):
        next_generation(
            population,
            np.ones(6),
            TEMPLATE,
            np.random.default_rng(0),
            **arguments,  # type: ignore[arg-type]
        )


def test_mutation_sigmas_are_a_fraction_of_each_input_range() -> None:
    # theta spans [-1.6, 1.6] (3.2), d spans [0, 5280]: 12 genes each for 3 sets of 4
    np.testing.assert_allclose(mutation_sigmas(TEMPLATE, 0.05), [0.16] * 12 + [264.0] * 12)
    np.testing.assert_allclose(mutation_sigmas(TEMPLATE, 2.0)[[0, -1]], [6.4, 10560.0])
    for bad in (0.0, -0.1, float("nan"), float("inf")):
        with pytest.raises(
            ValueError, match=rf"^sigma_fraction must be finite and > 0, got {bad}$"
        ):
            mutation_sigmas(TEMPLATE, bad)


def test_random_individual_is_the_repaired_partition_of_its_sorted_draws() -> None:
    """Set j of an input is (c_{j-1}, d_{j-1}, c_j, d_j) of the sorted draws, then repaired."""
    for seed in range(100):
        rng = np.random.default_rng(seed)
        parts = []
        for variable in TEMPLATE.inputs:
            lo, hi = variable.minimum, variable.maximum
            c1, d1, c2, d2 = np.sort(rng.uniform(lo, hi, 4))
            parts.append([lo, lo, c1, d1, c1, d1, c2, d2, c2, d2, hi, hi])
        expected = repair(TEMPLATE, np.concatenate(parts))
        actual = random_individual(TEMPLATE, np.random.default_rng(seed))
        np.testing.assert_array_equal(actual, expected)


def test_roulette_is_proportional_for_a_positive_total_below_one() -> None:
    draws = roulette_select([0.25, 0.05, -1.0], 20_000, np.random.default_rng(4))
    np.testing.assert_allclose(
        np.bincount(draws, minlength=3) / draws.size, [5 / 6, 1 / 6, 0.0], atol=0.015
    )


def test_selection_accepts_one_individual_and_rejects_bad_fitness() -> None:
    rng = np.random.default_rng(0)
    for select in (roulette_select, rank_select, tournament_select):
        np.testing.assert_array_equal(select([2.0], 3, rng), [0, 0, 0])
    message = r"^fitness must be a non-empty 1-D array of finite values, got "
    for bad, shown in (
        ([], r"array\(\[\], dtype=float64\)"),
        ([[1.0, 2.0]], r"array\(\[\[1\., 2\.\]\]\)"),
        ([1.0, np.inf], r"array\(\[ 1., inf\]\)"),
    ):
        for select in (roulette_select, rank_select, tournament_select):
            with pytest.raises(ValueError, match=message + shown + "$"):
                select(bad, 2, rng)


def test_tournament_size_defaults_to_two_and_must_be_an_integer() -> None:
    fitness = [10.0, 30.0, 20.0, 40.0]
    np.testing.assert_array_equal(
        tournament_select(fitness, 50, np.random.default_rng(5)),
        tournament_select(fitness, 50, np.random.default_rng(5), 2),
    )
    for bad in (True, 2.5, 0):
        with pytest.raises(
            ValueError, match=rf"^tournament size must be an integer >= 1, got {bad!r}$"
        ):
            tournament_select(fitness, 2, np.random.default_rng(0), bad)  # type: ignore[arg-type]


def test_crossover_of_two_genes_cuts_after_the_first() -> None:
    for seed in range(20):  # k ~ U{1, n - 1} = 1 whatever the draw
        c, d = one_point_crossover([1.0, 2.0], [3.0, 4.0], np.random.default_rng(seed))
        np.testing.assert_array_equal(c, [1.0, 4.0])
        np.testing.assert_array_equal(d, [3.0, 2.0])
    cuts = [
        int(np.argmax(one_point_crossover(np.zeros(4), np.ones(4), np.random.default_rng(s))[0]))
        for s in range(3000)
    ]
    np.testing.assert_allclose(
        np.bincount(cuts, minlength=4) / 3000, [0, 1 / 3, 1 / 3, 1 / 3], atol=0.03
    )


@pytest.mark.parametrize(
    ("first", "second", "shapes"),
    [([1.0], [2.0], r"\(1,\) and \(1,\)"),
     ([1.0, 2.0], [1.0, 2.0, 3.0], r"\(2,\) and \(3,\)"),
     ([[1.0, 2.0]], [[3.0, 4.0]], r"\(1, 2\) and \(1, 2\)")],
)  # fmt: skip
def test_crossover_rejects_parents_of_bad_shapes(first: list, second: list, shapes: str) -> None:
    with pytest.raises(
        ValueError, match=rf"^parents must be 1-D of one length >= 2, got {shapes}$"
    ):
        one_point_crossover(first, second, np.random.default_rng(0))


def test_mutation_adds_independent_standard_normal_steps_of_sigma() -> None:
    rng = np.random.default_rng(6)
    parent = TEMPLATE.parameters
    steps = np.stack(
        [(gaussian_mutation(parent, SIGMA, 1.0, rng) - parent) / SIGMA for _ in range(400)]
    )
    assert abs(steps.mean()) < 0.02 and abs(steps.std() - 1.0) < 0.02  # 9600 draws: se 0.01
    assert np.all(steps.std(axis=1) > 0.3)  # each gene its own draw, not one step for all
    half = np.stack([gaussian_mutation(parent, SIGMA, 0.5, rng) != parent for _ in range(400)])
    assert abs(half.mean() - 0.5) < 0.02


def test_generation_pairs_parents_in_draw_order() -> None:
    """Without crossover and mutation, the children are the drawn parents, in order."""
    population = np.stack([random_individual(TEMPLATE, np.random.default_rng(k)) for k in range(5)])
    fitness = np.array([1.0, 4.0, 2.0, 0.5, 3.0])
    for selection, draw in (("roulette", roulette_select), ("rank", rank_select)):
        for seed in range(5):
            parents = draw(fitness, 6, np.random.default_rng(seed))  # 5 children: 3 pairs
            children = next_generation(
                population, fitness, TEMPLATE, np.random.default_rng(seed),
                p_c=0.0, p_m=0.0, sigma=SIGMA, selection=selection,
            )  # fmt: skip
            np.testing.assert_array_equal(children, population[parents[:5]])


def test_generation_tournament_size_is_passed_on_and_defaults_to_two() -> None:
    population = np.stack([random_individual(TEMPLATE, np.random.default_rng(k)) for k in range(6)])
    fitness = np.array([1.0, 4.0, 2.0, 0.5, 3.0, 3.5])
    kwargs = {"p_c": 0.5, "p_m": 0.0, "sigma": SIGMA, "selection": "tournament"}
    huge = next_generation(
        population, fitness, TEMPLATE, np.random.default_rng(0), tournament_size=100, **kwargs
    )  # type: ignore[arg-type]
    np.testing.assert_array_equal(huge, np.stack([population[1]] * 6))  # always the best
    for seed in range(3):
        default = next_generation(
            population, fitness, TEMPLATE, np.random.default_rng(seed), **kwargs
        )  # type: ignore[arg-type]
        two = next_generation(
            population, fitness, TEMPLATE, np.random.default_rng(seed), tournament_size=2, **kwargs
        )  # type: ignore[arg-type]
        np.testing.assert_array_equal(default, two)


def test_elites_are_the_fittest_with_ties_broken_by_index() -> None:
    population = np.stack(
        [random_individual(TEMPLATE, np.random.default_rng(k)) for k in range(20)]
    )
    fitness = np.array([0.0, 1.0] * 10)  # an unstable sort would reorder the tied 1s
    children = next_generation(
        population,
        fitness,
        TEMPLATE,
        np.random.default_rng(0),
        p_c=0.5,
        p_m=0.5,
        sigma=SIGMA,
        elite=10,
    )
    np.testing.assert_array_equal(children[:10], population[1::2])


@pytest.mark.parametrize(
    ("kwargs", "fitness", "match"),
    [
        ({"p_c": -0.1}, np.ones(6), r"^p_c must be a probability in \[0, 1\], got -0\.1$"),
        ({"p_m": 2.0}, np.ones(6), r"^p_m must be a probability in \[0, 1\], got 2\.0$"),
        ({"elite": 6}, np.ones(6), r"^elite must be in 0\.\.5 \(population 6\), got 6$"),
        ({"elite": -1}, np.ones(6), r"^elite must be in 0\.\.5 \(population 6\), got -1$"),
        ({}, np.ones(5), r"^population \(6, 24\) and fitness \(5,\) do not match$"),
        ({}, np.ones((6, 1)), r"^population \(6, 24\) and fitness \(6, 1\) do not match$"),
    ],
)
def test_next_generation_error_messages(
    kwargs: dict[str, float], fitness: np.ndarray, match: str
) -> None:
    arguments: dict[str, object] = {"p_c": 0.5, "p_m": 0.1, "sigma": SIGMA, "elite": 0}
    arguments.update(kwargs)
    with pytest.raises(ValueError, match=match):
        next_generation(
            np.stack([TEMPLATE.parameters] * 6), fitness, TEMPLATE, np.random.default_rng(0),
            **arguments,  # type: ignore[arg-type]
        )  # fmt: skip


class _FixedDraws:
    """A stand-in random source whose uniform draws are given (to force equal breakpoints)."""

    def __init__(self, *draws: list[float]) -> None:
        self.draws = list(draws)

    def uniform(self, low: float, high: float, size: int) -> np.ndarray:
        return np.array(self.draws.pop(0), dtype=np.float64)


def test_random_individual_with_coinciding_draws_is_widened_by_repair() -> None:
    """Draws without overlap do not make a partition as drawn; repair widens them."""
    draws = ([0.5, 0.5, 0.5, 0.5], [1000.0, 1000.0, 3000.0, 4000.0])
    actual = random_individual(TEMPLATE, _FixedDraws(*draws))  # type: ignore[arg-type]
    lo, hi = -1.6, 1.6
    theta = [lo, lo, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, hi, hi]
    d = [0.0, 0.0, 1000, 1000, 1000, 1000, 3000, 4000, 3000, 4000, 5280, 5280]
    expected = repair(TEMPLATE, np.array(theta + d))
    np.testing.assert_array_equal(actual, expected)
    assert_valid(actual)
    w = 2e-6 * 3.2  # the widening step on theta: breakpoints 0.5 - 2w, 0.5, 0.5, 0.5 + 2w
    np.testing.assert_allclose(
        TEMPLATE.with_parameters(actual).inputs[0].breakpoints,
        [0.5 - 2 * w, 0.5, 0.5, 0.5 + 2 * w],
        atol=1e-12,
    )
