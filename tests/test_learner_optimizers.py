"""The ask/tell optimisers: contract, determinism, state round trip, and that they optimise."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any, Literal, get_args

import numpy as np
import pytest

from fuzzy_agent import handcrafted_actor
from fuzzy_agent.encodings import Encoding, FreeEncoding, PaperEncoding
from fuzzy_agent.genetic import next_generation, random_individual
from fuzzy_agent.learner import LearnerConfig
from fuzzy_agent.learner import config as config_module
from fuzzy_agent.optimizers import (
    OPTIMIZERS,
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


KINDS = [*OPTIMIZERS, "ga-rank-free", "ga-tournament-freelog", "cmaes-freelog"]
"""Every optimiser of the table, then variants: an optimiser, a GA selection rule and a free
encoding (log: ball size on log1p)."""


def encoding_of(kind: str) -> Encoding:
    if kind.endswith("freelog"):
        return FreeEncoding(TEMPLATE, [False, True])
    return FreeEncoding(TEMPLATE) if kind.endswith("free") else PaperEncoding(TEMPLATE)


def make(kind: str, n: int = 0, size: int = 6) -> Optimizer:
    if kind in OPTIMIZERS:  # built as a learner run builds it: from its config
        config = LearnerConfig(population=size, p_m=0.3, sigma_fraction=0.1, elite=1,
                               selection="roulette", fitness="td", encoding="paper",
                               log_ball_size=False, budget_steps=None)  # fmt: skip
        optimizer = OPTIMIZERS[kind].from_config(
            config, TEMPLATE, seed(n), random_population(size), PaperEncoding(TEMPLATE)
        )
        assert optimizer.kind == kind
        return optimizer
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


def ga(**kwargs: Any) -> GeneticOptimizer:
    arguments: dict[str, Any] = {
        "initial": random_population(6), "p_c": 0.7, "p_m": 0.3, "sigma_fraction": 0.1, "elite": 1,
    }  # fmt: skip
    arguments.update(kwargs)
    return GeneticOptimizer(TEMPLATE, seed(), **arguments)


def test_ga_breeds_with_its_selection_rule_and_tournament_size() -> None:
    population = random_population(6)
    fitness = closeness(population)
    huge = ga(
        initial=population, p_c=0.0, p_m=0.0, elite=0, selection="tournament", tournament_size=100
    )
    huge.tell(fitness)  # 100 entrants practically always include the best
    np.testing.assert_array_equal(huge.ask(), np.stack([population[np.argmax(fitness)]] * 6))
    default, two = ga(selection="tournament"), ga(selection="tournament", tournament_size=2)
    assert default.tournament_size == 2
    for optimizer in (default, two):
        optimizer.tell(closeness(optimizer.ask()))
    np.testing.assert_array_equal(default.ask(), two.ask())
    assert ga(elite=0).elite == 0 and ga(tournament_size=1).tournament_size == 1


def test_optimisers_keep_the_template_and_the_encoding_they_are_given() -> None:
    free = FreeEncoding(TEMPLATE, [False, True])
    for optimizer in (
        ga(encoding=free),
        CMAESOptimizer(TEMPLATE, seed(), mean=TARGET, population=4, sigma0=1.0, encoding=free),
    ):
        assert optimizer.template is TEMPLATE
        assert optimizer.encoding is free
        assert optimizer.settings()["encoding"] == free.settings()
    assert ga(encoding=free.settings()).encoding.settings() == free.settings()


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"selection": "best"}, "selection must be one of ('roulette', 'rank', 'tournament'), got 'best'"),
        ({"tournament_size": True}, "tournament_size must be an integer >= 1, got True"),
        ({"tournament_size": 2.0}, "tournament_size must be an integer >= 1, got 2.0"),
        ({"tournament_size": 0}, "tournament_size must be an integer >= 1, got 0"),
        ({"p_c": 1.5}, "p_c must be a probability in [0, 1], got 1.5"),
        ({"p_m": -0.5}, "p_m must be a probability in [0, 1], got -0.5"),
        ({"elite": 6}, "elite must be in 0..5, got 6"),
        ({"elite": -1}, "elite must be in 0..5, got -1"),
    ],
)  # fmt: skip
def test_ga_arguments_are_refused_exactly(kwargs: dict[str, Any], message: str) -> None:
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        ga(**kwargs)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"mean": TARGET[:-1]}, "mean must have 24 genes, got shape (23,)"),
        ({"population": 4.0}, "CMA-ES population must be an integer >= 3, got 4.0"),
        ({"population": True}, "CMA-ES population must be an integer >= 3, got True"),
        ({"sigma0": 0.0}, "sigma0 must be in (0, 1], got 0.0"),
        ({"sigma0": float("nan")}, "sigma0 must be in (0, 1], got nan"),
    ],
)  # fmt: skip
def test_cmaes_arguments_are_refused_exactly(kwargs: dict[str, Any], message: str) -> None:
    arguments: dict[str, Any] = {"mean": TARGET, "population": 3, "sigma0": 1.0}
    CMAESOptimizer(TEMPLATE, seed(), **arguments).ask()  # the limits themselves are allowed
    arguments.update(kwargs)
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        CMAESOptimizer(TEMPLATE, seed(), **arguments)


def test_cmaes_draws_only_inside_ask_and_tell_and_records_its_version() -> None:
    import cma

    optimizer = make("cmaes", size=5)
    message = r"^CMA-ES drew a random number outside ask\(\) and tell\(\)$"
    with pytest.raises(RuntimeError, match=message):
        optimizer._es.ask()  # a draw from the cma object itself, outside ask()
    optimizer.ask()
    with pytest.raises(RuntimeError, match=message):
        optimizer._es.ask()
    optimizer.tell(closeness(optimizer.ask()))
    with pytest.raises(RuntimeError, match=message):
        optimizer._es.ask()
    assert optimizer.progress()["cma_version"] == cma.__version__


def test_cmaes_samples_are_not_mirrored() -> None:
    """cma draws no mirrored samples (CMA_mirrors off: repair breaks their pairing)."""
    optimizer = CMAESOptimizer(TEMPLATE, seed(), mean=TARGET, population=6, sigma0=0.01)
    assert optimizer._es.sp.lam_mirr == 0  # mirrored samples per generation


def test_restore_refuses_a_state_that_does_not_fit() -> None:
    state = make("ga").state_dict()
    state["progress"]["population"] = state["progress"]["population"][:3]
    with pytest.raises(ValueError, match=r"^population shape \(3, 24\) != \(6, 24\)$"):
        optimizer_from_state_dict(state, TEMPLATE)
    cmaes = make("cmaes")
    run(cmaes, 2)
    state = cmaes.state_dict()
    state["generation"] = 3
    with pytest.raises(ValueError, match=r"^generation 3 != 2 told generations$"):
        optimizer_from_state_dict(state, TEMPLATE)
    with pytest.raises(
        ValueError, match=r"^optimizer state kind must be one of \['cmaes', 'ga'\], got None$"
    ):
        optimizer_from_state_dict([1, 2], TEMPLATE)  # type: ignore[arg-type]


def test_the_configs_optimiser_choices_are_the_tables_names() -> None:
    assert get_args(config_module.OptimizerKind) == tuple(OPTIMIZERS)
    assert tuple(OPTIMIZERS) == config_module.OPTIMIZER_KINDS
    with pytest.raises(ImportError, match=r"the choices \('ga', 'cmaes', 'random'\) are not the "
                       r"names of fuzzy_agent.optimizers.OPTIMIZERS \('ga', 'cmaes'\): list each"):  # fmt: skip
        config_module._check_choices(
            Literal["ga", "cmaes", "random"], OPTIMIZERS, "fuzzy_agent.optimizers.OPTIMIZERS"
        )


def test_an_optimiser_in_the_config_but_not_the_table_fails_at_import(tmp_path: Path) -> None:
    """The tie that broke silently: --optimizer random ran the GA."""
    root = Path(__file__).resolve().parents[1]
    for package in ("aibo_common", "envs", "assets", "fuzzy_agent"):
        shutil.copytree(root / package, tmp_path / package,
                        ignore=shutil.ignore_patterns("__pycache__"))  # fmt: skip
    config = tmp_path / "fuzzy_agent" / "learner" / "config.py"
    text = config.read_text()
    assert text.count('OptimizerKind = Literal["ga", "cmaes"]') == 1
    config.write_text(text.replace('Literal["ga", "cmaes"]', 'Literal["ga", "cmaes", "random"]'))
    done = subprocess.run(
        [sys.executable, "-c", "import fuzzy_agent.learner"], cwd=tmp_path, capture_output=True,
        text=True, env={"PYTHONPATH": str(tmp_path), "PATH": ""}, timeout=300,
    )  # fmt: skip
    assert done.returncode == 1
    assert done.stderr.strip().splitlines()[-1] == (
        "ImportError: fuzzy_agent.learner.config: the choices ('ga', 'cmaes', 'random') are "
        "not the names of fuzzy_agent.optimizers.OPTIMIZERS ('ga', 'cmaes'): list each in "
        "both, in the same order (the Literal is the CLI's choices, the table what runs)"
    )
