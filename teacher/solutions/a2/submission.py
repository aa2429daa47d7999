"""Assignment 2 reference solution: TD(lambda) on the fuzzy critic, both forms."""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aibo_common.spec import CAMERA_PIXELS
from course.trajectories import Trajectory
from fuzzy_agent import FuzzyCritic, InputVariable, handcrafted_actor
from fuzzy_agent.td import TRACE_THRESHOLD

TRAIN_LAMBDA = 0.9
"""Trace decay used by :func:`train_critic`."""
TRAIN_BETA = 0.05
"""Learning rate used by :func:`train_critic`."""
TRAIN_EPOCHS = 5
"""Passes over the training trajectories."""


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
    """One TD(lambda) update of ``critic.consequents`` and ``traces``, in place.

    Returns:
        The TD error of the transition (computed before the update).
    """
    q = critic.strengths(np.asarray(state, dtype=np.float64))
    value = float(q @ critic.consequents)
    next_value = 0.0 if terminal else float(critic.value(np.asarray(next_state, np.float64)))
    eps = reward + gamma * next_value - value
    traces *= gamma * lam
    traces[traces < TRACE_THRESHOLD] = 0.0  # the paper's "limited time" traces
    if form == "paper":
        traces += q > 0.0  # equation (9): +1 for every rule that fires
        critic.consequents += beta * eps * q * traces  # equation (8)
    elif form == "textbook":
        traces += q
        critic.consequents += beta * eps * traces
    else:
        raise ValueError(f"form must be 'paper' or 'textbook', got {form!r}")
    return float(eps)


def train_critic(trajectories: Sequence[Trajectory], *, gamma: float) -> FuzzyCritic:
    """Learn a critic of the recorded policy by textbook TD(lambda), several passes."""
    theta, _ = handcrafted_actor().inputs
    # The ball size says how far the ball is: sets spaced on a log scale, finer than the
    # actor's three (most states are "Middle" there, so a 3 x 3 critic is nearly constant).
    size = InputVariable.from_breakpoints(
        "d", 0.0, float(CAMERA_PIXELS), ("Lost", "Tiny", "Small", "Middle", "Large", "Huge"),
        (0.0, 2.0, 4.0, 12.0, 20.0, 80.0, 150.0, 600.0, 900.0, 2000.0),
    )  # fmt: skip
    critic = FuzzyCritic.constant((theta, size), 0.0)
    traces = np.zeros(critic.n_rules)
    for _ in range(TRAIN_EPOCHS):
        for trajectory in trajectories:
            traces[:] = 0.0
            for t in range(trajectory.length):
                terminal = trajectory.terminated and t == trajectory.length - 1
                td_step(
                    critic, traces, trajectory.states[t], float(trajectory.rewards[t]),
                    trajectory.states[t + 1], terminal,
                    beta=TRAIN_BETA, gamma=gamma, lam=TRAIN_LAMBDA, form="textbook",
                )  # fmt: skip
    return critic


if __name__ == "__main__":
    from course.grade import main

    sys.exit(main(["a2", str(Path(__file__).resolve().parent), *sys.argv[1:]]))
