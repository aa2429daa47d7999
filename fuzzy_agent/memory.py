r"""A fuzzy controller that remembers: the ball-size input extended by the time since the last sighting.

The actor stays a two-input controller (equations 1 and 2 unchanged, its FLL export, the
GA and CMA-ES through :mod:`fuzzy_agent.optimizers`), but its second input is
:data:`MEMORY_INPUT`, ``d_or_lost``, read from the sighting memory
(:class:`envs.memory.SightingMemory`):

.. math::

    s_2 = \begin{cases} d & d > 0 \text{ (the ball in view: its size, px)} \\
    -n & d = 0,\ n \text{ commands since the last sighting (since the reset before the
    first)} \end{cases}

on :math:`[-n_{\max}, P]` with :math:`n_{\max}` = :data:`LOST_LIMIT` (30 commands, two full
turns in place: longer losses clamp there, so the free encoding's log axis keeps room
for the ball-size breakpoints).
At :math:`s_2 = 0` (just lost, or the episode's first command) it is the handcrafted
controller's ``Small``; the negative half of the axis holds how long the ball has been
out of view, so a rule can act on "lost for long" (:data:`fuzzy_agent.handcrafted.REMEMBERING_RULES`).
``theta`` is the first input, as in the handcrafted controller (the head holds the pan
angle where the ball was lost, so ``theta`` is also the side of the last sighting).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from aibo_common.spec import N_COMMANDS, OBSERVATION_NAMES
from fuzzy_agent.actor import FuzzyActor

MEMORY_INPUT = "d_or_lost"
"""The second input's name in a remembering controller (the first is ``theta``)."""
MEMORY_INPUT_NAMES = (OBSERVATION_NAMES[0], MEMORY_INPUT)
"""The inputs of a remembering controller, in order."""
LOST_LIMIT = 30.0
"""The memory input's lower end is ``-LOST_LIMIT``: 30 commands since the last sighting
(two full turns in place) or more."""


def remembers(actor: FuzzyActor) -> bool:
    """Whether ``actor`` reads the sighting memory (its inputs are :data:`MEMORY_INPUT_NAMES`)."""
    return tuple(variable.name for variable in actor.inputs) == MEMORY_INPUT_NAMES


def memory_state(memory_observation: NDArray[np.float32]) -> tuple[float, float]:
    """The remembering controller's inputs ``(theta, d_or_lost)`` of one memory observation.

    Args:
        memory_observation: :data:`aibo_common.spec.MEMORY_OBSERVATION_NAMES`, e.g. from
            :class:`envs.memory.MemoryObservation`.
    """
    theta, size = float(memory_observation[0]), float(memory_observation[1])
    if size > 0:
        return theta, size
    since = float(np.sum(memory_observation[4 : 4 + N_COMMANDS]))
    return theta, -min(since, LOST_LIMIT)


def remembering_policy(actor: FuzzyActor) -> Callable[[NDArray[np.float32]], int]:
    """A remembering actor as a policy of the env's ``[theta, d]`` (it keeps the memory).

    An :class:`envs.memory.MemoryPolicy`: every episode runner resets it at an episode's
    start (:func:`envs.evaluation.start_episode`).
    """
    from envs.memory import MemoryPolicy

    def decide(memory_observation: NDArray[np.float32]) -> int:
        return actor.command(memory_state(memory_observation))

    return MemoryPolicy(decide)
