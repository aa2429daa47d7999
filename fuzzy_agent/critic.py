r"""The Takagi-Sugeno fuzzy critic of Gu & Hu (2002), equation (6).

.. math::

    V(S) = \sum_i q_i(S)\, v_i, \qquad
    q_i(S) = \frac{\alpha_i(S)}{\sum_u \alpha_u(S)}, \quad
    \alpha_i = \min(\mu_{F_1^{j_i}}(s_1), \mu_{F_2^{k_i}}(s_2)),

with the same partition machinery and rule order ``i = j * l2 + k`` as the
actor. The input sets are fixed; the consequents :math:`v` are a plain float64
array that a learner updates in place (e.g. TD: ``critic.consequents += beta *
eps * q``). No learning happens here.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from fuzzy_agent.inference import check_states, normalised_strengths, weighted_average
from fuzzy_agent.terms import FloatArray
from fuzzy_agent.variables import InputVariable


class FuzzyCritic:
    """Two-input Takagi-Sugeno value function with constant consequents.

    Args:
        inputs: The two input variables, each a valid partition (fixed).
        consequents: Rule values ``v_i``, shape ``(l1 * l2,)`` or ``(l1, l2)``;
            copied into a float64 array of shape ``(l1 * l2,)``.

    Attributes:
        inputs: The two input variables.
        consequents: Writable float64 array ``(l1 * l2,)``. Update it in place
            (``critic.consequents += step``); assigning copies into the same
            array after checking the shape.
    """

    __slots__ = ("inputs", "_consequents")

    def __init__(self, inputs: tuple[InputVariable, InputVariable], consequents: ArrayLike) -> None:
        if len(inputs) != 2 or not all(isinstance(v, InputVariable) for v in inputs):
            raise ValueError(f"a FuzzyCritic needs exactly two InputVariables, got {inputs!r}")
        first, second = inputs
        self.inputs: tuple[InputVariable, InputVariable] = (first, second)
        self._consequents = np.zeros(first.n_sets * second.n_sets)
        self.consequents = np.asarray(consequents, dtype=np.float64)

    @property
    def consequents(self) -> FloatArray:
        """Rule values ``v``, ``(l1 * l2,)``, updated in place by a learner."""
        return self._consequents

    @consequents.setter
    def consequents(self, values: ArrayLike) -> None:
        first, second = self.inputs
        array = np.asarray(values, dtype=np.float64)
        n_rules = first.n_sets * second.n_sets
        if array.shape not in ((n_rules,), (first.n_sets, second.n_sets)):
            raise ValueError(
                f"critic consequents must have shape ({n_rules},) or "
                f"({first.n_sets}, {second.n_sets}), got {array.shape}"
            )
        if not np.all(np.isfinite(array)):
            raise ValueError(f"critic consequents must be finite, got {array.tolist()}")
        if array is not self._consequents:
            self._consequents[...] = array.ravel()

    @classmethod
    def constant(cls, inputs: tuple[InputVariable, InputVariable], value: float) -> FuzzyCritic:
        """A critic whose every consequent is ``value``."""
        return cls(inputs, np.full(inputs[0].n_sets * inputs[1].n_sets, float(value)))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, FuzzyCritic):
            return NotImplemented
        return self.inputs == other.inputs and bool(
            np.array_equal(self.consequents, other.consequents)
        )

    __hash__ = None  # type: ignore[assignment]

    @property
    def n_rules(self) -> int:
        """Number of rules ``N = l1 * l2``."""
        return int(self.consequents.size)

    def strengths(self, states: ArrayLike) -> FloatArray:
        """Normalised rule strengths :math:`q(S)`.

        Args:
            states: One state ``(2,)`` or a batch ``(n, 2)``.

        Returns:
            ``(N,)`` or ``(n, N)``; each row sums to 1 with at most 4 non-zeros.
        """
        array = np.asarray(states, dtype=np.float64)
        batch = check_states(array.reshape(1, -1) if array.ndim == 1 else array)
        q = normalised_strengths(*self.inputs, batch)
        return q[0] if array.ndim == 1 else q

    def value(self, states: ArrayLike) -> FloatArray:
        r"""Value :math:`V(S) = \sum_i q_i(S) v_i` (the current consequents).

        Args:
            states: One state ``(2,)`` or a batch ``(n, 2)``.

        Returns:
            A float64 scalar for one state, else ``(n,)``.
        """
        array = np.asarray(states, dtype=np.float64)
        batch = check_states(array.reshape(1, -1) if array.ndim == 1 else array)
        values = weighted_average(*self.inputs, self.consequents, batch)
        return values[0] if array.ndim == 1 else values

    def __repr__(self) -> str:
        return f"FuzzyCritic(inputs={self.inputs!r}, consequents={self.consequents!r})"

    def copy(self) -> FuzzyCritic:
        """An independent copy (consequents copied)."""
        return FuzzyCritic(self.inputs, self.consequents.copy())
