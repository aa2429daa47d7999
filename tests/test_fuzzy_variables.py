"""Partitions of unity, their repair (projection) and the GA's flat parameter vector."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzy_agent import (
    MIN_OVERLAP_FRACTION,
    InputVariable,
    inputs_from_vector,
    inputs_to_vector,
    parameter_bounds,
    partition_from_breakpoints,
    partition_problem,
    repair_partition,
)
from fuzzy_agent.handcrafted import handcrafted_inputs

ANY_FLOAT = st.floats(allow_nan=False, allow_infinity=True)
MODERATE = st.floats(-1e6, 1e6, allow_nan=False)


@st.composite
def ranges_and_vectors(draw: st.DrawFn) -> tuple[float, float, np.ndarray]:
    minimum = draw(st.floats(-1e6, 1e6))
    maximum = minimum + draw(st.floats(1e-3, 1e6))
    n_sets = draw(st.integers(2, 6))
    values = draw(
        st.lists(st.one_of(ANY_FLOAT, MODERATE), min_size=4 * n_sets, max_size=4 * n_sets)
    )
    return minimum, maximum, np.array(values)


def dense_grid(quads: np.ndarray, minimum: float, maximum: float) -> np.ndarray:
    points = quads.ravel()
    midpoints = (points[:-1] + points[1:]) / 2
    return np.concatenate([np.linspace(minimum, maximum, 2001), points, midpoints])


def assert_partition_of_unity(variable: InputVariable) -> None:
    quads = variable.quadruples
    assert np.all(np.diff(quads, axis=1) >= 0), "a <= b <= c <= d"
    assert partition_problem(quads, variable.minimum, variable.maximum) is None
    grid = dense_grid(quads, variable.minimum, variable.maximum)
    mu = variable.memberships(grid)
    np.testing.assert_allclose(mu.sum(axis=1), 1.0, rtol=0, atol=1e-12)
    firing = (mu > 0).sum(axis=1)
    assert firing.min() >= 1 and firing.max() <= 2
    j, low, high = variable.firing_pair(grid)
    rebuilt = np.zeros_like(mu)
    rows = np.arange(len(grid))
    rebuilt[rows, j], rebuilt[rows, j + 1] = low, high
    assert np.array_equal(rebuilt, mu), "the two-set fast path equals equation (1) bit for bit"


@settings(max_examples=300, deadline=None)
@given(ranges_and_vectors())
def test_repair_always_yields_a_valid_partition(case: tuple[float, float, np.ndarray]) -> None:
    minimum, maximum, values = case
    quads = repair_partition(values, minimum, maximum)
    assert quads.shape == (values.size // 4, 4)
    assert quads[0, 0] == quads[0, 1] == minimum and quads[-1, 2] == quads[-1, 3] == maximum
    names = tuple(f"S{j}" for j in range(len(quads)))
    assert_partition_of_unity(InputVariable("x", minimum, maximum, names, quads))


@settings(max_examples=200, deadline=None)
@given(ranges_and_vectors())
def test_repair_leaves_a_valid_partition_unchanged(case: tuple[float, float, np.ndarray]) -> None:
    minimum, maximum, values = case
    valid = repair_partition(values, minimum, maximum)
    again = repair_partition(valid, minimum, maximum)
    assert again.tobytes() == valid.tobytes()


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.floats(0, 1), min_size=2, max_size=10).filter(lambda v: len(v) % 2 == 0),
)
def test_repair_keeps_breakpoint_partitions(fractions: list[float]) -> None:
    minimum, maximum = -1.6, 1.6
    step = 3.2 / (len(fractions) + 1)
    # sorted points with every overlap at least a small positive width
    points = minimum + step * (np.arange(len(fractions)) + np.array(fractions) * 0.9 + 0.05)
    quads = partition_from_breakpoints(points, minimum, maximum)
    assert repair_partition(quads, minimum, maximum).tobytes() == quads.tobytes()
    assert repair_partition(quads.ravel(), minimum, maximum).tobytes() == quads.tobytes()


def test_repair_examples() -> None:
    # unordered, out of range, disagreeing shared slopes: clip to [0, 1] -> [1, 0, 1, 1 |
    # 0.5, 0.1, 0.9, 0.7 | 1, 1, 1, 1]; c1 = (1 + 0.5) / 2, d1 = (1 + 0.1) / 2,
    # c2 = (0.9 + 1) / 2, d2 = (0.7 + 1) / 2; sorted: 0.55, 0.75, 0.85, 0.95
    quads = repair_partition([5, -3, 2, 9, 0.5, 0.1, 0.9, 0.7, 3, 3, 3, 3], 0.0, 1.0)
    expected = [[0, 0, 0.55, 0.75], [0.55, 0.75, 0.85, 0.95], [0.85, 0.95, 1, 1]]
    np.testing.assert_allclose(quads, expected, rtol=0, atol=1e-15)
    # all collapsed onto one point: overlaps widened to twice the minimum
    collapsed = repair_partition(np.full(12, 0.5), 0.0, 1.0)
    overlaps = collapsed[:-1, 3] - collapsed[:-1, 2]
    assert np.all(overlaps >= MIN_OVERLAP_FRACTION)
    assert partition_problem(collapsed, 0.0, 1.0) is None
    # infinities clip to the range ends
    ends = repair_partition(
        [-np.inf, np.inf, np.inf, np.inf, -np.inf, np.inf, np.inf, np.inf], 0, 1
    )
    assert partition_problem(ends, 0.0, 1.0) is None


@pytest.mark.parametrize(
    ("values", "message"),
    [
        (np.full(8, np.nan), "NaN"),
        (np.zeros(6), "shape"),
        (np.zeros(4), "at least 2"),
        (np.zeros((3, 3)), "shape"),
    ],
)
def test_repair_rejects(values: np.ndarray, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        repair_partition(values, 0.0, 1.0)


def test_repair_rejects_bad_range() -> None:
    with pytest.raises(ValueError, match="range"):
        repair_partition(np.zeros(8), 1.0, 1.0)


@pytest.mark.parametrize(
    ("quads", "message"),
    [
        ([[0, 0, 0.2, 0.4], [0.2, 0.4, 1, 1.5]], "right shoulder"),
        ([[0.1, 0.1, 0.2, 0.4], [0.2, 0.4, 1, 1]], "left shoulder"),
        ([[0, 0, 0.2, 0.4], [0.3, 0.4, 1, 1]], "shared slope"),
        ([[0, 0, 0.4, 0.2], [0.4, 0.2, 1, 1]], "sorted"),
        ([[0, 0, 0.4, 0.4], [0.4, 0.4, 1, 1]], "overlaps"),
        ([[0, 0, 0.2, np.inf], [0.2, np.inf, 1, 1]], "finite"),
        ([[0, 0, 1, 1]], "l >= 2"),
    ],
)
def test_invalid_partitions_are_named(quads: list[list[float]], message: str) -> None:
    problem = partition_problem(np.array(quads, dtype=float), 0.0, 1.0)
    assert problem is not None and message in problem
    with pytest.raises(ValueError, match="repair_partition"):
        InputVariable("x", 0.0, 1.0, tuple(f"S{j}" for j in range(len(quads))), np.array(quads))


def test_from_breakpoints_builds_shared_slopes() -> None:
    variable = InputVariable.from_breakpoints("d", 0, 10, ("S", "M", "L"), [1, 2, 5, 8])
    np.testing.assert_array_equal(variable.quadruples, [[0, 0, 1, 2], [1, 2, 5, 8], [5, 8, 10, 10]])
    np.testing.assert_array_equal(variable.breakpoints, [1, 2, 5, 8])
    assert_partition_of_unity(variable)
    with pytest.raises(ValueError, match="sorted"):
        InputVariable.from_breakpoints("d", 0, 10, ("S", "M", "L"), [1, 2, 8, 5])
    with pytest.raises(ValueError, match="even-length"):
        InputVariable.from_breakpoints("d", 0, 10, ("S", "M", "L"), [1, 2, 8])


def test_variable_validation_messages() -> None:
    quads = partition_from_breakpoints([0.3, 0.6], 0.0, 1.0)
    with pytest.raises(ValueError, match="unique"):
        InputVariable("x", 0.0, 1.0, ("A", "A"), quads)
    with pytest.raises(ValueError, match="shape"):
        InputVariable("x", 0.0, 1.0, ("A", "B", "C"), quads)
    with pytest.raises(ValueError, match="identifier"):
        InputVariable("bad name", 0.0, 1.0, ("A", "B"), quads)
    with pytest.raises(ValueError, match="reserved"):
        InputVariable("x", 0.0, 1.0, ("A", "very"), quads)
    with pytest.raises(ValueError, match="range"):
        InputVariable("x", 1.0, 0.0, ("A", "B"), quads)
    variable = InputVariable("x", 0.0, 1.0, ("A", "B"), quads)
    assert variable.index_of("B") == 1
    with pytest.raises(ValueError, match=r"no set 'C'; allowed: \['A', 'B'\]"):
        variable.index_of("C")
    with pytest.raises(ValueError, match="read-only"):
        variable.quadruples[0, 0] = 5.0


def test_flat_vector_round_trip_and_layout() -> None:
    inputs = handcrafted_inputs()
    vector = inputs_to_vector(inputs)
    assert vector.shape == (4 * (3 + 3),)
    np.testing.assert_array_equal(vector[:4], inputs[0].quadruples[0])
    np.testing.assert_array_equal(vector[12:16], inputs[1].quadruples[0])
    assert inputs_from_vector(vector, inputs) == inputs
    low, high = parameter_bounds(inputs)
    assert low[:12].tolist() == [-1.6] * 12 and high[12:].tolist() == [5280.0] * 12
    with pytest.raises(ValueError, match=r"shape \(24,\)"):
        inputs_from_vector(vector[:-1], inputs)
    shuffled = np.random.default_rng(1).permutation(vector)
    with pytest.raises(ValueError, match="not a valid partition"):
        inputs_from_vector(shuffled, inputs)
    repaired = inputs_from_vector(shuffled, inputs, repair=True)
    for variable in repaired:
        assert_partition_of_unity(variable)


def test_python_keywords_are_reserved_names() -> None:
    quads = partition_from_breakpoints([0.3, 0.6], 0.0, 1.0)
    avoid = r"avoid \['and', 'any', 'extremely', 'false', 'if', 'inf', 'is', 'nan', 'none', 'not', 'or', 'seldom', 'somewhat', 'then', 'true', 'very', 'with'\]"  # noqa: E501
    with pytest.raises(ValueError, match=rf"^input variable name 'class' is reserved; {avoid}$"):
        InputVariable("class", 0.0, 1.0, ("A", "B"), quads)
    with pytest.raises(ValueError, match=rf"^input 'x' set name 'lambda' is reserved; {avoid}$"):
        InputVariable("x", 0.0, 1.0, ("A", "lambda"), quads)
    with pytest.raises(
        ValueError, match=r"^input 'x': range \[1\.0, 0\.0\] must be finite with min < max$"
    ):
        InputVariable("x", 1.0, 0.0, ("A", "B"), quads)


def test_variable_stores_floats_and_a_tuple_of_names() -> None:
    variable = InputVariable("x", 0, 10, ["A", "B"], [[0, 0, 3, 6], [3, 6, 10, 10]])  # type: ignore[arg-type]
    assert type(variable.minimum) is float and type(variable.maximum) is float
    assert variable.set_names == ("A", "B")
    assert variable.quadruples.dtype == np.float64
    np.testing.assert_array_equal(variable.clamp([-5, 5, 15]), [0.0, 5.0, 10.0])


def test_variables_are_equal_only_with_equal_names_ranges_sets_and_quadruples() -> None:
    quads = partition_from_breakpoints([0.3, 0.6], 0.0, 1.0)
    variable = InputVariable("x", 0.0, 1.0, ("A", "B"), quads)
    assert variable == InputVariable("x", 0.0, 1.0, ("A", "B"), quads.copy())
    assert variable != InputVariable("y", 0.0, 1.0, ("A", "B"), quads)
    assert variable != InputVariable("x", 0.0, 1.0, ("A", "C"), quads)
    assert variable != variable.with_quadruples(partition_from_breakpoints([0.3, 0.7], 0.0, 1.0))


def test_with_quadruples_checks_unless_asked_to_repair() -> None:
    variable = InputVariable(
        "x", 0.0, 1.0, ("A", "B"), partition_from_breakpoints([0.3, 0.6], 0.0, 1.0)
    )
    swapped = [0.0, 0.0, 0.6, 0.3, 0.6, 0.3, 1.0, 1.0]
    with pytest.raises(
        ValueError,
        match=r"^input 'x' is not a valid partition: core points b1, c1, d1, \.\.\., hi must be sorted, got \[0\.0, 0\.6, 0\.3, 1\.0\] \(repair_partition\(\) fixes arbitrary quadruples\)$",
    ):  # noqa: E501
        variable.with_quadruples(swapped)
    np.testing.assert_array_equal(
        variable.with_quadruples(swapped, repair=True).quadruples,
        [[0, 0, 0.3, 0.6], [0.3, 0.6, 1, 1]],
    )
    with pytest.raises(
        ValueError, match=r"^input 'x': 2 set names need quadruples of shape \(2, 4\), got \(12,\)$"
    ):
        variable.with_quadruples(np.zeros(12))


@pytest.mark.parametrize(
    ("quads", "problem"),
    [
        (np.zeros((2, 3)), "expected shape (l, 4) with l >= 2 sets, got (2, 3)"),
        ([[0, 0.5, 0.5, 0.75], [0.5, 0.75, 1, 1]], "first set must be a left shoulder a = b = 0.0, got [0.0, 0.5, 0.5, 0.75]"),
        ([[0, 0, 0.25, 0.5], [0.25, 0.5, 0.75, 1]], "last set must be a right shoulder c = d = 1.0, got [0.25, 0.5, 0.75, 1.0]"),
        ([[0, 0, 0.25, 0.5], [0.25, 0.5, 0.75, 0.8], [0.75, 0.8, 0.9, 1]], "last set must be a right shoulder c = d = 1.0, got [0.75, 0.8, 0.9, 1.0]"),
        (
            [[0, 0, 0.25, 0.5], [0.3, 0.5, 0.6, 0.7], [0.6, 0.7, 1, 1]],
            "set 0 (c, d) = [0.25, 0.5] must equal set 1 (a, b) = [0.3, 0.5] (shared slope)",
        ),
        (
            [[0, 0, 0.25, 0.5], [0.25, 0.5, 0.75, 0.75], [0.75, 0.75, 1, 1]],
            "neighbour overlaps d_j - c_j = [0.25, 0.0] must be >= 1e-06",
        ),
    ],
)  # fmt: skip
def test_partition_problems_are_named_exactly(quads: list[list[float]], problem: str) -> None:
    assert partition_problem(quads, 0.0, 1.0) == problem


def test_partition_from_breakpoints_messages() -> None:
    for bad, shown in (
        ([], r"array\(\[\], dtype=float64\)"),
        ([[1, 2], [5, 8]], r"array\(\[\[1\., 2\.\],\n       \[5\., 8\.\]\]\)"),
    ):
        with pytest.raises(
            ValueError,
            match=rf"^breakpoints must be a flat even-length list \(>= 2\), got {shown}$",
        ):
            partition_from_breakpoints(bad, 0.0, 10.0)
    with pytest.raises(
        ValueError,
        match=r"^breakpoints \[1\.0, 2\.0, 8\.0, 5\.0\] do not make a partition: core points b1, c1, d1, \.\.\., hi must be sorted, got \[0\.0, 1\.0, 2\.0, 8\.0, 5\.0, 10\.0\]$",
    ):  # noqa: E501
        partition_from_breakpoints([1, 2, 8, 5], 0.0, 10.0)


def test_repair_messages_name_repair_partition() -> None:
    with pytest.raises(
        ValueError, match=r"^repair_partition: range \[1\.0, 1\.0\] must be finite with min < max$"
    ):
        repair_partition(np.zeros(8), 1.0, 1.0)
    for shape in ((4, 2), (6,)):
        with pytest.raises(
            ValueError,
            match=rf"^repair_partition: expected at least 2 quadruples, shape \(l, 4\) or \(4 l,\), got shape \({shape[0]},{' ' + str(shape[1]) if len(shape) > 1 else ''}\)$",
        ):  # noqa: E501
            repair_partition(np.zeros(shape), 0.0, 1.0)


def test_repair_widening_by_hand() -> None:
    """Breakpoint k moves by ceil(k / 2) w (w = 2e-6 of the range) in the shifted frame."""
    w = 2e-6
    # all four breakpoints at 0.5: shifted frame [0.5, 0.5 - w, 0.5 - w, 0.5 - 2w], sorted,
    # shifted back: [0.5 - 2w, 0.5, 0.5, 0.5 + 2w]
    np.testing.assert_allclose(
        repair_partition(np.full(12, 0.5), 0.0, 1.0),
        [[0, 0, 0.5 - 2 * w, 0.5], [0.5 - 2 * w, 0.5, 0.5, 0.5 + 2 * w], [0.5, 0.5 + 2 * w, 1, 1]],
        rtol=0, atol=1e-15,
    )  # fmt: skip
    # all at the top: clipped to 1 - 2w in the shifted frame, so the last lands on 1
    np.testing.assert_allclose(
        repair_partition(np.full(12, 1.0), 0.0, 1.0),
        [[0, 0, 1 - 2 * w, 1 - w], [1 - 2 * w, 1 - w, 1 - w, 1], [1 - w, 1, 1, 1]],
        rtol=0, atol=1e-15,
    )  # fmt: skip
    # an overlap of exactly the minimum (1e-6) is kept, not widened
    exact = repair_partition([[0.3, 0.3, 0, 1e-6], [0, 1e-6, 1, 1]], 0.0, 1.0)
    np.testing.assert_array_equal(exact, [[0, 0, 0, 1e-6], [0, 1e-6, 1, 1]])


def test_flat_vector_of_three_inputs() -> None:
    first, second = handcrafted_inputs()
    third = InputVariable(
        "z", -1.0, 1.0, ("N", "P"), partition_from_breakpoints([-0.5, 0.5], -1.0, 1.0)
    )
    inputs = (first, second, third)
    vector = inputs_to_vector(inputs)
    assert vector.shape == (32,)
    assert inputs_from_vector(vector, inputs) == inputs
