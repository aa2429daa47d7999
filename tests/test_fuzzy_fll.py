"""Exactness against pyfuzzylite (a test-only reference) through the FLL export."""

import numpy as np
import pytest

from fuzzy_agent import (
    FuzzyActor,
    FuzzyCritic,
    InputVariable,
    SingletonOutput,
    handcrafted_actor,
    repair_partition,
    to_fll,
)

_saved_error_state = np.geterr()
fl = pytest.importorskip("fuzzylite")
np.seterr(**_saved_error_state)  # importing fuzzylite silences numpy errors process-wide

TOLERANCE = 1e-12


def random_input(rng: np.random.Generator, name: str) -> InputVariable:
    n_sets = int(rng.integers(2, 6))
    low = rng.uniform(-100, 100)
    span = 10 ** rng.uniform(-1, 4)
    raw = rng.uniform(low - 0.2 * span, low + 1.2 * span, 4 * n_sets)
    quads = repair_partition(raw, low, low + span)
    return InputVariable(name, low, low + span, tuple(f"S{j}" for j in range(n_sets)), quads)


def random_actor(rng: np.random.Generator) -> FuzzyActor:
    first, second = random_input(rng, "s1"), random_input(rng, "s2")
    n_out = int(rng.integers(1, 7))
    names = tuple(f"m{m}" for m in range(n_out))
    output = SingletonOutput("command", names, rng.uniform(-5, 5, n_out))
    rules = rng.integers(0, n_out, (first.n_sets, second.n_sets))
    return FuzzyActor((first, second), output, rules)


def probe_states(rng: np.random.Generator, inputs: tuple[InputVariable, ...], n: int) -> np.ndarray:
    """Every pair of breakpoints/range ends/outside points, then random points mixed with them."""
    specials, randoms = [], []
    for variable in inputs:
        span = variable.maximum - variable.minimum
        specials.append(
            np.concatenate(
                [variable.quadruples.ravel(), [variable.minimum - span, variable.maximum + span]]
            )
        )
        randoms.append(rng.uniform(variable.minimum - 0.1 * span, variable.maximum + 0.1 * span, n))
    grid = np.stack(np.meshgrid(*specials), axis=-1).reshape(-1, 2)
    mixed = np.stack(randoms, axis=1)
    for column, special in enumerate(specials):
        pick = rng.random(n) < 0.3
        mixed[pick, column] = rng.choice(special, int(pick.sum()))
    return np.concatenate([grid, mixed])


def fuzzylite_outputs(fll: str, states: np.ndarray) -> np.ndarray:
    engine = fl.FllImporter().from_string(fll)
    engine.input_values = states
    with np.errstate(divide="ignore", invalid="ignore"):  # fuzzylite evaluates all branches
        engine.process()
    return np.asarray(engine.output_values[:, 0], dtype=np.float64)


def test_random_actors_match_fuzzylite_exactly() -> None:
    rng = np.random.default_rng(20020721)
    total = 0
    for _ in range(40):
        actor = random_actor(rng)
        states = probe_states(rng, actor.inputs, 500)
        ours = actor.crisp_batch(states)
        reference = fuzzylite_outputs(to_fll(actor), states)
        assert np.all(np.isfinite(reference))
        np.testing.assert_allclose(ours, reference, rtol=0, atol=TOLERANCE)
        total += len(states)
    assert total > 20_000


def test_handcrafted_actor_matches_fuzzylite_on_a_dense_grid() -> None:
    actor = handcrafted_actor()
    theta = np.linspace(-1.8, 1.8, 181)
    size = np.concatenate([np.linspace(-10, 60, 71), np.geomspace(60, 6000, 60)])
    states = np.stack(np.meshgrid(theta, size), axis=-1).reshape(-1, 2)
    states = np.concatenate([states, probe_states(np.random.default_rng(0), actor.inputs, 100)])
    reference = fuzzylite_outputs(to_fll(actor, "handcrafted"), states)
    np.testing.assert_allclose(actor.crisp_batch(states), reference, rtol=0, atol=TOLERANCE)


def test_critic_matches_fuzzylite_takagi_sugeno() -> None:
    rng = np.random.default_rng(7)
    for _ in range(10):
        inputs = (random_input(rng, "theta"), random_input(rng, "d"))
        critic = FuzzyCritic(inputs, rng.normal(size=inputs[0].n_sets * inputs[1].n_sets))
        states = probe_states(rng, inputs, 300)
        reference = fuzzylite_outputs(to_fll(critic), states)
        np.testing.assert_allclose(critic.value(states), reference, rtol=0, atol=TOLERANCE)
