"""Stable-Baselines3 model files read as data: the grader's own policy from a model's weights.

An SB3 ``.zip`` holds pickles (the class, the schedules, the spaces), and unpickling a
student's file would run the student's code in the grader. :func:`read_model` never
unpickles it: it opens the zip itself (sizes checked before reading), parses ``data``
as JSON and uses only its plain values (the hyperparameters, the step counter, the
spaces' recorded bounds), reads ``policy.pth`` with ``torch.load(weights_only=True)``
(PyTorch's restricted loader: tensors only), and builds the policy itself: SB3's own
``ActorCriticPolicy`` (PPO) or ``DQNPolicy`` (DQN) for the env's spaces, the network
sizes read from the weights' shapes, the activation from ``policy_kwargs`` through an
unpickler that resolves nothing but :data:`ALLOWED_GLOBALS`, then
``load_state_dict(strict=True)``. The policy the grader evaluates is that network on
:func:`baselines.sb3.wrappers.scale_observation` of the raw observation, deterministic:
no code of the submission is involved.
"""

from __future__ import annotations

import base64
import binascii
import io
import json
import pickle
import re
import zipfile
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from aibo_common.spec import N_COMMANDS

__all__ = ["ALLOWED_GLOBALS", "ModelError", "ModelFile", "read_model"]

MAX_MEMBER_BYTES = 32 * 2**20
"""Largest member of a model zip the grader reads."""
ALLOWED_GLOBALS = frozenset(
    {("torch.nn.modules.activation", name) for name in ("ReLU", "Tanh", "ELU", "LeakyReLU", "GELU", "SiLU", "Sigmoid", "Mish", "Softplus")}
    | {("torch.optim.adam", "Adam"), ("torch.optim.adamw", "AdamW"), ("torch.optim.rmsprop", "RMSprop"), ("torch.optim.sgd", "SGD")}
    | {("stable_baselines3.common.torch_layers", "FlattenExtractor")}
)  # fmt: skip
"""The only classes a model's ``policy_kwargs`` may name (activations, optimisers)."""
HYPERPARAMETERS = {
    "PPO": ("gamma", "gae_lambda", "n_steps", "batch_size", "n_epochs", "ent_coef", "vf_coef",
            "max_grad_norm", "learning_rate", "normalize_advantage", "target_kl", "use_sde", "n_envs"),
    "DQN": ("gamma", "learning_rate", "buffer_size", "learning_starts", "batch_size", "tau",
            "target_update_interval", "gradient_steps", "exploration_fraction",
            "exploration_initial_eps", "exploration_final_eps", "max_grad_norm", "n_envs"),
}  # fmt: skip
"""The settings compared between a submitted model and one the grader trained (when plain)."""
SCALED_LOW = (-1.0, 0.0)
"""Observation space a model must record: :class:`baselines.sb3.wrappers.ScaleObservation`'s."""
SCALED_HIGH = (1.0, 1.0)
_DEFAULT_ACTIVATION = {"PPO": "Tanh", "DQN": "ReLU"}


class ModelError(ValueError):
    """A model file the grader refuses (the message says why)."""


class _RestrictedUnpickler(pickle.Unpickler):
    """Resolves only :data:`ALLOWED_GLOBALS` (Python's documented way to restrict pickle)."""

    def find_class(self, module: str, name: str) -> Any:
        if (module, name) not in ALLOWED_GLOBALS:
            raise ModelError(f"policy_kwargs names {module}.{name}, which the grader does not load")
        return super().find_class(module, name)


@dataclass(frozen=True)
class ModelFile:
    """A model file as the grader read it.

    Attributes:
        algorithm: ``"PPO"`` or ``"DQN"``.
        policy: The grader-built SB3 policy holding the file's weights.
        hyperparameters: The plain settings of :data:`HYPERPARAMETERS` the file records.
        architecture: The network's layer sizes, from the weights.
        activation: The activation's class name.
        num_timesteps: Env steps it records having trained for.
    """

    algorithm: str
    policy: Any
    hyperparameters: dict[str, Any]
    architecture: dict[str, tuple[int, ...]]
    activation: str
    num_timesteps: int

    def as_policy(self) -> Callable[[NDArray[np.float32]], int]:
        """The deterministic policy on raw observations ``[theta, d]``."""
        from baselines.sb3.wrappers import scale_observation

        policy = self.policy

        def act(observation: NDArray[np.float32]) -> int:
            action, _ = policy.predict(scale_observation(observation), deterministic=True)
            return int(action)

        return act

    def setting(self) -> dict[str, Any]:
        """What a run of the same configuration must reproduce: algorithm, network, settings."""
        return {
            "algorithm": self.algorithm,
            "architecture": self.architecture,
            "activation": self.activation,
            **self.hyperparameters,
        }


def _member(archive: zipfile.ZipFile, name: str, what: str) -> bytes:
    try:
        info = archive.getinfo(name)
    except KeyError:
        raise ModelError(f"{what} has no {name!r}: not a Stable-Baselines3 model") from None
    if info.file_size > MAX_MEMBER_BYTES:
        raise ModelError(f"{what}: {name} has {info.file_size} bytes, over {MAX_MEMBER_BYTES}")
    with archive.open(info) as handle:
        data = handle.read(MAX_MEMBER_BYTES + 1)
    if len(data) > MAX_MEMBER_BYTES:
        raise ModelError(f"{what}: {name} is over {MAX_MEMBER_BYTES} bytes")
    return data


def _numbers(value: Any) -> list[float]:
    """The numbers of a recorded space attribute: a JSON list, or NumPy's text of an array."""
    if isinstance(value, list) and all(isinstance(v, (int, float)) for v in value):
        return [float(v) for v in value]
    if not isinstance(value, str) or len(value) > 1000:
        return []
    return [float(v) for v in re.findall(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?", value)]


def _check_spaces(data: dict[str, Any], what: str) -> None:
    observation, action = data.get("observation_space"), data.get("action_space")
    if not isinstance(observation, dict) or not isinstance(action, dict):
        raise ModelError(f"{what} does not record its observation and action spaces")
    if "box.Box" not in str(observation.get(":type:")) or _numbers(observation.get("_shape")) != [
        2
    ]:
        raise ModelError(f"{what} was not trained on a (2,) Box observation ([theta, d])")
    low, high = _numbers(observation.get("low")), _numbers(observation.get("high"))
    if low != list(SCALED_LOW) or high != list(SCALED_HIGH):
        raise ModelError(
            f"{what} was trained on observations in [{low}, {high}], not the scaled "
            f"[{list(SCALED_LOW)}, {list(SCALED_HIGH)}] of baselines.sb3.wrappers.ScaleObservation"
        )
    if "discrete.Discrete" not in str(action.get(":type:")) or _numbers(action.get("n")) != [
        N_COMMANDS
    ]:
        raise ModelError(f"{what} was not trained on the env's {N_COMMANDS} commands")


def _algorithm(data: dict[str, Any], weights: dict[str, Any], what: str) -> str:
    names = set(weights)
    if any(n.startswith("mlp_extractor.") for n in names) and "n_epochs" in data:
        return "PPO"
    if any(n.startswith("q_net.q_net.") for n in names) and "exploration_final_eps" in data:
        return "DQN"
    raise ModelError(f"{what} is neither a PPO nor a DQN model with an MLP policy")


def _layers(weights: dict[str, Any], prefix: str, what: str) -> list[int]:
    pattern = re.compile(re.escape(prefix) + r"(\d+)\.weight")
    indices = sorted(int(m.group(1)) for n in weights if (m := pattern.fullmatch(n)))
    if indices != list(range(0, 2 * len(indices), 2)):
        raise ModelError(f"{what}: {prefix}* is not a plain MLP (Linear, activation, ...)")
    return [int(weights[f"{prefix}{i}.weight"].shape[0]) for i in indices]


def _policy_kwargs(data: dict[str, Any], what: str) -> dict[str, Any]:
    kwargs = data.get("policy_kwargs", {})
    if isinstance(kwargs, dict) and ":serialized:" in kwargs:
        try:
            raw = base64.b64decode(kwargs[":serialized:"], validate=True)
            kwargs = _RestrictedUnpickler(io.BytesIO(raw)).load()
        except ModelError as error:
            raise ModelError(f"{what}: {error}") from None
        except (binascii.Error, pickle.UnpicklingError, EOFError, TypeError, ValueError) as error:
            raise ModelError(f"{what}: unreadable policy_kwargs ({error})") from None
    if not isinstance(kwargs, dict):
        raise ModelError(f"{what}: policy_kwargs is not a dict")
    return kwargs


def _plain(value: Any) -> bool:
    return value is None or isinstance(value, (bool, int, float, str))


def read_model(model: bytes, what: str) -> ModelFile:
    """Read a Stable-Baselines3 PPO or DQN model file's bytes into a grader-built policy.

    Args:
        model: The ``.zip`` file's bytes.
        what: Names the file in messages (``"models/absorbing.zip"``).

    Returns:
        The model as the grader read it.

    Raises:
        ModelError: If it is not a PPO or DQN ``MlpPolicy`` model for the env's scaled
            observation and five commands, with finite weights (the message says what).
    """
    import torch
    from stable_baselines3.common.policies import ActorCriticPolicy
    from stable_baselines3.dqn.policies import DQNPolicy

    if not model:
        raise ModelError(f"{what} is empty, not a Stable-Baselines3 model")
    try:
        archive = zipfile.ZipFile(io.BytesIO(model))
    except zipfile.BadZipFile:
        raise ModelError(f"{what} is not a zip file, so not a Stable-Baselines3 model") from None
    with archive:
        try:
            data = json.loads(_member(archive, "data", what))
        except (ValueError, RecursionError):
            raise ModelError(f"{what}: its 'data' is not JSON") from None
        if not isinstance(data, dict):
            raise ModelError(f"{what}: its 'data' is not a JSON object")
        try:
            weights = torch.load(
                io.BytesIO(_member(archive, "policy.pth", what)), map_location="cpu",
                weights_only=True,
            )  # fmt: skip
        except ModelError:
            raise
        except Exception as error:  # the restricted loader's refusals, or a broken file
            raise ModelError(f"{what}: policy.pth is not a file of weights ({error})") from None
    if not isinstance(weights, dict) or not all(
        isinstance(k, str) and isinstance(v, torch.Tensor) and v.is_floating_point()
        for k, v in weights.items()
    ):
        raise ModelError(f"{what}: policy.pth does not hold a policy's weights")
    if not all(bool(torch.isfinite(v).all()) for v in weights.values()):
        raise ModelError(f"{what}: its weights are not all finite")
    _check_spaces(data, what)
    algorithm = _algorithm(data, weights, what)
    kwargs = _policy_kwargs(data, what)
    activation = kwargs.get("activation_fn", getattr(torch.nn, _DEFAULT_ACTIVATION[algorithm]))
    if not (
        isinstance(activation, type) and activation.__module__ == "torch.nn.modules.activation"
    ):
        raise ModelError(
            f"{what}: policy_kwargs' activation_fn is not an activation: {activation!r}"
        )
    observation_space = spaces.Box(
        np.array(SCALED_LOW, np.float32), np.array(SCALED_HIGH, np.float32), dtype=np.float32
    )
    action_space = spaces.Discrete(N_COMMANDS)
    policy: ActorCriticPolicy | DQNPolicy
    if algorithm == "PPO":
        architecture = {
            "pi": tuple(_layers(weights, "mlp_extractor.policy_net.", what)),
            "vf": tuple(_layers(weights, "mlp_extractor.value_net.", what)),
        }
        policy = ActorCriticPolicy(
            observation_space, action_space, lambda _: 0.0,
            net_arch={"pi": list(architecture["pi"]), "vf": list(architecture["vf"])},
            activation_fn=activation,
            share_features_extractor=bool(kwargs.get("share_features_extractor", True)),
        )  # fmt: skip
    else:
        sizes = _layers(weights, "q_net.q_net.", what)
        architecture = {"q": tuple(sizes[:-1])}
        policy = DQNPolicy(
            observation_space, action_space, lambda _: 0.0, net_arch=list(sizes[:-1]),
            activation_fn=activation,
        )  # fmt: skip
    try:
        policy.load_state_dict(weights, strict=True)
    except RuntimeError as error:
        message = str(error).splitlines()[0]
        raise ModelError(f"{what}: its weights do not fit the policy ({message})") from None
    policy.set_training_mode(False)
    timesteps = data.get("num_timesteps")
    if not isinstance(timesteps, int) or isinstance(timesteps, bool) or timesteps < 0:
        raise ModelError(f"{what} does not record its training steps (num_timesteps)")
    hyperparameters = {
        key: data[key] for key in HYPERPARAMETERS[algorithm] if key in data and _plain(data[key])
    }
    return ModelFile(
        algorithm, policy, hyperparameters, architecture, activation.__name__, timesteps
    )
