r"""The Mamdani fuzzy actor of Gu & Hu (2002), equation (2).

For state :math:`S = (s_1, s_2)` each rule fires with
:math:`\alpha_i = \min(\mu_{F_1^{j_i}}(s_1), \mu_{F_2^{k_i}}(s_2))`; the crisp
output is the centre of area over singletons

.. math::

    a(S) = \frac{\sum_i \alpha_i(S)\, c_{m_i}}{\sum_i \alpha_i(S)},

and the discrete command is the index of the singleton nearest to
:math:`a(S)`; a tie (``a`` exactly half-way) goes to the singleton listed
first in the output. Inputs are clamped into their ranges; NaN/inf raise.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzy_agent.inference import (
    check_state,
    check_states,
    weighted_average,
    weighted_average_scalar,
)
from fuzzy_agent.outputs import SingletonOutput
from fuzzy_agent.rules import RuleTable, as_rule_table
from fuzzy_agent.terms import FloatArray
from fuzzy_agent.variables import (
    InputVariable,
    inputs_from_vector,
    inputs_to_vector,
    parameter_bounds,
)


@dataclass(frozen=True, eq=False)
class FuzzyActor:
    """Two-input fuzzy controller with singleton outputs (immutable).

    Attributes:
        inputs: The two input variables ``(s1, s2)``, each a valid partition.
        output: The output singletons; their order defines command indices.
        rules: ``(l1, l2)`` table of singleton indices.
    """

    inputs: tuple[InputVariable, InputVariable]
    output: SingletonOutput
    rules: RuleTable
    _rule_values: FloatArray = field(init=False, repr=False)
    _rule_value_list: list[float] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if len(self.inputs) != 2 or not all(isinstance(v, InputVariable) for v in self.inputs):
            raise ValueError(f"a FuzzyActor needs exactly two InputVariables, got {self.inputs!r}")
        first, second = self.inputs
        if first.name == second.name:
            raise ValueError(f"input names must differ, both are {first.name!r}")
        rules = as_rule_table(self.rules)
        rules.check(first, second, self.output)
        values = self.output.values[rules.consequents].ravel()
        values.setflags(write=False)
        object.__setattr__(self, "inputs", (first, second))
        object.__setattr__(self, "rules", rules)
        object.__setattr__(self, "_rule_values", values)
        object.__setattr__(self, "_rule_value_list", values.tolist())

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, FuzzyActor):
            return NotImplemented
        return (self.inputs, self.output, self.rules) == (other.inputs, other.output, other.rules)

    __hash__ = None  # type: ignore[assignment]

    @property
    def n_rules(self) -> int:
        """Number of rules ``N = l1 * l2``."""
        return len(self._rule_value_list)

    def crisp(self, state: Sequence[float] | FloatArray) -> float:
        """Crisp output :math:`a(S)` of one state (fast pure-Python path).

        Args:
            state: ``(s1, s2)``.

        Returns:
            The weighted average of the fired rules' singletons.
        """
        s1, s2 = check_state(state)
        return weighted_average_scalar(*self.inputs, self._rule_value_list, s1, s2)

    def crisp_batch(self, states: ArrayLike) -> FloatArray:
        """Crisp outputs of ``(n, 2)`` states; bit-identical to :meth:`crisp`."""
        return weighted_average(*self.inputs, self._rule_values, check_states(states))

    def command(self, state: Sequence[float] | FloatArray) -> int:
        """Index of the singleton nearest to :meth:`crisp` (ties: first listed)."""
        return self.output.nearest(self.crisp(state))

    def command_batch(self, states: ArrayLike) -> NDArray[np.intp]:
        """Commands of ``(n, 2)`` states, ``(n,)`` integers."""
        return self.output.nearest_batch(self.crisp_batch(states))

    @property
    def parameters(self) -> FloatArray:
        """Flat vector of all quadruples (figure 5), length ``4 (l1 + l2)``, a copy."""
        return inputs_to_vector(self.inputs)

    @property
    def parameter_bounds(self) -> tuple[FloatArray, FloatArray]:
        """Per-gene ``(low, high)`` of :attr:`parameters` (the inputs' ranges)."""
        return parameter_bounds(self.inputs)

    def with_parameters(self, vector: ArrayLike, *, repair: bool = False) -> FuzzyActor:
        """A new actor with the given flat vector, same rules and output.

        Args:
            vector: Length ``4 (l1 + l2)``.
            repair: Project each input onto a valid partition; without it an
                invalid vector raises ValueError.

        Returns:
            The new actor.
        """
        first, second = inputs_from_vector(vector, self.inputs, repair=repair)
        return FuzzyActor((first, second), self.output, self.rules)

    def with_rules(self, rules: RuleTable | ArrayLike) -> FuzzyActor:
        """A new actor with another rule table."""
        return FuzzyActor(self.inputs, self.output, as_rule_table(rules))

    def describe_rules(self) -> list[str]:
        """The rules as text, in rule order."""
        return self.rules.describe(*self.inputs, self.output)
