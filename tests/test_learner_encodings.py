"""Gene encodings: the free breakpoints (optionally log axis) against the paper's 24 genes."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzy_agent import FuzzyActor, InputVariable, handcrafted_actor, load_actor, save
from fuzzy_agent.encodings import (
    FreeEncoding,
    PaperEncoding,
    encoding_from_settings,
)
from fuzzy_agent.genetic import next_generation, one_point_crossover, random_individual
from fuzzy_agent.handcrafted import BALL_SIZE_BREAKPOINTS, THETA_BREAKPOINTS

TEMPLATE = handcrafted_actor()
ENCODINGS = [FreeEncoding(TEMPLATE), FreeEncoding(TEMPLATE, [False, True])]


def two_by_three() -> FuzzyActor:
    """A template with 2 theta sets and 3 ball-size sets (6 free breakpoints)."""
    h = TEMPLATE
    theta = InputVariable.from_breakpoints("theta", -1.6, 1.6, ("Right", "Left"), (-0.2, 0.2))
    rules = np.array([[h.output.index_of("right_turn")] * 3, [h.output.index_of("left_turn")] * 3])
    return FuzzyActor((theta, h.inputs[1]), h.output, rules)


def test_free_genes_are_the_breakpoints_once_each() -> None:
    linear, log = ENCODINGS
    assert linear.n_genes == 8 and PaperEncoding(TEMPLATE).n_genes == 24
    assert FreeEncoding(two_by_three()).n_genes == 2 + 4  # 2 (l - 1) per input
    np.testing.assert_array_equal(
        linear.encode(TEMPLATE.parameters), THETA_BREAKPOINTS + BALL_SIZE_BREAKPOINTS
    )
    expected_log = [math.log(1 + d) for d in BALL_SIZE_BREAKPOINTS]  # 0, ln 4, ln 251, ln 1001
    np.testing.assert_allclose(log.encode(TEMPLATE.parameters)[4:], expected_log, rtol=1e-15)
    np.testing.assert_array_equal(log.encode(TEMPLATE.parameters)[:4], THETA_BREAKPOINTS)
    low, high = log.bounds
    np.testing.assert_allclose(high[4:], math.log(5281.0), rtol=1e-15)
    assert list(low[4:]) == [0.0] * 4 and list(high[:4]) == [1.6] * 4


@pytest.mark.parametrize("encoding", ENCODINGS, ids=["linear", "log"])
def test_round_trip_and_file_formats_stay_exact(encoding: FreeEncoding, tmp_path: Path) -> None:
    params = TEMPLATE.parameters
    decoded = encoding.decode(encoding.encode(params))
    if encoding.log_inputs[1]:
        np.testing.assert_allclose(decoded, params, rtol=1e-12, atol=1e-12)
    else:
        np.testing.assert_array_equal(decoded, params)
    # an actor built from decoded genes is an ordinary actor: its JSON round trip is exact
    actor = TEMPLATE.with_parameters(decoded)
    assert load_actor(save(actor, tmp_path / "a.json")) == actor


def test_every_free_gene_moves_exactly_one_breakpoint_by_its_step() -> None:
    """No pinned gene (a step changes the actor) and no duplicate (it moves the full step)."""
    encoding = FreeEncoding(TEMPLATE)
    genes = np.array([-0.9, -0.4, 0.3, 0.8, 100.0, 600.0, 1500.0, 3000.0])
    base = TEMPLATE.with_parameters(encoding.decode(genes))
    for i in range(genes.size):
        moved = genes.copy()
        moved[i] += 0.05 if i < 4 else 50.0
        actor = TEMPLATE.with_parameters(encoding.decode(encoding.repair(moved)))
        shift = np.concatenate([v.breakpoints for v in actor.inputs]) - np.concatenate(
            [v.breakpoints for v in base.inputs]
        )
        assert np.count_nonzero(shift) == 1 and shift[i] == pytest.approx(moved[i] - genes[i])
    # the paper's encoding, by contrast: a pinned gene changes nothing, a duplicate half
    paper = PaperEncoding(TEMPLATE)
    p = base.parameters
    pinned, duplicate = p.copy(), p.copy()
    pinned[0] += 0.1  # theta.Right's a, pinned to the range end
    duplicate[2] += 0.1  # theta.Right's c, a copy of theta.Zero's a
    np.testing.assert_array_equal(paper.repair(pinned), p)
    assert paper.repair(duplicate)[2] - p[2] == pytest.approx(0.05)


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.floats(-1e4, 1e4, allow_nan=False, allow_infinity=False), min_size=8, max_size=8),
    st.sampled_from([0, 1]),
)
def test_repair_gives_a_valid_partition_and_keeps_valid_genes(values: list[float], k: int) -> None:
    encoding = ENCODINGS[k]
    genes = encoding.repair(np.array(values))
    low, high = encoding.bounds
    assert np.all(genes >= low) and np.all(genes <= high)
    TEMPLATE.with_parameters(encoding.decode(genes))  # raises on an invalid partition
    np.testing.assert_array_equal(encoding.repair(genes), genes)  # valid: bit for bit


@pytest.mark.parametrize("encoding", ENCODINGS, ids=["linear", "log"])
def test_random_genes_are_valid_and_spread_on_the_gene_axis(encoding: FreeEncoding) -> None:
    rng = np.random.default_rng(0)
    genes = np.stack([encoding.random(rng) for _ in range(200)])
    for row in genes:
        TEMPLATE.with_parameters(encoding.decode(row))
    # uniform on the gene axis: on the log axis the smallest ball-size breakpoint is below
    # 20 px in a good share of the individuals, on the pixel axis almost never
    small = np.mean([encoding.decode(row)[12 + 2] < 20 for row in genes])
    assert (small > 0.3) if encoding.log_inputs[1] else (small < 0.05)


def test_crossover_swaps_whole_breakpoints() -> None:
    encoding = FreeEncoding(TEMPLATE, [False, True])
    a = encoding.encode(TEMPLATE.parameters)
    b = a + np.array([0.1, 0.1, 0.1, 0.1, 0.5, 0.2, 0.2, 0.2])  # each stays inside its gap
    for seed in range(10):
        rng = np.random.default_rng(seed)
        child, _ = one_point_crossover(a, b, rng)
        cut = int(np.argmax(child != a))
        np.testing.assert_array_equal(encoding.repair(child), child)  # no blending by repair
        np.testing.assert_array_equal(child, np.concatenate([a[:cut], b[cut:]]))
    children = next_generation(
        np.stack([a, b, a, b]), np.array([1.0, 2.0, 3.0, 4.0]), encoding,
        np.random.default_rng(0), p_c=1.0, p_m=0.0, sigma=np.zeros(8), selection="rank",
    )  # fmt: skip
    for child in children:  # every gene is one parent's, at the same position
        assert np.all((child == a) | (child == b))


def test_settings_round_trip_and_bad_values() -> None:
    for encoding in [*ENCODINGS, PaperEncoding(TEMPLATE)]:
        again = encoding_from_settings(TEMPLATE, encoding.settings())
        assert type(again) is type(encoding) and again.settings() == encoding.settings()
    with pytest.raises(ValueError, match="encoding kind must be one of"):
        encoding_from_settings(TEMPLATE, {"kind": "binary"})
    with pytest.raises(ValueError, match="one flag per input"):
        FreeEncoding(TEMPLATE, [True])
    with pytest.raises(ValueError, match=r"shape \(8,\)"):
        ENCODINGS[0].decode(np.zeros(24))


def test_log_axis_starts_at_the_input_minimum() -> None:
    """On theta in [-1.6, 1.6] a log gene is ln(1 + x + 1.6) (the axis starts at 0)."""
    encoding = FreeEncoding(TEMPLATE, [True, False])
    genes = encoding.encode(TEMPLATE.parameters)
    np.testing.assert_allclose(genes[:4], np.log1p(np.array(THETA_BREAKPOINTS) + 1.6), rtol=1e-15)
    np.testing.assert_array_equal(genes[4:], BALL_SIZE_BREAKPOINTS)
    np.testing.assert_allclose(encoding.decode(genes), TEMPLATE.parameters, rtol=0, atol=1e-12)
    low, high = encoding.bounds
    np.testing.assert_allclose(low, [0.0] * 4 + [0.0] * 4)
    np.testing.assert_allclose(high, [math.log1p(3.2)] * 4 + [5280.0] * 4)


def test_decode_clips_breakpoints_into_the_range_and_repair_clips_genes_to_their_axis() -> None:
    linear = FreeEncoding(TEMPLATE)
    genes = linear.encode(TEMPLATE.parameters)
    beyond = genes.copy()
    beyond[0], beyond[-1] = -5.0, 9000.0  # theta's first below -1.6, d's last above 5280
    inside = genes.copy()
    inside[0], inside[-1] = -1.6, 5280.0
    np.testing.assert_array_equal(linear.decode(beyond), linear.decode(inside))
    np.testing.assert_array_equal(linear.repair(beyond), inside)
    log = FreeEncoding(TEMPLATE, [False, True])
    above = log.encode(TEMPLATE.parameters)
    above[-1] = 20.0  # beyond ln(1 + 5280) = 8.57
    assert log.repair(above)[-1] == log.bounds[1][-1]


def test_sigmas_and_genes_are_checked_with_exact_messages() -> None:
    encoding = FreeEncoding(TEMPLATE)
    np.testing.assert_allclose(encoding.sigmas(0.5), [1.6] * 4 + [2640.0] * 4)
    for bad in (0.0, -1.0, math.inf, math.nan):
        with pytest.raises(
            ValueError, match=rf"^sigma_fraction must be finite and > 0, got {bad}$"
        ):
            encoding.sigmas(bad)
    nan = np.array([0.0, np.nan, 0.5, 1.0, 10.0, 20.0, 30.0, 40.0])
    for method in (encoding.decode, encoding.repair):
        with pytest.raises(
            ValueError,
            match=r"^free genes contain NaN: \[0\.0, nan, 0\.5, 1\.0, 10\.0, 20\.0, 30\.0, 40\.0\]$",
        ):  # noqa: E501
            method(nan)


def test_paper_random_genes_are_the_random_individual() -> None:
    for seed in range(3):
        np.testing.assert_array_equal(
            PaperEncoding(TEMPLATE).random(np.random.default_rng(seed)),
            random_individual(TEMPLATE, np.random.default_rng(seed)),
        )
