r"""Critic learning of Gu & Hu (2002): TD(:math:`\lambda`) on the fuzzy critic, equations (5)-(9).

The critic is the Takagi-Sugeno system :math:`V(S) = \sum_u q_u(S)\, v_u` of
:mod:`fuzzy_agent.critic` (equation 6); only its consequents :math:`v` learn.
At every step the TD error, the internal reinforcement, is

.. math::

    \varepsilon_t = r_t + \gamma V(S_{t+1}) - V(S_t), \qquad (5)

with :math:`V(S_{t+1}) = 0` when :math:`S_{t+1}` is a true termination (the
ball is reached, the robot fell) and the bootstrap kept at a truncation (the
time limit). Two update forms are selectable, both applied *after* the traces
have been updated with the current state :math:`S_t`:

``"paper"`` (equations 8 and 9 as printed)
    .. math::

        e_t(u) = \gamma\lambda\, e_{t-1}(u) + [q_u(S_t) > 0], \qquad
        v_u \leftarrow v_u + \beta\, \varepsilon_t\, q_u(S_t)\, e_t(u).

    A rule that does not fire now is not updated, whatever its trace.

``"textbook"`` (linear TD(:math:`\lambda`) with accumulating traces)
    .. math::

        e_t(u) = \gamma\lambda\, e_{t-1}(u) + q_u(S_t), \qquad
        v_u \leftarrow v_u + \beta\, \varepsilon_t\, e_t(u).

With :math:`\lambda = 0` both reduce to TD(0), equation (7):
:math:`v_u \leftarrow v_u + \beta\, \varepsilon_t\, q_u(S_t)`.

**Bounded traces.** The paper keeps traces "only for a limited time". Here a
trace that has decayed below :data:`TRACE_THRESHOLD` (``1e-4``) after the
:math:`\gamma\lambda` decay is set to exactly 0, so with
:math:`\gamma\lambda < 1` a rule untriggered for
:math:`\lceil \log(10^{-4}) / \log(\gamma\lambda) \rceil` steps drops out. Traces
are reset to 0 at the start of every episode (:meth:`TDLearner.reset`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from fuzzy_agent.critic import FuzzyCritic
from fuzzy_agent.inference import normalised_strengths_scalar, weighted_average_scalar
from fuzzy_agent.terms import FloatArray

TDForm = Literal["paper", "textbook"]
TD_FORMS: tuple[str, ...] = ("paper", "textbook")
"""The selectable critic update forms (see the module docstring)."""
TRACE_THRESHOLD = 1e-4
"""Eligibility traces below this (after decay) are dropped to 0."""


def check_td_parameters(beta: float, gamma: float, lam: float, form: str) -> None:
    r"""Raise a ValueError naming the first bad TD parameter.

    Args:
        beta: Learning rate, must be finite and ``>= 0``.
        gamma: Discount, in ``[0, 1]``.
        lam: Trace decay :math:`\lambda`, in ``[0, 1]``.
        form: ``"paper"`` or ``"textbook"``.

    Raises:
        ValueError: On a value outside its allowed range.
    """
    if not (math.isfinite(beta) and beta >= 0.0):
        raise ValueError(f"beta (critic learning rate) must be finite and >= 0, got {beta!r}")
    if not 0.0 <= gamma <= 1.0:
        raise ValueError(f"gamma (discount) must be in [0, 1], got {gamma!r}")
    if not 0.0 <= lam <= 1.0:
        raise ValueError(f"lam (trace decay lambda) must be in [0, 1], got {lam!r}")
    if form not in TD_FORMS:
        raise ValueError(f"td form must be one of {TD_FORMS}, got {form!r}")


def td_error(reward: float, value: float, next_value: float, gamma: float, terminal: bool) -> float:
    r"""Equation (5): :math:`\varepsilon = r + \gamma V(S') - V(S)`, :math:`V(S') = 0` if terminal.

    Args:
        reward: :math:`r_t`.
        value: :math:`V(S_t)`.
        next_value: :math:`V(S_{t+1})` (ignored when ``terminal``).
        gamma: Discount :math:`\gamma`.
        terminal: Whether :math:`S_{t+1}` is a true termination.

    Returns:
        The TD error :math:`\varepsilon_t`.
    """
    bootstrap = 0.0 if terminal else gamma * next_value
    return float(reward + bootstrap - value)


@dataclass
class TDLearner:
    r"""TD(:math:`\lambda`) for a :class:`~fuzzy_agent.critic.FuzzyCritic`, updating it in place.

    Attributes:
        critic: The critic whose ``consequents`` learn (modified in place).
        beta: Learning rate :math:`\beta \ge 0`.
        gamma: Discount :math:`\gamma \in [0, 1]`.
        lam: Trace decay :math:`\lambda \in [0, 1]`; 0 gives TD(0), equation (7).
        form: ``"paper"`` (equations 8, 9) or ``"textbook"``, see the module docstring.
        trace_threshold: Traces below it after decay become 0 (default :data:`TRACE_THRESHOLD`).
        traces: The eligibility traces :math:`e(u)`, one per rule.
    """

    critic: FuzzyCritic
    beta: float
    gamma: float
    lam: float
    form: TDForm = "paper"
    trace_threshold: float = TRACE_THRESHOLD
    traces: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        check_td_parameters(self.beta, self.gamma, self.lam, self.form)
        if not (math.isfinite(self.trace_threshold) and self.trace_threshold >= 0.0):
            raise ValueError(f"trace_threshold must be finite and >= 0, got {self.trace_threshold}")
        self.traces = np.zeros(self.critic.n_rules)

    def reset(self) -> None:
        """Clear the traces (call at the start of every episode)."""
        self.traces[:] = 0.0

    def step(self, state: ArrayLike, reward: float, next_state: ArrayLike, terminal: bool) -> float:
        r"""Learn from one transition :math:`(S_t, r_t, S_{t+1})`.

        Computes :math:`\varepsilon_t` with the consequents before the update,
        updates the traces with :math:`q(S_t)`, then the consequents.

        Args:
            state: :math:`S_t = [\theta, d]`.
            reward: :math:`r_t`.
            next_state: :math:`S_{t+1}`.
            terminal: True at a true termination (not at a time-limit truncation).

        Returns:
            The TD error :math:`\varepsilon_t` (equation 5).
        """
        critic = self.critic
        here = np.asarray(state, dtype=np.float64)
        there = None if terminal else np.asarray(next_state, dtype=np.float64)
        if _one_finite_state(here) and (there is None or _one_finite_state(there)):
            # The learner's hot path (one call per env step): the scalar twins of the
            # critic's batch functions, the same operations and bits, 20x faster.
            first, second = critic.inputs
            q = normalised_strengths_scalar(first, second, float(here[0]), float(here[1]))
            value = float(q @ critic.consequents)
            next_value = 0.0
            if there is not None:
                rule_values = critic.consequents.tolist()
                next_value = weighted_average_scalar(
                    first, second, rule_values, float(there[0]), float(there[1])
                )
        else:  # a batch, a wrong shape or a non-finite entry: the checked path raises
            q = critic.strengths(here)
            value = float(q @ critic.consequents)
            next_value = 0.0 if there is None else float(critic.value(there))
        eps = td_error(reward, value, next_value, self.gamma, terminal)
        traces = self.traces
        traces *= self.gamma * self.lam
        traces[traces < self.trace_threshold] = 0.0
        if self.form == "paper":
            traces += q > 0.0
            step = self.beta * eps * q * traces
        else:
            traces += q
            step = self.beta * eps * traces
        critic.consequents += step
        return eps


def _one_finite_state(state: FloatArray) -> bool:
    """Whether ``state`` is one state ``(s1, s2)`` of finite numbers."""
    return state.shape == (2,) and math.isfinite(state[0]) and math.isfinite(state[1])
