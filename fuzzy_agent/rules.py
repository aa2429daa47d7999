r"""The rule table: one consequent per pair of input sets.

Rule :math:`R_i`, :math:`i = j \cdot l_2 + k` (row-major), reads
``IF s1 is F_1^j AND s2 is F_2^k THEN a is c_{m_i}``; the table stores
:math:`m_i` as an integer array of shape ``(l1, l2)``: row = set of the first
input, column = set of the second input, value = index of an output singleton.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzy_agent.outputs import SingletonOutput
from fuzzy_agent.variables import InputVariable

IntArray = NDArray[np.intp]


@dataclass(frozen=True, eq=False)
class RuleTable:
    """Consequent indices of the ``l1 x l2`` rules.

    Attributes:
        consequents: Read-only integer array ``(l1, l2)``; entry ``[j, k]`` is
            the output singleton of the rule ``s1 is set j AND s2 is set k``.
    """

    consequents: IntArray

    def __post_init__(self) -> None:
        raw = np.asarray(self.consequents)
        if raw.ndim != 2 or 0 in raw.shape:
            raise ValueError(f"rule table must be a non-empty 2-D array, got shape {raw.shape}")
        if raw.dtype.kind not in "iu" and not (
            raw.dtype.kind == "f" and np.all(np.isfinite(raw)) and np.all(raw == np.round(raw))
        ):
            raise ValueError(f"rule table entries must be integers, got {raw.tolist()}")
        table = raw.astype(np.intp)
        if np.any(table < 0):
            raise ValueError(f"rule table entries must be >= 0, got {table.tolist()}")
        table.setflags(write=False)
        object.__setattr__(self, "consequents", table)

    @classmethod
    def from_names(
        cls,
        rows: Sequence[Sequence[str]],
        first: InputVariable,
        second: InputVariable,
        output: SingletonOutput,
    ) -> RuleTable:
        """Build from singleton names, one row per set of ``first``.

        Args:
            rows: ``rows[j][k]`` names the singleton for ``first`` set j, ``second`` set k.
            first: First input variable.
            second: Second input variable.
            output: The output whose singleton names are allowed.

        Returns:
            The validated table.
        """
        table = cls(np.array([[output.index_of(name) for name in row] for row in rows]))
        table.check(first, second, output)
        return table

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, RuleTable):
            return NotImplemented
        return bool(np.array_equal(self.consequents, other.consequents))

    __hash__ = None  # type: ignore[assignment]

    @property
    def shape(self) -> tuple[int, int]:
        """``(l1, l2)``."""
        rows, columns = self.consequents.shape
        return rows, columns

    def check(self, first: InputVariable, second: InputVariable, output: SingletonOutput) -> None:
        """Raise unless the table fits the inputs' set counts and the output size.

        Args:
            first: First input variable (rows).
            second: Second input variable (columns).
            output: Output singletons (values).

        Raises:
            ValueError: Naming the expected shape or the out-of-range entries.
        """
        expected = (first.n_sets, second.n_sets)
        if self.shape != expected:
            raise ValueError(
                f"rule table shape {self.shape} must be ({first.name} sets, {second.name} sets)"
                f" = {expected}"
            )
        if np.any(self.consequents >= output.n_singletons):
            raise ValueError(
                f"rule table entries {self.consequents.tolist()} must be < "
                f"{output.n_singletons} (singletons {list(output.names)})"
            )

    def describe(
        self, first: InputVariable, second: InputVariable, output: SingletonOutput
    ) -> list[str]:
        """The rules as text, ``if theta is Left and d is Small then command is left_turn``.

        Args:
            first: First input variable.
            second: Second input variable.
            output: Output singletons.

        Returns:
            One string per rule, in rule order ``i = j * l2 + k``.
        """
        self.check(first, second, output)
        return [
            f"if {first.name} is {first.set_names[j]} and {second.name} is "
            f"{second.set_names[k]} then {output.name} is {output.names[m]}"
            for (j, k), m in np.ndenumerate(self.consequents)
        ]


def as_rule_table(table: RuleTable | ArrayLike) -> RuleTable:
    """Accept a :class:`RuleTable` or an integer array-like."""
    return table if isinstance(table, RuleTable) else RuleTable(np.asarray(table))
