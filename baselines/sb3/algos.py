"""The Stable-Baselines3 algorithms of this project: one table, rl-baselines3-zoo style.

Adding an algorithm is one entry in :data:`ALGOS` plus its hyperparameter file
``baselines/sb3/<name>.yml`` (RL Zoo format, keyed by env id): ``baselines.train --algo
<name>`` trains it and :mod:`baselines.agents` registers it for the comparison, with the
file's ``n_timesteps`` as its default budget.

Classes are named by import path and imported on first use, so reading the table (e.g.
to write a report) imports neither torch nor SB3.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import import_module, resources
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm


@dataclass(frozen=True)
class Algo:
    """One SB3 algorithm.

    Attributes:
        path: Import path of its class, ``"package.module.Class"``.
        label: Its name in tables and plots.
    """

    path: str
    label: str

    @property
    def package(self) -> str:
        """The distribution it comes from (``stable_baselines3`` or ``sb3_contrib``)."""
        return self.path.split(".", 1)[0]


ALGOS: dict[str, Algo] = {
    "dqn": Algo("stable_baselines3.DQN", "DQN"),
    "ppo": Algo("stable_baselines3.PPO", "PPO"),
    "a2c": Algo("stable_baselines3.A2C", "A2C"),
    "qrdqn": Algo("sb3_contrib.QRDQN", "QR-DQN"),
    "ppo_pixels": Algo("stable_baselines3.PPO", "PPO (pixels)"),
    "ppo_twin": Algo("stable_baselines3.PPO", "PPO, twin pre-trained"),
    "recurrent_ppo": Algo("sb3_contrib.RecurrentPPO", "RecurrentPPO (LSTM)"),
    "dqn_memory": Algo("stable_baselines3.DQN", "DQN + sighting memory"),
    "ppo_memory": Algo("stable_baselines3.PPO", "PPO + sighting memory"),
}
"""The SB3 algorithms by command-line name (each has ``baselines/sb3/<name>.yml``)."""


def algo_class(name: str) -> type[BaseAlgorithm]:
    """The class of algorithm ``name`` (imports it).

    Raises:
        ValueError: If ``name`` is not in :data:`ALGOS`.
    """
    if name not in ALGOS:
        raise ValueError(f"unknown algo {name!r}; choose from {sorted(ALGOS)}")
    module, _, cls = ALGOS[name].path.rpartition(".")
    algorithm: type[BaseAlgorithm] = getattr(import_module(module), cls)
    return algorithm


def default_conf_file(name: str) -> Path:
    """The shipped RL Zoo style hyperparameter file of algorithm ``name``."""
    return Path(str(resources.files("baselines.sb3").joinpath(f"{name}.yml")))
