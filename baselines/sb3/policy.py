"""A trained SB3 run as a policy: the deterministic raw-observation policy of a model.

A run folder of :mod:`baselines.sb3.training` holds ``run.json`` and ``model.zip``;
:func:`load_policy` loads the model (after checking its recorded SHA-256,
:mod:`baselines.sb3.model_files`) and :func:`make_policy` wraps it as a policy
``[theta, d] -> command`` that scales the observation as the training wrapper did.

Models with memory get policies with memory, which every episode runner resets at the
start of an episode (``reset()``, :func:`envs.evaluation.start_episode`):

- a model trained on the memory observation (:class:`envs.memory.MemoryObservation`,
  e.g. ``dqn_memory``): an :class:`envs.memory.MemoryPolicy` keeps the sighting memory
  from the observations and its own commands, as the wrapper did in training;
- a recurrent model (sb3-contrib's ``RecurrentPPO``): a :class:`RecurrentModelPolicy`
  carries the LSTM state from command to command and starts each episode from a zero
  state, as training does at an episode start.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3.common.base_class import BaseAlgorithm

from aibo_common.reading import InvalidFileError, read_json_object
from baselines.sb3.algos import ALGOS, algo_class
from baselines.sb3.model_files import load_model
from baselines.sb3.wrappers import scale_memory_observation, scale_observation
from envs.evaluation import Policy
from envs.memory import MEMORY_SIZE, MemoryPolicy

MODEL_FILE = "model.zip"

RUN_FILE = "run.json"


def make_policy(model: BaseAlgorithm, env_kwargs: Mapping[str, Any] | None = None) -> Policy:
    """The deterministic raw-observation policy of a model: observation -> command.

    Args:
        model: The trained model.
        env_kwargs: The env kwargs it was trained with (its YAML's ``env_kwargs``). In
            ``observation_mode="state"`` (the default) the policy scales ``[theta, d]``
            as the training wrapper did; image modes go to the model as they are (SB3
            scales uint8 images itself).

    Returns:
        A policy of the env's own observation. A model of the memory observation or a
        recurrent one gives a policy with memory (a ``reset()`` method, see the module
        docstring); the others are stateless.
    """
    scale = (env_kwargs or {}).get("observation_mode", "state") == "state"
    memory = scale and observes_memory(model)
    if is_recurrent(model):
        recurrent = RecurrentModelPolicy(
            model, scale_memory_observation if memory else scale_observation if scale else None
        )
        return MemoryPolicy(recurrent) if memory else recurrent
    if memory:
        return MemoryPolicy(_state_policy(model, scale_memory_observation))
    if scale:
        return _state_policy(model)

    def policy(observation: np.ndarray) -> int:
        action, _state = model.predict(observation, deterministic=True)
        return int(np.asarray(action).item())

    return policy


def observes_memory(model: BaseAlgorithm) -> bool:
    """Whether ``model`` was trained on the memory observation (:mod:`envs.memory`)."""
    return model.observation_space.shape == (MEMORY_SIZE,)


def is_recurrent(model: BaseAlgorithm) -> bool:
    """Whether ``model``'s policy has a recurrent state (sb3-contrib's ``RecurrentPPO``)."""
    return hasattr(model.policy, "lstm_actor")


class RecurrentModelPolicy:
    """The deterministic policy of a recurrent model, its LSTM state carried over an episode.

    :meth:`reset` (called by every episode runner at an episode's start) drops the state;
    the next call passes ``episode_start=True``, so the model starts from a zero state,
    as it does after an episode start in training.

    Args:
        model: A recurrent model (``RecurrentPPO``).
        scale: The observation's scaling (the training wrapper's), or None.
    """

    def __init__(
        self,
        model: BaseAlgorithm,
        scale: Callable[[np.ndarray], np.ndarray] | None = scale_observation,
    ) -> None:
        self.model = model
        self.scale = scale
        self.state: tuple[np.ndarray, ...] | None = None
        """The LSTM state after the last call (None: an episode starts)."""
        self._start = True

    def reset(self) -> None:
        """Start an episode (a zero LSTM state)."""
        self.state = None
        self._start = True

    def __call__(self, observation: np.ndarray) -> int:
        """The command for ``observation``; the LSTM state moves on by one step."""
        model_input = observation if self.scale is None else self.scale(observation)
        action, self.state = self.model.predict(
            model_input, state=self.state, episode_start=np.array([self._start]),
            deterministic=True,
        )  # fmt: skip
        self._start = False
        return int(np.asarray(action).item())


def _state_policy(
    model: BaseAlgorithm, scale: Callable[[np.ndarray], np.ndarray] = scale_observation
) -> Policy:
    """``model.predict(scaled observation, deterministic=True)`` for ``[theta, d]``, quicker.

    The same tensor (float32, shape ``(1, 2)``) through the same ``policy._predict`` in
    evaluation mode without gradients, so the same action: ``predict``'s checks and
    conversions for any observation space cost as much again as the network (half of
    an SB3 policy's choice), on every command of every evaluation.
    """
    network = model.policy
    network.set_training_mode(False)  # as predict() does

    def policy(observation: np.ndarray) -> int:
        model_input = torch.as_tensor(scale(observation)).reshape(1, -1)
        with torch.no_grad():
            action = network._predict(model_input, deterministic=True)
        return int(action.item())

    return policy


def run_env_kwargs(info: Mapping[str, Any]) -> dict[str, Any]:
    """The env kwargs a run's model was trained with (its YAML's), from its ``run.json``."""
    return dict((info.get("hyperparams") or {}).get("env_kwargs") or {})


def read_run_info(run_dir: str | Path) -> dict[str, Any]:
    """A finished run's ``run.json``, checked for what loading its model needs.

    ``args.algo`` must name an algorithm of :data:`baselines.sb3.algos.ALGOS`, and
    ``hyperparams`` (with its ``env_kwargs``), if given, must be objects (without them the
    model sees the default ``[theta, d]`` observation).

    Raises:
        FileNotFoundError: If the folder has no ``run.json`` (the run did not finish).
        aibo_common.reading.InvalidFileError: Naming the file and the field.
    """
    path = Path(run_dir) / RUN_FILE
    info = read_json_object(path)
    args = info.get("args")
    if not isinstance(args, dict):
        raise InvalidFileError(path, f"must be an object (the run's arguments), got "
                               f"{repr(args)[:40]}", "args")  # fmt: skip
    algo = args.get("algo")
    if not isinstance(algo, str) or algo not in ALGOS:
        raise InvalidFileError(path, f"must be one of {sorted(ALGOS)}, got "
                               f"{repr(algo)[:40]}", "args.algo")  # fmt: skip
    hyperparams = info.get("hyperparams", {})
    if not isinstance(hyperparams, dict):
        raise InvalidFileError(path, f"must be an object, got {repr(hyperparams)[:40]}",
                               "hyperparams")  # fmt: skip
    env_kwargs = hyperparams.get("env_kwargs")
    if env_kwargs is not None and not isinstance(env_kwargs, dict):
        raise InvalidFileError(path, f"must be an object or null, got {repr(env_kwargs)[:40]}",
                               "hyperparams.env_kwargs")  # fmt: skip
    return info


def load_policy(run_dir: str | Path, *, trust_model: bool = False) -> Policy:
    """Load the trained policy of a finished run folder (see :func:`make_policy`).

    Loading a ``model.zip`` runs the pickled code inside it, so the file must match the
    SHA-256 recorded when this project saved it (:mod:`baselines.sb3.model_files`).

    Args:
        run_dir: The run folder (``run.json`` and ``model.zip``).
        trust_model: Load a model without a matching recorded SHA-256 (only a file from
            a source you trust).

    Raises:
        FileNotFoundError: If ``run.json`` or ``model.zip`` is missing.
        aibo_common.reading.InvalidFileError: If ``run.json`` is malformed
            (:func:`read_run_info`, naming the field).
        baselines.sb3.model_files.UntrustedModelError: If the model's SHA-256 is not
            recorded or differs, and ``trust_model`` is False.
    """
    run_dir = Path(run_dir)
    info = read_run_info(run_dir)
    model = load_model(algo_class(info["args"]["algo"]), run_dir / MODEL_FILE,
                       trust_model=trust_model, device="cpu")  # fmt: skip
    return make_policy(model, run_env_kwargs(info))
