"""Train PPO on the robot's view (the 88 x 60 ball mask) and evaluate it on held-out seeds.

    python examples/ppo_pixels.py --timesteps 10000 --seed 0 --episodes 100

Hyperparameters come from ``baselines/sb3/ppo_pixels.yml`` (``CnnPolicy`` with
:class:`baselines.sb3.extractors.SmallCNN`, ``observation_mode="pixels"``). The evaluation is
the project's protocol (:func:`envs.evaluation.evaluate_policy`: the held-out seeds, the
default env) with the env in pixels mode: the episodes are the same as in state mode for
the same seeds and commands, only the observation differs. No OpenGL needed.
"""

from __future__ import annotations

import argparse
import random
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.monitor import Monitor

from aibo_common import spec
from baselines.sb3.extractors import resolve_policy_kwargs
from baselines.sb3.hyperparams import ZOO_KEYS, load_hyperparams
from envs.evaluation import EvaluationResult, Policy, evaluate_policy

CONF_FILE = Path(__file__).resolve().parents[1] / "baselines" / "sb3" / "ppo_pixels.yml"


def train(timesteps: int, seed: int, conf_file: Path = CONF_FILE) -> tuple[PPO, dict[str, str]]:
    """Train PPO with the YAML's settings for ``timesteps`` env steps.

    Returns:
        The model and the env kwargs it was trained with (to evaluate it the same way).
    """
    hyperparams = load_hyperparams("ppo", spec.ENV_ID, conf_file)
    env_kwargs = dict(hyperparams.get("env_kwargs") or {})
    algo_kwargs = {key: value for key, value in hyperparams.items() if key not in ZOO_KEYS}
    algo_kwargs["policy_kwargs"] = resolve_policy_kwargs(algo_kwargs.get("policy_kwargs"))
    torch.set_num_threads(1)
    random.seed(seed)
    np.random.seed(seed)  # noqa: NPY002  (SB3 draws from NumPy's global RNG)
    torch.manual_seed(seed)
    torch.use_deterministic_algorithms(True)
    vec_env = make_vec_env(
        spec.ENV_ID,
        n_envs=int(hyperparams.get("n_envs", 1)),
        seed=seed,  # training env i resets with seed + i, below EVAL_SEED_BASE
        env_kwargs=env_kwargs,
        wrapper_class=Monitor,
    )
    model = PPO(hyperparams["policy"], vec_env, seed=seed, device="cpu", **algo_kwargs)
    model.learn(total_timesteps=timesteps)
    vec_env.close()
    return model, env_kwargs


def pixel_policy(model: PPO) -> Policy:
    """The deterministic policy ``image -> command`` of a model trained on pixels."""

    def policy(observation: np.ndarray) -> int:
        action, _state = model.predict(observation, deterministic=True)
        return int(np.asarray(action).item())

    return policy  # type: ignore[return-value]  # takes the image, not [theta, d]


def evaluate(model: PPO, env_kwargs: dict[str, str], episodes: int) -> EvaluationResult:
    """The held-out protocol, on envs that show ``model`` what it was trained on."""
    return evaluate_policy(pixel_policy(model), n_episodes=episodes, env_kwargs=env_kwargs)


def main(argv: Sequence[str] | None = None) -> int:
    """Train, evaluate, print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timesteps", type=int, default=10_000, help="env steps to train")
    parser.add_argument("--seed", type=int, default=0, help="training seed")
    parser.add_argument("--episodes", type=int, default=spec.EVAL_EPISODES, help="eval episodes")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    model, env_kwargs = train(args.timesteps, args.seed)
    trained = time.perf_counter() - start
    result = evaluate(model, env_kwargs, args.episodes)
    summary = result.summary()
    print(f"trained {args.timesteps} steps (seed {args.seed}) in {trained:.0f} s")
    print(
        f"held-out {len(result.episodes)} episodes: success {summary['success_rate']:.2f}, "
        f"commands to ball {summary['mean_commands_to_ball']:.1f}, "
        f"return {summary['mean_return']:.2f}, falls {result.falls}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
