r"""Assignment 2: the fuzzy critic, TD(lambda) with eligibility traces in both forms.

Fill in the TODOs, then grade yourself on the public seeds::

    python -m course.grade a2 path/to/this/folder      # or: python submission.py

The handout is README.md beside this file.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from course.trajectories import Trajectory
from fuzzy_agent import FuzzyCritic, InputVariable, handcrafted_actor  # noqa: F401
from fuzzy_agent.td import TRACE_THRESHOLD  # noqa: F401


def td_step(
    critic: FuzzyCritic,
    traces: NDArray[np.float64],
    state: ArrayLike,
    reward: float,
    next_state: ArrayLike,
    terminal: bool,
    *,
    beta: float,
    gamma: float,
    lam: float,
    form: str,
) -> float:
    r"""One TD(:math:`\lambda`) update of ``critic.consequents`` and ``traces``, in place.

    Args:
        critic: The critic; update ``critic.consequents`` in place.
        traces: The eligibility traces, one per rule; update them in place.
        state: :math:`S_t`.
        reward: :math:`r_t`.
        next_state: :math:`S_{t+1}`.
        terminal: Whether :math:`S_{t+1}` is a true termination (then :math:`V(S_{t+1}) = 0`).
        beta: Learning rate.
        gamma: Discount.
        lam: Trace decay.
        form: ``"paper"`` (equations 8 and 9 as printed) or ``"textbook"``.

    Returns:
        The TD error :math:`\varepsilon_t` (equation 5), computed before the update.
    """
    # TODO(2a): the TD error from critic.strengths / critic.value; decay the traces by
    # gamma * lam and drop those below TRACE_THRESHOLD to 0; then, by form:
    #   "paper":    e(u) += 1 if rule u fires;  v_u += beta * eps * q_u(S_t) * e(u)
    #   "textbook": e(u) += q_u(S_t);           v_u += beta * eps * e(u)
    raise NotImplementedError(
        "TODO(2a) in td_step: compute the TD error, update the traces and the consequents "
        "(both forms: 'paper' and 'textbook')"
    )


def train_critic(trajectories: Sequence[Trajectory], *, gamma: float) -> FuzzyCritic:
    """Learn a critic of the policy that produced ``trajectories``, with your ``td_step``.

    Args:
        trajectories: Recorded episodes (``states``, ``rewards``, ``terminated``).
        gamma: The discount of the returns the critic must predict.

    Returns:
        The learned critic (your choice of input partitions).
    """
    # TODO(2b): make a FuzzyCritic (e.g. FuzzyCritic.constant(inputs, 0.0)), then run
    # td_step over every transition of every trajectory (traces reset at each episode,
    # terminal only at the last transition of a terminated one), for a few passes.
    raise NotImplementedError(
        "TODO(2b) in train_critic: learn a FuzzyCritic from the trajectories with td_step"
    )


if __name__ == "__main__":
    from course.grade import main

    sys.exit(main(["a2", str(Path(__file__).resolve().parent), *sys.argv[1:]]))
