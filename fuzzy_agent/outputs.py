"""Output singletons on a command axis, and the nearest-singleton command choice."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzy_agent.terms import FloatArray
from fuzzy_agent.variables import check_name


@dataclass(frozen=True, eq=False)
class SingletonOutput:
    """Named fuzzy singletons :math:`c_m` on one output axis.

    Attributes:
        name: Output variable name.
        names: Singleton names; their order defines the command indices.
        values: Read-only float64 positions :math:`c_m` on the axis.
    """

    name: str
    names: tuple[str, ...]
    values: FloatArray
    _value_list: list[float] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        check_name(self.name, "output variable")
        names = tuple(self.names)
        for singleton in names:
            check_name(singleton, f"output {self.name!r} singleton")
        if len(set(names)) != len(names) or not names:
            raise ValueError(f"output {self.name!r}: names {names} must be unique, non-empty")
        values = np.array(self.values, dtype=np.float64)
        if values.shape != (len(names),) or not np.all(np.isfinite(values)):
            raise ValueError(
                f"output {self.name!r}: values {values.tolist()} must be "
                f"{len(names)} finite numbers"
            )
        values.setflags(write=False)
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "values", values)
        object.__setattr__(self, "_value_list", values.tolist())

    @classmethod
    def from_pairs(cls, name: str, pairs: Sequence[tuple[str, float]]) -> SingletonOutput:
        """Build from ``(singleton name, position)`` pairs."""
        return cls(name, tuple(p[0] for p in pairs), np.array([p[1] for p in pairs]))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, SingletonOutput):
            return NotImplemented
        return (self.name, self.names) == (other.name, other.names) and bool(
            np.array_equal(self.values, other.values)
        )

    __hash__ = None  # type: ignore[assignment]

    @property
    def n_singletons(self) -> int:
        """Number of singletons ``M``."""
        return len(self.names)

    @property
    def span(self) -> tuple[float, float]:
        """Smallest and largest singleton position."""
        return float(self.values.min()), float(self.values.max())

    def index_of(self, singleton: str) -> int:
        """Index of a singleton by name; ValueError lists the allowed names."""
        try:
            return self.names.index(singleton)
        except ValueError:
            raise ValueError(
                f"output {self.name!r} has no singleton {singleton!r}; allowed: {list(self.names)}"
            ) from None

    def nearest(self, crisp: float) -> int:
        """Index of the singleton nearest to ``crisp``; a tie goes to the first listed."""
        best, best_distance = 0, math.inf
        for index, value in enumerate(self._value_list):
            distance = abs(crisp - value)
            if distance < best_distance:
                best, best_distance = index, distance
        return best

    def nearest_batch(self, crisp: ArrayLike) -> NDArray[np.intp]:
        """Vectorised :meth:`nearest`, same tie rule (``argmin`` keeps the first)."""
        a = np.asarray(crisp, dtype=np.float64)
        return np.argmin(np.abs(a[..., None] - self.values), axis=-1)
