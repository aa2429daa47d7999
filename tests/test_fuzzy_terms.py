"""Equation (1) memberships at chosen points: slopes, cores, triangles, vertical edges."""

import warnings

import numpy as np
import pytest

from fuzzy_agent import InputVariable, Trapezoid, trapezoid
from fuzzy_agent.terms import check_quadruple

TRAPEZOID_TABLE = [
    # (a, b, c, d), x, expected mu
    ((0.0, 1.0, 2.0, 4.0), -1.0, 0.0),
    ((0.0, 1.0, 2.0, 4.0), 0.0, 0.0),
    ((0.0, 1.0, 2.0, 4.0), 0.25, 0.25),
    ((0.0, 1.0, 2.0, 4.0), 1.0, 1.0),
    ((0.0, 1.0, 2.0, 4.0), 1.5, 1.0),
    ((0.0, 1.0, 2.0, 4.0), 2.0, 1.0),
    ((0.0, 1.0, 2.0, 4.0), 3.0, 0.5),
    ((0.0, 1.0, 2.0, 4.0), 3.5, 0.25),
    ((0.0, 1.0, 2.0, 4.0), 4.0, 0.0),
    ((0.0, 1.0, 2.0, 4.0), 9.0, 0.0),
    # triangle b == c
    ((-1.0, 0.0, 0.0, 2.0), -0.5, 0.5),
    ((-1.0, 0.0, 0.0, 2.0), 0.0, 1.0),
    ((-1.0, 0.0, 0.0, 2.0), 1.5, 0.25),
    # vertical left edge a == b, vertical right edge c == d
    ((1.0, 1.0, 2.0, 3.0), 0.999, 0.0),
    ((1.0, 1.0, 2.0, 3.0), 1.0, 1.0),
    ((0.0, 1.0, 2.0, 2.0), 2.0, 1.0),
    ((0.0, 1.0, 2.0, 2.0), 2.001, 0.0),
    # a single point
    ((5.0, 5.0, 5.0, 5.0), 5.0, 1.0),
    ((5.0, 5.0, 5.0, 5.0), 5.5, 0.0),
]


@pytest.mark.parametrize(("quadruple", "x", "expected"), TRAPEZOID_TABLE)
def test_trapezoid_table(
    quadruple: tuple[float, float, float, float], x: float, expected: float
) -> None:
    assert float(Trapezoid(*quadruple).membership(x)) == pytest.approx(expected, abs=1e-15)


def test_trapezoid_vectorises_over_inputs_and_sets() -> None:
    quads = np.array([[0.0, 1.0, 2.0, 4.0], [-1.0, 0.0, 0.0, 2.0]])
    x = np.array([-0.5, 0.25, 1.5, 3.0])
    mu = trapezoid(x[:, None], *quads.T)
    assert mu.shape == (4, 2)
    np.testing.assert_allclose(mu, [[0, 0.5], [0.25, 0.875], [1, 0.25], [0.5, 0]])


def test_is_triangle() -> None:
    assert Trapezoid(0, 1, 1, 2).is_triangle
    assert not Trapezoid(0, 1, 1.5, 2).is_triangle


@pytest.mark.parametrize(
    "quadruple",
    [(1.0, 0.0, 2.0, 3.0), (0.0, 2.0, 1.0, 3.0), (0.0, 1.0, 3.0, 2.0), (0.0, 1.0, 2.0, np.nan)],
)
def test_malformed_quadruple_raises_naming_it(quadruple: tuple[float, ...]) -> None:
    with pytest.raises(ValueError, match="quadruple"):
        Trapezoid(*quadruple)


# Partition of [-1.6, 1.6]: Right (-1.6, -1.6, -0.4, -0.1), Zero (-0.4, -0.1, 0.1, 0.4),
# Left (0.1, 0.4, 1.6, 1.6)
PARTITION_TABLE = [
    (-5.0, (1.0, 0.0, 0.0)),  # clamped to -1.6: left shoulder
    (-1.6, (1.0, 0.0, 0.0)),
    (-0.4, (1.0, 0.0, 0.0)),
    (-0.25, (0.5, 0.5, 0.0)),
    (-0.1, (0.0, 1.0, 0.0)),
    (0.0, (0.0, 1.0, 0.0)),
    (0.1, (0.0, 1.0, 0.0)),
    (0.175, (0.0, 0.75, 0.25)),
    (0.4, (0.0, 0.0, 1.0)),
    (1.6, (0.0, 0.0, 1.0)),
    (99.0, (0.0, 0.0, 1.0)),  # clamped to 1.6: right shoulder
]


@pytest.mark.parametrize(("x", "expected"), PARTITION_TABLE)
def test_partition_memberships_table(x: float, expected: tuple[float, float, float]) -> None:
    theta = InputVariable.from_breakpoints(
        "theta", -1.6, 1.6, ("Right", "Zero", "Left"), [-0.4, -0.1, 0.1, 0.4]
    )
    np.testing.assert_allclose(theta.memberships(x), expected, atol=1e-15)
    j, low, high = theta.firing_pair_scalar(x)
    full = np.zeros(3)
    full[j], full[j + 1] = low, high
    assert full.tolist() == theta.memberships(x).tolist()


def test_check_quadruple_messages_name_the_quadruple() -> None:
    check_quadruple(0.0, 0.0, 1.0, 1.0)
    with pytest.raises(
        ValueError,
        match=r"^quadruple: quadruple \(0\.0, 2\.0, 1\.0, 3\.0\) must satisfy a <= b <= c <= d$",
    ):  # noqa: E501
        check_quadruple(0.0, 2.0, 1.0, 3.0)
    with pytest.raises(
        ValueError,
        match=r"^theta\.Left: quadruple \(0\.0, nan, 1\.0, 3\.0\) must be finite numbers$",
    ):  # noqa: E501
        check_quadruple(0.0, float("nan"), 1.0, 3.0, where="theta.Left")


def test_vertical_edges_divide_by_nothing() -> None:
    """A shoulder (a = b or c = d) gives 0 beyond its edge without a division by zero."""
    x = np.array([-1.0, 0.0, 0.5, 1.0, 2.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a 0/0 or x/0 would warn
        np.testing.assert_array_equal(trapezoid(x, 0.0, 0.0, 1.0, 1.0), [0.0, 1.0, 1.0, 1.0, 0.0])
    with pytest.raises(
        ValueError, match=r"^Trapezoid: quadruple \(0, 2, 1, 3\) must satisfy a <= b <= c <= d$"
    ):
        Trapezoid(0, 2, 1, 3)
