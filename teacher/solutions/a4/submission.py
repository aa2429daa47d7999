"""Assignment 4 reference solution: PPO on the three episode endings.

``python teacher/solutions/a4/submission.py --train --timesteps 30000 --seed 1`` trains one PPO
model per ending into ``teacher/solutions/a4/models/`` (about 3 x 3 minutes on a 2-core
VM); ``python -m course.grade a4 teacher/solutions/a4`` grades them.
"""

from __future__ import annotations

import sys
from pathlib import Path

from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env

import envs
from aibo_common.spec import DEFAULT_GAMMA
from baselines.sb3.wrappers import ScaleObservation


def train(
    episode_ending: str, timesteps: int, seed: int, path: Path, env_id: str = envs.ENV_ID
) -> Path:
    """Train PPO on ``episode_ending`` for ``timesteps`` env steps and save it to ``path``.

    Args:
        episode_ending: One of ``aibo_common.spec.EPISODE_ENDINGS``.
        timesteps: Env steps (commands) of training.
        seed: Training seed (training resets use seeds below ``EVAL_SEED_BASE``).
        path: Where to save the model (``.zip``).
        env_id: The env to train on (the grader passes the kinematic twin).

    Returns:
        The saved model's path.
    """
    vec_env = make_vec_env(
        env_id,
        n_envs=2,
        seed=seed,
        env_kwargs={"episode_ending": episode_ending},
        wrapper_class=ScaleObservation,
    )
    model = PPO(
        "MlpPolicy",
        vec_env,
        n_steps=256,
        batch_size=64,
        n_epochs=10,
        gamma=DEFAULT_GAMMA,  # the absorbing bonus is worth r / (1 - gamma) under this gamma
        seed=seed,
        device="cpu",
        verbose=0,
    )
    model.learn(total_timesteps=timesteps)
    model.save(path)
    vec_env.close()
    return path


if __name__ == "__main__":
    from course.checks.a4 import train_main

    sys.exit(train_main(__file__, train))
