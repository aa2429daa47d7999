"""Fuzzy actors as policies ``observation -> command`` (the type ``envs.evaluation.Policy``)."""

from __future__ import annotations

import os
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from fuzzy_agent.actor import FuzzyActor
from fuzzy_agent.io import load_actor


def as_policy(actor: FuzzyActor) -> Callable[[NDArray[np.float32]], int]:
    """Wrap an actor as a policy ``obs -> command`` (the type ``envs.evaluation.Policy``).

    Args:
        actor: A fuzzy actor.

    Returns:
        A function mapping an observation ``[theta, d]`` to the actor's command index.
    """

    def policy(observation: NDArray[np.float32]) -> int:
        return actor.command((float(observation[0]), float(observation[1])))

    return policy


def load_policy(path: str | os.PathLike[str]) -> Callable[[NDArray[np.float32]], int]:
    """Load a saved controller (e.g. ``run_dir/actor.json``) as a policy ``obs -> command``.

    Args:
        path: An actor JSON file written by :func:`fuzzy_agent.learner.train` or
            :func:`fuzzy_agent.io.save`.

    Returns:
        The actor's deterministic :meth:`~fuzzy_agent.actor.FuzzyActor.command`.
    """
    return as_policy(load_actor(path))
