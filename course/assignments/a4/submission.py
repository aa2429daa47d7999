"""Assignment 4: deep RL and the reward-design pitfall.

Fill in the TODOs; ``python submission.py --train`` trains the three models into
``models/``; write ``answer.md``; then grade yourself on the public seeds::

    python -m course.grade a4 path/to/this/folder      # or: python submission.py

The handout is README.md beside this file.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from stable_baselines3 import DQN, PPO  # noqa: F401
from stable_baselines3.common.env_util import make_vec_env  # noqa: F401

import envs  # noqa: F401
from aibo_common.spec import DEFAULT_GAMMA  # noqa: F401


def train(episode_ending: str, timesteps: int, seed: int, path: Path) -> Path:
    """Train an agent on ``AiboApproachBall-v0`` with ``episode_ending`` and save it.

    Args:
        episode_ending: ``"absorbing"``, ``"terminate"`` or ``"continue"``.
        timesteps: Env steps (commands) of training.
        seed: The training seed.
        path: Where to save the model (``.zip``).

    Returns:
        The saved model's path.
    """
    # TODO(4a): make_vec_env(envs.ENV_ID, env_kwargs={"episode_ending": episode_ending},
    # wrapper_class=ScaleObservation, seed=seed, ...), a PPO (or DQN) with
    # gamma=DEFAULT_GAMMA, model.learn(timesteps), model.save(path).
    raise NotImplementedError(
        "TODO(4a) in train: train PPO or DQN on the given episode ending and save it"
    )


def load_policy(path: Path) -> Callable[[NDArray[np.float32]], int]:
    """A saved model as a deterministic policy on raw observations ``[theta, d]``."""
    # TODO(4b): load the model (PPO.load or DQN.load) and return a function that scales
    # the observation (scale_observation) and returns model.predict(..., deterministic=True).
    raise NotImplementedError(
        "TODO(4b) in load_policy: load the saved model and return obs -> command"
    )


if __name__ == "__main__":
    from course.checks.a4 import train_main

    sys.exit(train_main(__file__, train))
