r"""Input variables whose fuzzy sets form a partition of unity, and the GA's flat vector.

**Valid partition.** An input with range :math:`[lo, hi]` and :math:`l \ge 2`
trapezoids :math:`(a_j, b_j, c_j, d_j)`, :math:`j = 1..l`, ordered along the
axis, is a valid partition when

1. every vertex is finite, :math:`a_1 = b_1 = lo` (left shoulder) and
   :math:`c_l = d_l = hi` (right shoulder);
2. neighbours share their slope: :math:`(c_j, d_j) = (a_{j+1}, b_{j+1})` for
   :math:`j < l`;
3. the core points are sorted, with a strict overlap of at least
   ``MIN_OVERLAP_FRACTION * (hi - lo)`` between neighbours:

   .. math::

       lo = b_1 \le c_1 < d_1 \le c_2 < d_2 \le \dots \le c_{l-1} < d_{l-1} \le hi.

Such a partition is fixed by its :math:`2(l - 1)` *breakpoints*
:math:`c_1, d_1, \dots, c_{l-1}, d_{l-1}`. On :math:`[c_j, d_j]` only sets
:math:`j` and :math:`j+1` are non-zero and
:math:`\mu_j + \mu_{j+1} = \frac{d_j - s}{d_j - c_j} + \frac{s - c_j}{d_j - c_j} = 1`;
elsewhere exactly one set is 1. So :math:`\sum_j \mu_j(s) = 1` (up to rounding),
at most two sets fire and every input fires at least one. The strict overlap
rules out a jump where two neighbours would both be 1 at one point.

Inputs are clamped into :math:`[lo, hi]` before evaluation, so the first and
last sets act as shoulders beyond the range.

**Flat vector** (figure 5 of the paper): the quadruples of every set of every
input concatenated, ``[a_1, b_1, c_1, d_1, a_2, ...]`` of the first input, then
the second; length :math:`4 (l_1 + l_2)`. :func:`repair_partition` projects any
real vector (e.g. after crossover or mutation) onto a valid partition.
"""

from __future__ import annotations

import bisect
import keyword
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzy_agent.terms import FloatArray, trapezoid

MIN_OVERLAP_FRACTION = 1e-6
"""Smallest allowed overlap ``d_j - c_j`` of two neighbour sets, as a fraction of the range."""

_REPAIR_OVERLAP_FRACTION = 2 * MIN_OVERLAP_FRACTION  # margin so rounding cannot undercut it
_NAME_PATTERN = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
RESERVED_NAMES = frozenset(
    {"if", "is", "and", "or", "then", "with", "not", "any", "very", "somewhat", "seldom"}
    | {"extremely", "none", "true", "false", "nan", "inf"}
)
"""Words that cannot name a variable or set (keywords and hedges of fuzzylite's rule language)."""


def check_name(name: str, what: str) -> None:
    """Raise unless ``name`` is an identifier usable in FLL rules.

    Args:
        name: The proposed name.
        what: What is being named, for the error message.

    Raises:
        ValueError: If ``name`` is not an identifier or is a reserved word.
    """
    if not isinstance(name, str) or not _NAME_PATTERN.fullmatch(name):
        raise ValueError(f"{what} name {name!r} must be an identifier ([A-Za-z_][A-Za-z0-9_]*)")
    if name.lower() in RESERVED_NAMES or keyword.iskeyword(name):
        raise ValueError(f"{what} name {name!r} is reserved; avoid {sorted(RESERVED_NAMES)}")


def _check_range(minimum: float, maximum: float, where: str) -> None:
    if not (math.isfinite(minimum) and math.isfinite(maximum) and minimum < maximum):
        raise ValueError(f"{where}: range [{minimum}, {maximum}] must be finite with min < max")


def _as_quadruples(values: ArrayLike, where: str) -> FloatArray:
    array = np.asarray(values, dtype=np.float64)
    if array.ndim == 1 and array.size % 4 == 0:
        array = array.reshape(-1, 4)
    if array.ndim != 2 or array.shape[1] != 4 or array.shape[0] < 2:
        raise ValueError(
            f"{where}: expected at least 2 quadruples, shape (l, 4) or (4 l,), "
            f"got shape {np.shape(values)}"
        )
    return array


def partition_problem(quadruples: ArrayLike, minimum: float, maximum: float) -> str | None:
    """Say why ``quadruples`` is not a valid partition of ``[minimum, maximum]``.

    Args:
        quadruples: Array of shape ``(l, 4)``, one ``(a, b, c, d)`` per set.
        minimum: Lower end of the range.
        maximum: Upper end of the range.

    Returns:
        ``None`` if valid, else a sentence naming the first violated condition.
    """
    q = np.asarray(quadruples, dtype=np.float64)
    if q.ndim != 2 or q.shape[1] != 4 or q.shape[0] < 2:
        return f"expected shape (l, 4) with l >= 2 sets, got {q.shape}"
    if not np.all(np.isfinite(q)):
        return f"vertices must be finite, got {q.tolist()}"
    if not (q[0, 0] == q[0, 1] == minimum):
        return f"first set must be a left shoulder a = b = {minimum}, got {q[0].tolist()}"
    if not (q[-1, 2] == q[-1, 3] == maximum):
        return f"last set must be a right shoulder c = d = {maximum}, got {q[-1].tolist()}"
    for j in range(q.shape[0] - 1):
        if q[j, 2] != q[j + 1, 0] or q[j, 3] != q[j + 1, 1]:
            return (
                f"set {j} (c, d) = {q[j, 2:].tolist()} must equal set {j + 1} (a, b) = "
                f"{q[j + 1, :2].tolist()} (shared slope)"
            )
    points = np.concatenate([[minimum], q[:-1, 2:].ravel(), [maximum]])
    if np.any(np.diff(points) < 0):
        return f"core points b1, c1, d1, ..., hi must be sorted, got {points.tolist()}"
    overlaps = q[:-1, 3] - q[:-1, 2]
    min_overlap = MIN_OVERLAP_FRACTION * (maximum - minimum)
    if np.any(overlaps < min_overlap):
        return f"neighbour overlaps d_j - c_j = {overlaps.tolist()} must be >= {min_overlap}"
    return None


def partition_from_breakpoints(
    breakpoints: ArrayLike, minimum: float, maximum: float
) -> FloatArray:
    """Build the quadruples of a partition from its breakpoints.

    Args:
        breakpoints: ``[c_1, d_1, ..., c_{l-1}, d_{l-1}]``, length ``2 (l - 1)``.
        minimum: Lower end of the range.
        maximum: Upper end of the range.

    Returns:
        Quadruples, shape ``(l, 4)``; set ``j`` is ``(c_{j-1}, d_{j-1}, c_j, d_j)``
        with ``c_0 = d_0 = minimum`` and ``c_l = d_l = maximum``.

    Raises:
        ValueError: If the result is not a valid partition.
    """
    points = np.asarray(breakpoints, dtype=np.float64)
    if points.ndim != 1 or points.size < 2 or points.size % 2:
        raise ValueError(f"breakpoints must be a flat even-length list (>= 2), got {points!r}")
    ends = np.concatenate([[minimum, minimum], points, [maximum, maximum]])
    quads = np.lib.stride_tricks.sliding_window_view(ends, 4)[::2].copy()
    problem = partition_problem(quads, minimum, maximum)
    if problem:
        raise ValueError(f"breakpoints {points.tolist()} do not make a partition: {problem}")
    return quads


def repair_partition(values: ArrayLike, minimum: float, maximum: float) -> FloatArray:
    r"""Project any real quadruples onto a valid partition of ``[minimum, maximum]``.

    Steps: clip every vertex into the range; take breakpoint :math:`c_j` as the
    mean of :math:`c_j` and :math:`a_{j+1}` (likewise :math:`d_j` and
    :math:`b_{j+1}`); sort the breakpoints; if some overlap
    :math:`d_j - c_j` is below the minimum, widen it by shifting breakpoint
    :math:`k` by :math:`\lceil k/2 \rceil w` after sorting them in that shifted
    frame. The first set's :math:`a, b` and the last set's :math:`c, d` are
    replaced by the range ends. A valid partition is returned unchanged
    (bit for bit).

    Args:
        values: ``l >= 2`` quadruples, shape ``(l, 4)`` or flat ``(4 l,)``; any
            order and magnitude, ``inf`` allowed.
        minimum: Lower end of the range.
        maximum: Upper end of the range.

    Returns:
        Valid quadruples, shape ``(l, 4)``.

    Raises:
        ValueError: On NaN, a bad shape or a bad range.
    """
    _check_range(minimum, maximum, "repair_partition")
    q = _as_quadruples(values, "repair_partition")
    if np.any(np.isnan(q)):
        raise ValueError(f"repair_partition: NaN in quadruples {q.tolist()}")
    q = np.clip(q, minimum, maximum)
    if partition_problem(q, minimum, maximum) is None:
        return q
    points = np.sort(((q[:-1, 2:] + q[1:, :2]) / 2).ravel())
    width = _REPAIR_OVERLAP_FRACTION * (maximum - minimum)
    if np.any(points[1::2] - points[::2] < MIN_OVERLAP_FRACTION * (maximum - minimum)):
        shift = ((np.arange(points.size) + 1) // 2) * width
        top = maximum - (q.shape[0] - 1) * width
        points = np.clip(np.sort(np.clip(points - shift, minimum, top)) + shift, minimum, maximum)
    return partition_from_breakpoints(points, minimum, maximum)


@dataclass(frozen=True, eq=False)
class InputVariable:
    """A named input with a range and named fuzzy sets forming a valid partition.

    Attributes:
        name: Variable name (an identifier, used in rules and FLL).
        minimum: Lower end of the range; smaller inputs are clamped to it.
        maximum: Upper end of the range; larger inputs are clamped to it.
        set_names: One name per set, in axis order (left to right).
        quadruples: Read-only float64 array ``(l, 4)`` of ``(a, b, c, d)``.
    """

    name: str
    minimum: float
    maximum: float
    set_names: tuple[str, ...]
    quadruples: FloatArray
    _left: list[float] = field(init=False, repr=False)
    _right: list[float] = field(init=False, repr=False)
    _width: list[float] = field(init=False, repr=False)
    _left_array: FloatArray = field(init=False, repr=False)
    _right_array: FloatArray = field(init=False, repr=False)
    _width_array: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        check_name(self.name, "input variable")
        minimum, maximum = float(self.minimum), float(self.maximum)
        _check_range(minimum, maximum, f"input {self.name!r}")
        names = tuple(self.set_names)
        for set_name in names:
            check_name(set_name, f"input {self.name!r} set")
        if len(set(names)) != len(names):
            raise ValueError(f"input {self.name!r}: set names {names} must be unique")
        quads = np.array(self.quadruples, dtype=np.float64)
        if quads.shape != (len(names), 4):
            raise ValueError(
                f"input {self.name!r}: {len(names)} set names need quadruples of shape "
                f"({len(names)}, 4), got {quads.shape}"
            )
        problem = partition_problem(quads, minimum, maximum)
        if problem:
            raise ValueError(
                f"input {self.name!r} is not a valid partition: {problem} "
                "(repair_partition() fixes arbitrary quadruples)"
            )
        quads.setflags(write=False)
        left, right = quads[:-1, 2].copy(), quads[:-1, 3].copy()
        width = right - left
        for attribute, value in {
            "minimum": minimum,
            "maximum": maximum,
            "set_names": names,
            "quadruples": quads,
            "_left": left.tolist(),
            "_right": right.tolist(),
            "_width": width.tolist(),
            "_left_array": left,
            "_right_array": right,
            "_width_array": width,
        }.items():
            object.__setattr__(self, attribute, value)

    @classmethod
    def from_breakpoints(
        cls,
        name: str,
        minimum: float,
        maximum: float,
        set_names: Sequence[str],
        breakpoints: ArrayLike,
    ) -> InputVariable:
        """Build a partition from its breakpoints ``[c_1, d_1, ..., c_{l-1}, d_{l-1}]``.

        Args:
            name: Variable name.
            minimum: Lower end of the range.
            maximum: Upper end of the range.
            set_names: ``l`` set names in axis order.
            breakpoints: ``2 (l - 1)`` sorted points, see the module docstring.

        Returns:
            The input variable.
        """
        quads = partition_from_breakpoints(breakpoints, minimum, maximum)
        return cls(name, minimum, maximum, tuple(set_names), quads)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, InputVariable):
            return NotImplemented
        return (
            (self.name, self.minimum, self.maximum, self.set_names)
            == (other.name, other.minimum, other.maximum, other.set_names)
        ) and bool(np.array_equal(self.quadruples, other.quadruples))

    __hash__ = None  # type: ignore[assignment]

    @property
    def n_sets(self) -> int:
        """Number of fuzzy sets ``l``."""
        return len(self.set_names)

    @property
    def breakpoints(self) -> FloatArray:
        """The ``2 (l - 1)`` breakpoints ``[c_1, d_1, ..., c_{l-1}, d_{l-1}]``."""
        return self.quadruples[:-1, 2:].ravel()

    def index_of(self, set_name: str) -> int:
        """Position of a set by name.

        Args:
            set_name: A name in :attr:`set_names`.

        Returns:
            Its index.

        Raises:
            ValueError: If the name is unknown; the message lists the allowed names.
        """
        try:
            return self.set_names.index(set_name)
        except ValueError:
            raise ValueError(
                f"input {self.name!r} has no set {set_name!r}; allowed: {list(self.set_names)}"
            ) from None

    def with_quadruples(self, quadruples: ArrayLike, *, repair: bool = False) -> InputVariable:
        """Copy with new quadruples (same name, range and set names).

        Args:
            quadruples: ``(l, 4)`` or flat ``(4 l,)``.
            repair: Project onto a valid partition first (see :func:`repair_partition`).

        Returns:
            The new input variable.
        """
        quads = np.asarray(quadruples, dtype=np.float64)
        if repair:
            quads = repair_partition(quads, self.minimum, self.maximum)
        elif quads.ndim == 1 and quads.size == 4 * self.n_sets:
            quads = quads.reshape(-1, 4)
        return InputVariable(self.name, self.minimum, self.maximum, self.set_names, quads)

    def clamp(self, x: ArrayLike) -> FloatArray:
        """Clamp inputs into ``[minimum, maximum]``."""
        return np.clip(np.asarray(x, dtype=np.float64), self.minimum, self.maximum)

    def memberships(self, x: ArrayLike) -> FloatArray:
        """Membership of every set by equation (1), after clamping.

        Args:
            x: Inputs, any shape ``s``.

        Returns:
            Array of shape ``s + (l,)``.
        """
        q = self.quadruples
        return trapezoid(self.clamp(x)[..., None], q[:, 0], q[:, 1], q[:, 2], q[:, 3])

    def firing_pair(self, x: FloatArray) -> tuple[NDArray[np.intp], FloatArray, FloatArray]:
        r"""The two neighbour sets that can fire, for a batch of finite inputs.

        For clamped :math:`s \in (c_j, c_{j+1}]` (or :math:`s \le c_1`, then
        :math:`j = 1`) only sets :math:`j` and :math:`j + 1` can be non-zero:
        :math:`\mu_j = \mathrm{clip}(\frac{d_j - s}{d_j - c_j})`,
        :math:`\mu_{j+1} = \mathrm{clip}(\frac{s - c_j}{d_j - c_j})`, bit for bit
        the values of equation (1).

        Args:
            x: Float64 inputs, shape ``(n,)``, finite.

        Returns:
            ``(j, mu_j, mu_{j+1})`` each of shape ``(n,)``, ``j`` 0-based.
        """
        s = np.clip(x, self.minimum, self.maximum)
        j = np.searchsorted(self._left_array, s, side="left")
        j -= 1
        np.maximum(j, 0, out=j)
        width = self._width_array.take(j)
        low = self._right_array.take(j) - s
        low /= width
        np.clip(low, 0.0, 1.0, out=low)
        high = s - self._left_array.take(j)
        high /= width
        np.clip(high, 0.0, 1.0, out=high)
        return j, low, high

    def firing_pair_scalar(self, x: float) -> tuple[int, float, float]:
        """Scalar twin of :meth:`firing_pair`, identical bits, no numpy.

        Args:
            x: A finite input.

        Returns:
            ``(j, mu_j, mu_{j+1})``.
        """
        s = min(max(x, self.minimum), self.maximum)
        j = max(bisect.bisect_left(self._left, s) - 1, 0)
        width = self._width[j]
        low = min(max((self._right[j] - s) / width, 0.0), 1.0)
        high = min(max((s - self._left[j]) / width, 0.0), 1.0)
        return j, low, high


def inputs_to_vector(inputs: Sequence[InputVariable]) -> FloatArray:
    """Concatenate all quadruples of all inputs (figure 5), length ``4 * sum(l_n)``."""
    return np.concatenate([variable.quadruples.ravel() for variable in inputs])


def inputs_from_vector(
    vector: ArrayLike, template: Sequence[InputVariable], *, repair: bool = False
) -> tuple[InputVariable, ...]:
    """Split a flat vector into inputs shaped like ``template``.

    Args:
        vector: Length ``4 * sum(l_n)`` for the template's set counts.
        template: Inputs giving names, ranges and set counts.
        repair: Project each input onto a valid partition (else invalid raises).

    Returns:
        New input variables.

    Raises:
        ValueError: On a wrong length or, without ``repair``, an invalid partition.
    """
    flat = np.asarray(vector, dtype=np.float64)
    sizes = [4 * variable.n_sets for variable in template]
    if flat.shape != (sum(sizes),):
        raise ValueError(
            f"parameter vector must have shape ({sum(sizes)},) = 4 x sets {sizes}, got {flat.shape}"
        )
    chunks = np.split(flat, np.cumsum(sizes)[:-1])
    return tuple(v.with_quadruples(c, repair=repair) for v, c in zip(template, chunks, strict=True))


def parameter_bounds(inputs: Sequence[InputVariable]) -> tuple[FloatArray, FloatArray]:
    """Per-gene lower and upper bounds (each input's range) of the flat vector.

    Args:
        inputs: The inputs encoded in the vector.

    Returns:
        ``(low, high)``, each of the flat vector's length.
    """
    low = np.concatenate([np.full(4 * v.n_sets, v.minimum) for v in inputs])
    high = np.concatenate([np.full(4 * v.n_sets, v.maximum) for v in inputs])
    return low, high
