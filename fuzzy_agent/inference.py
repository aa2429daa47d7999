r"""The shared inference step of actor and critic: min-AND and a weighted average.

Both the Mamdani actor (equation 2) and the Takagi-Sugeno critic (equation 6)
compute, for state :math:`S = (s_1, s_2)`,

.. math::

    \alpha_i(S) = \min(\mu_{F_1^{j_i}}(s_1), \mu_{F_2^{k_i}}(s_2)), \qquad
    y(S) = \frac{\sum_i \alpha_i(S)\, y_i}{\sum_i \alpha_i(S)},

with rule values :math:`y_i` (singleton positions :math:`c_{m_i}` or critic
consequents :math:`v_i`). Because each input is a partition, only two
neighbour sets per input fire, so at most four rules have
:math:`\alpha_i > 0` and :math:`\sum_i \alpha_i \ge 1/2`. Only those four are
summed, in the same order in the scalar and the batch path, so the two agree
bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from fuzzy_agent.terms import FloatArray
from fuzzy_agent.variables import InputVariable


def check_states(states: ArrayLike) -> FloatArray:
    """Validate a batch of states.

    Args:
        states: Array-like of shape ``(n, 2)``.

    Returns:
        Float64 array ``(n, 2)``.

    Raises:
        ValueError: On a wrong shape or a NaN/inf entry (naming its row).
    """
    array = np.asarray(states, dtype=np.float64)
    if array.ndim != 2 or array.shape[1] != 2:
        raise ValueError(f"states must have shape (n, 2), got {array.shape}")
    finite = np.isfinite(array)
    if not finite.all():
        row = int(np.argmin(finite.all(axis=1)))
        raise ValueError(f"states must be finite; row {row} is {array[row].tolist()}")
    return array


def check_state(state: Sequence[float] | FloatArray) -> tuple[float, float]:
    """Validate one state ``(s1, s2)`` and return it as two Python floats.

    Raises:
        ValueError: If it does not have two entries or one is NaN/inf.
    """
    try:
        first, second = state
        s1, s2 = float(first), float(second)
    except (TypeError, ValueError):
        raise ValueError(f"state must be two numbers (s1, s2), got {state!r}") from None
    if not (math.isfinite(s1) and math.isfinite(s2)):
        raise ValueError(f"state must be finite, got {(s1, s2)}")
    return s1, s2


def weighted_average(
    first: InputVariable, second: InputVariable, rule_values: FloatArray, states: FloatArray
) -> FloatArray:
    """Batch weighted average of rule values, equations (2) and (6).

    Args:
        first: First input.
        second: Second input.
        rule_values: Flat ``(l1 * l2,)`` values, rule ``i = j * l2 + k``.
        states: Validated ``(n, 2)`` states.

    Returns:
        ``(n,)`` outputs.
    """
    j, mu1_low, mu1_high = first.firing_pair(states[:, 0])
    k, mu2_low, mu2_high = second.firing_pair(states[:, 1])
    width = second.n_sets
    rule = j * width + k
    a00 = np.minimum(mu1_low, mu2_low)
    a01 = np.minimum(mu1_low, mu2_high)
    a10 = np.minimum(mu1_high, mu2_low)
    a11 = np.minimum(mu1_high, mu2_high)
    numerator = a00 * rule_values.take(rule)
    numerator += a01 * rule_values.take(rule + 1)
    numerator += a10 * rule_values.take(rule + width)
    numerator += a11 * rule_values.take(rule + width + 1)
    total = a00 + a01
    total += a10
    total += a11
    numerator /= total
    return numerator


def weighted_average_scalar(
    first: InputVariable, second: InputVariable, rule_values: list[float], s1: float, s2: float
) -> float:
    """Scalar twin of :func:`weighted_average` (pure Python, identical bits)."""
    j, mu1_low, mu1_high = first.firing_pair_scalar(s1)
    k, mu2_low, mu2_high = second.firing_pair_scalar(s2)
    width = second.n_sets
    rule = j * width + k
    a00 = min(mu1_low, mu2_low)
    a01 = min(mu1_low, mu2_high)
    a10 = min(mu1_high, mu2_low)
    a11 = min(mu1_high, mu2_high)
    numerator = (
        a00 * rule_values[rule]
        + a01 * rule_values[rule + 1]
        + a10 * rule_values[rule + width]
        + a11 * rule_values[rule + width + 1]
    )
    return numerator / (a00 + a01 + a10 + a11)


def normalised_strengths_scalar(
    first: InputVariable, second: InputVariable, s1: float, s2: float
) -> FloatArray:
    """Scalar twin of :func:`normalised_strengths` for one state (identical bits).

    Returns:
        ``(l1 * l2,)``: the row :func:`normalised_strengths` gives for ``(s1, s2)``.
    """
    j, mu1_low, mu1_high = first.firing_pair_scalar(s1)
    k, mu2_low, mu2_high = second.firing_pair_scalar(s2)
    width = second.n_sets
    rule = j * width + k
    # ``a if a < b else b`` is np.minimum's choice for numbers, signed zeros included.
    a00 = mu1_low if mu1_low < mu2_low else mu2_low
    a01 = mu1_low if mu1_low < mu2_high else mu2_high
    a10 = mu1_high if mu1_high < mu2_low else mu2_low
    a11 = mu1_high if mu1_high < mu2_high else mu2_high
    total = a00 + a01 + a10 + a11
    strengths = np.zeros(first.n_sets * width)
    strengths[rule] = a00 / total
    strengths[rule + 1] = a01 / total
    strengths[rule + width] = a10 / total
    strengths[rule + width + 1] = a11 / total
    return strengths


def normalised_strengths(
    first: InputVariable, second: InputVariable, states: FloatArray
) -> FloatArray:
    r"""Normalised firing strengths :math:`q_i = \alpha_i / \sum_u \alpha_u` of all rules.

    Args:
        first: First input.
        second: Second input.
        states: Validated ``(n, 2)`` states.

    Returns:
        ``(n, l1 * l2)``, rows sum to 1, at most four non-zeros per row.
    """
    j, mu1_low, mu1_high = first.firing_pair(states[:, 0])
    k, mu2_low, mu2_high = second.firing_pair(states[:, 1])
    width = second.n_sets
    rule = j * width + k
    alphas = (
        np.minimum(mu1_low, mu2_low),
        np.minimum(mu1_low, mu2_high),
        np.minimum(mu1_high, mu2_low),
        np.minimum(mu1_high, mu2_high),
    )
    total = alphas[0] + alphas[1] + alphas[2] + alphas[3]
    strengths = np.zeros((states.shape[0], first.n_sets * width))
    rows = np.arange(states.shape[0])
    for offset, alpha in zip((0, 1, width, width + 1), alphas, strict=True):
        strengths[rows, rule + offset] = alpha / total
    return strengths
