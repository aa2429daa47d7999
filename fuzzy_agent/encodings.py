r"""How an actor's membership functions become the optimiser's gene vector, and back.

Both encodings decode to ordinary trapezoid quadruples (the actor's
:attr:`~fuzzy_agent.actor.FuzzyActor.parameters`), so the JSON and FLL formats do not
depend on the encoding.

- :class:`PaperEncoding` (``"paper"``, figure 5 of the paper): the genes *are* the
  parameters, every quadruple :math:`(a, b, c, d)` of every set, :math:`4 (l_1 + l_2)`
  genes (24 for 3 + 3 sets). With shared slopes most are not free: per input the outer
  :math:`a, b` of the first set and :math:`c, d` of the last are pinned to the range ends
  by repair, and every inner breakpoint is stored twice (:math:`(c_j, d_j)` and
  :math:`(a_{j+1}, b_{j+1})`), which repair averages; so a mutation of one copy moves
  the breakpoint by half, and a crossover cut between the copies blends parents.
- :class:`FreeEncoding` (``"free"``): only the free breakpoints
  :math:`c_1, d_1, \dots, c_{l-1}, d_{l-1}` of each input (:math:`2 (l_n - 1)` genes per
  input, derived from the template's set counts: 8 for 3 + 3 sets), each once. An input
  may be put on a log axis, :math:`g = \ln(1 + x - lo)` (``log_inputs``): for the ball
  size, the handcrafted breakpoints 0, 3, 250, 1000 px are 0, 1.39, 5.53, 6.91 on a
  0 .. 8.57 axis, so one mutation scale fits both the "not visible" and the "near"
  breakpoint. A one-point crossover then swaps whole breakpoints, and a mutation step
  :math:`\sigma_i` is exactly what moves breakpoint :math:`i`.

Every encoding has the same methods: :meth:`Encoding.encode`, :meth:`Encoding.decode`,
:meth:`Encoding.repair` (onto genes that decode to a valid partition; valid genes are
returned unchanged, bit for bit), :meth:`Encoding.random` and :attr:`Encoding.bounds`.
"""

from __future__ import annotations

import abc
from collections.abc import Sequence
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from fuzzy_agent.actor import FuzzyActor
from fuzzy_agent.genetic import random_individual, repair
from fuzzy_agent.terms import FloatArray
from fuzzy_agent.variables import (
    InputVariable,
    partition_from_breakpoints,
    partition_problem,
    repair_partition,
)

ENCODING_KINDS: tuple[str, ...] = ("paper", "free")
"""The selectable encodings (``LearnerConfig.encoding``)."""


class Encoding(abc.ABC):
    """Maps gene vectors to an actor's parameters and back (see the module docstring).

    Args:
        template: The encoding actor (ranges and set counts).
    """

    kind: ClassVar[str]
    """The name that selects this encoding."""

    def __init__(self, template: FuzzyActor) -> None:
        self.template = template

    @property
    def n_genes(self) -> int:
        """Length of a gene vector."""
        return int(self.bounds[0].size)

    @property
    @abc.abstractmethod
    def bounds(self) -> tuple[FloatArray, FloatArray]:
        """Per-gene ``(low, high)`` (the gene's axis over its input's range)."""

    @abc.abstractmethod
    def encode(self, parameters: ArrayLike) -> FloatArray:
        """The genes of a valid actor parameter vector."""

    @abc.abstractmethod
    def decode(self, genes: ArrayLike) -> FloatArray:
        """The actor parameters of valid genes.

        Raises:
            ValueError: If the genes do not decode to a valid partition.
        """

    @abc.abstractmethod
    def repair(self, genes: ArrayLike) -> FloatArray:
        """Genes that decode to a valid actor, nearest to ``genes``; valid genes unchanged."""

    @abc.abstractmethod
    def random(self, rng: np.random.Generator) -> FloatArray:
        """Random valid genes."""

    def settings(self) -> dict[str, Any]:
        """JSON-safe description that :func:`encoding_from_settings` rebuilds."""
        return {"kind": self.kind}

    def sigmas(self, sigma_fraction: float) -> FloatArray:
        r"""Mutation standard deviations :math:`\sigma_i` = ``sigma_fraction`` x gene i's axis."""
        if not (np.isfinite(sigma_fraction) and sigma_fraction > 0.0):
            raise ValueError(f"sigma_fraction must be finite and > 0, got {sigma_fraction!r}")
        low, high = self.bounds
        return sigma_fraction * (high - low)

    def _check_length(self, genes: ArrayLike) -> FloatArray:
        g = np.asarray(genes, dtype=np.float64)
        if g.shape != (self.n_genes,):
            raise ValueError(f"{self.kind} genes must have shape ({self.n_genes},), got {g.shape}")
        if np.any(np.isnan(g)):
            raise ValueError(f"{self.kind} genes contain NaN: {g.tolist()}")
        return g


class PaperEncoding(Encoding):
    """Genes = the actor's flat parameters, 4 per set (the paper's figure 5)."""

    kind = "paper"

    @property
    def bounds(self) -> tuple[FloatArray, FloatArray]:  # noqa: D102
        return self.template.parameter_bounds

    def encode(self, parameters: ArrayLike) -> FloatArray:  # noqa: D102
        return self.template.with_parameters(np.asarray(parameters, dtype=np.float64)).parameters

    def decode(self, genes: ArrayLike) -> FloatArray:  # noqa: D102
        return self.encode(genes)

    def repair(self, genes: ArrayLike) -> FloatArray:  # noqa: D102
        return repair(self.template, genes)

    def random(self, rng: np.random.Generator) -> FloatArray:  # noqa: D102
        return random_individual(self.template, rng)


class FreeEncoding(Encoding):
    r"""Genes = each input's free breakpoints, optionally on a log axis (module docstring).

    Args:
        template: The encoding actor.
        log_inputs: Per input, whether its genes are :math:`\ln(1 + x - lo)` (default: none).
    """

    kind = "free"

    def __init__(self, template: FuzzyActor, log_inputs: Sequence[bool] | None = None) -> None:
        super().__init__(template)
        flags = tuple(bool(v) for v in (log_inputs or [False] * len(template.inputs)))
        if len(flags) != len(template.inputs):
            raise ValueError(
                f"log_inputs needs one flag per input ({len(template.inputs)}), got {flags}"
            )
        self.log_inputs = flags
        self._sizes = [2 * (v.n_sets - 1) for v in template.inputs]

    def _forward(self, variable: InputVariable, log: bool, x: FloatArray) -> FloatArray:
        return np.log1p(x - variable.minimum) if log else x.copy()

    def _backward(self, variable: InputVariable, log: bool, g: FloatArray) -> FloatArray:
        x = np.expm1(g) + variable.minimum if log else g
        return np.clip(x, variable.minimum, variable.maximum)

    def _chunks(self, genes: FloatArray) -> list[FloatArray]:
        return np.split(genes, np.cumsum(self._sizes)[:-1])

    def _parts(self) -> zip[tuple[InputVariable, bool]]:
        return zip(self.template.inputs, self.log_inputs, strict=True)

    @property
    def bounds(self) -> tuple[FloatArray, FloatArray]:  # noqa: D102
        low, high = [], []
        for (variable, log), size in zip(self._parts(), self._sizes, strict=True):
            ends = self._forward(variable, log, np.array([variable.minimum, variable.maximum]))
            low.append(np.full(size, ends[0]))
            high.append(np.full(size, ends[1]))
        return np.concatenate(low), np.concatenate(high)

    def encode(self, parameters: ArrayLike) -> FloatArray:  # noqa: D102
        actor = self.template.with_parameters(np.asarray(parameters, dtype=np.float64))
        return np.concatenate(
            [
                self._forward(variable, log, actual.breakpoints)
                for (variable, log), actual in zip(self._parts(), actor.inputs, strict=True)
            ]
        )

    def decode(self, genes: ArrayLike) -> FloatArray:  # noqa: D102
        g = self._check_length(genes)
        quads = [
            partition_from_breakpoints(
                self._backward(variable, log, chunk), variable.minimum, variable.maximum
            ).ravel()
            for (variable, log), chunk in zip(self._parts(), self._chunks(g), strict=True)
        ]
        return np.concatenate(quads)

    def repair(self, genes: ArrayLike) -> FloatArray:  # noqa: D102
        g = self._check_length(genes)
        low, high = self.bounds
        g = np.clip(g, low, high)
        repaired = []
        for (variable, log), chunk in zip(self._parts(), self._chunks(g), strict=True):
            lo, hi = variable.minimum, variable.maximum
            points = self._backward(variable, log, chunk)
            ends = np.concatenate([[lo, lo], points, [hi, hi]])
            quads = np.lib.stride_tricks.sliding_window_view(ends, 4)[::2]
            if partition_problem(quads, lo, hi) is None:
                repaired.append(chunk)  # valid: unchanged, bit for bit
                continue
            fixed = repair_partition(quads, lo, hi)[:-1, 2:].ravel()
            repaired.append(self._forward(variable, log, fixed))
        out = np.concatenate(repaired)
        self.decode(out)  # raises if rounding on the log axis broke the partition
        return out

    def random(self, rng: np.random.Generator) -> FloatArray:  # noqa: D102
        low, high = self.bounds
        g = rng.uniform(low, high)
        return self.repair(np.concatenate([np.sort(chunk) for chunk in self._chunks(g)]))

    def settings(self) -> dict[str, Any]:  # noqa: D102
        return {"kind": self.kind, "log_inputs": list(self.log_inputs)}


def encoding_from_settings(template: FuzzyActor, settings: dict[str, Any] | None) -> Encoding:
    """Rebuild an encoding from :meth:`Encoding.settings` (None: the paper's).

    Raises:
        ValueError: On an unknown kind.
    """
    settings = settings or {"kind": "paper"}
    kind = settings.get("kind")
    if kind == "paper":
        return PaperEncoding(template)
    if kind == "free":
        return FreeEncoding(template, settings.get("log_inputs"))
    raise ValueError(f"encoding kind must be one of {ENCODING_KINDS}, got {kind!r}")
