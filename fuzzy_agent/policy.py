"""Fuzzy actors as policies ``observation -> command`` (the type ``envs.evaluation.Policy``)."""

from __future__ import annotations

import os
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from aibo_common import spec
from fuzzy_agent.actor import FuzzyActor
from fuzzy_agent.critic import FuzzyCritic
from fuzzy_agent.io import load_actor
from fuzzy_agent.memory import LOST_LIMIT, MEMORY_INPUT_NAMES, remembering_policy, remembers


def check_observation_inputs(
    actor: FuzzyActor | FuzzyCritic,
    observation_high: tuple[float, float] | None = None,
    what: str = "controller",
) -> None:
    r"""Check that ``actor`` (or a critic) reads the env's observation: its inputs' names, order and ranges.

    The inputs must be named :data:`aibo_common.spec.OBSERVATION_NAMES` (``theta`` then ``d``,
    the observation's order) and each range :math:`[m_i, M_i]` must lie within the
    observation's bounds :math:`[\ell_i, h_i]` (``theta`` in :math:`[-1.6, 1.6]` rad, ``d``
    in :math:`[0, \text{pixels}]`); a narrower range is allowed (inputs beyond it clamp).
    A remembering controller's inputs (:data:`fuzzy_agent.memory.MEMORY_INPUT_NAMES`,
    ``theta`` then ``d_or_lost``) are accepted too, ``d_or_lost`` within
    :math:`[-n_{\max}, \text{pixels}]`.

    Args:
        actor: The controller.
        observation_high: Upper bounds of ``[theta, d]`` (default:
            :func:`aibo_common.spec.observation_high` of the shipped camera).
        what: How the message names the controller (e.g. a file name).

    Raises:
        ValueError: Saying which input is wrong and what was expected.
    """
    high = observation_high or spec.observation_high()
    low = (-spec.PAN_LIMIT, 0.0)
    names = tuple(v.name for v in actor.inputs)
    if names == MEMORY_INPUT_NAMES:  # the ball size, or how long it has been out of view
        low = (-spec.PAN_LIMIT, -LOST_LIMIT)
    elif names != spec.OBSERVATION_NAMES:
        raise ValueError(
            f"{what} has inputs {list(names)}; the env's observation is "
            f"{list(spec.OBSERVATION_NAMES)} in this order (a remembering controller: "
            f"{list(MEMORY_INPUT_NAMES)})"
        )
    for variable, lo, hi in zip(actor.inputs, low, high, strict=True):
        tolerance = 1e-9 * max(1.0, abs(hi))
        if variable.minimum < lo - tolerance or variable.maximum > hi + tolerance:
            raise ValueError(
                f"{what}: input {variable.name!r} has range [{variable.minimum:g}, "
                f"{variable.maximum:g}], outside the observation's [{lo:g}, {hi:g}]"
            )


def check_command_outputs(actor: FuzzyActor, what: str = "controller") -> None:
    """Check that ``actor``'s output singletons are the env's commands, by name and in order.

    The index of the chosen singleton is the env action, so the singletons must be
    named :data:`aibo_common.spec.COMMAND_NAMES` in that order (reversed or renamed
    singletons would send other commands than their names say).

    Args:
        actor: The controller.
        what: How the message names the controller (e.g. a file name).

    Raises:
        ValueError: Naming the singletons found and the commands expected.
    """
    if actor.output.names != spec.COMMAND_NAMES:
        raise ValueError(
            f"{what} has output singletons {list(actor.output.names)}; the env's commands are "
            f"{list(spec.COMMAND_NAMES)} in this order (singleton i is command i)"
        )


def check_env_actor(
    actor: FuzzyActor,
    observation_high: tuple[float, float] | None = None,
    what: str = "controller",
) -> None:
    """Check that ``actor`` can drive the env: it reads the observation and sends its commands.

    :func:`check_observation_inputs` and :func:`check_command_outputs`.

    Args:
        actor: The controller.
        observation_high: Upper bounds of ``[theta, d]`` (default: the shipped camera's).
        what: How the message names the controller (e.g. a file name).

    Raises:
        ValueError: Saying which input or output is wrong and what was expected.
    """
    check_observation_inputs(actor, observation_high, what)
    check_command_outputs(actor, what)


def as_policy(actor: FuzzyActor) -> Callable[[NDArray[np.float32]], int]:
    """Wrap an actor as a policy ``obs -> command`` (the type ``envs.evaluation.Policy``).

    Args:
        actor: A fuzzy actor whose inputs read the observation and whose outputs are the
            env's commands (:func:`check_env_actor`).

    Returns:
        A function mapping an observation ``[theta, d]`` to the actor's command index; for
        a remembering controller (:mod:`fuzzy_agent.memory`) a policy with memory
        (:func:`fuzzy_agent.memory.remembering_policy`, reset at each episode's start).

    Raises:
        ValueError: If the actor's inputs are not the observation's ``[theta, d]`` (or a
            remembering controller's) or its outputs not the env's commands.
    """
    check_env_actor(actor)
    if remembers(actor):
        return remembering_policy(actor)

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

    Raises:
        ValueError: If the file is not an actor, or its inputs are not the observation's or
            its outputs not the env's commands (:func:`check_env_actor`).
    """
    actor = load_actor(path)
    check_env_actor(actor, what=f"controller {path}")
    return as_policy(actor)
