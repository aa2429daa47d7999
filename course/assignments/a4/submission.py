"""Assignment 4: deep RL and the reward-design pitfall.

Fill in the TODO; ``python submission.py --train`` trains the three models into
``models/``; write ``answer.md``; then grade yourself on the public seeds::

    python -m course.grade a4 path/to/this/folder      # or: python submission.py

The handout is README.md beside this file.
"""

from __future__ import annotations

import sys
from pathlib import Path

from stable_baselines3 import DQN, PPO  # noqa: F401
from stable_baselines3.common.env_util import make_vec_env  # noqa: F401

import envs
from aibo_common.spec import DEFAULT_GAMMA  # noqa: F401
from baselines.sb3.wrappers import ScaleObservation  # noqa: F401


def train(
    episode_ending: str, timesteps: int, seed: int, path: Path, env_id: str = envs.ENV_ID
) -> Path:
    """Train an agent on ``env_id`` with ``episode_ending`` and save it.

    Args:
        episode_ending: ``"absorbing"``, ``"terminate"`` or ``"continue"``.
        timesteps: Env steps (commands) of training.
        seed: The training seed.
        path: Where to save the model (``.zip``).
        env_id: The env to train on: ``AiboApproachBall-v0``, or the kinematic twin
            ``AiboApproachBallKinematic-v0`` when the grader checks that it learns.

    Returns:
        The saved model's path.
    """
    # TODO(4a): make_vec_env(env_id, env_kwargs={"episode_ending": episode_ending},
    # wrapper_class=ScaleObservation, seed=seed, ...), a PPO (or DQN) "MlpPolicy" with
    # gamma=DEFAULT_GAMMA, model.learn(timesteps), model.save(path).
    raise NotImplementedError(
        "TODO(4a) in train: train PPO or DQN on the given env and episode ending and save it"
    )


if __name__ == "__main__":
    from course.checks.a4 import train_main

    sys.exit(train_main(__file__, train))
