r"""Screen SB3 hyperparameters: train with overrides of ``baselines/sb3/<algo>.yml``, score held out.

A tuning tool, lighter than :mod:`baselines.sweep` (no run folders, no learning curve):
each ``(seed, configuration)`` trains once and is scored on the held-out protocol
(``envs.evaluation``, 100 episodes), on MuJoCo, on the twin or on both. One JSON line per
run is appended to ``--output`` and a table is printed. How ``baselines/sb3/ppo.yml`` and
``baselines/sb3/dqn.yml`` were revisited on 2026-12-17 (docs/baselines.md)::

    python benchmarks/sb3_screen.py --algo ppo --seeds 100 101 --set learning_rate=3e-4
    python benchmarks/sb3_screen.py --algo ppo --seeds 100 101 --set learning_rate=1e-3
    # DQN without the reward scale, the goal paying 28.4 and then 100: the same policies
    python benchmarks/sb3_screen.py --algo dqn --seeds 100 101 \
        --set 'env_wrapper="baselines.sb3.wrappers.ScaleObservation"'
    python benchmarks/sb3_screen.py --algo dqn --seeds 100 101 --goal-value 100 \
        --set 'env_wrapper="baselines.sb3.wrappers.ScaleObservation"'
    python benchmarks/sb3_screen.py --algo dqn --seeds 100 101 102 103 104   # as shipped

``--set KEY=VALUE`` takes a YAML value (``1e-3``, ``[64, 64]``, ``{net_arch: [256]}``).
Seeds are training seeds (use tuning seeds, never the comparison's reported 0-4).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import random
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
import yaml
from stable_baselines3.common.env_util import make_vec_env

import envs
from baselines.sb3.algos import algo_class
from baselines.sb3.hyperparams import load_hyperparams
from baselines.sb3.policy import make_policy
from baselines.sb3.selection import KeepBestOnValidation
from baselines.sb3.training import constructor_kwargs, env_wrapper_factory, make_callbacks
from envs.evaluation import evaluation_seeds, run_episodes

EVAL_ENVS = {"mujoco": envs.ENV_ID, "twin": envs.KINEMATIC_ENV_ID}
"""Where a trained policy can be trained and scored."""


class GoalValue(gym.Wrapper[Any, Any, Any, Any]):
    """Pay ``value`` instead of the env's goal value at the absorbing goal step (a probe)."""

    def __init__(self, env: gym.Env[Any, Any], value: float) -> None:
        super().__init__(env)
        self.value = value

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        """Step; the goal step's reward replaced by ``value``."""
        observation, reward, terminated, truncated, info = self.env.step(action)
        if info["reward_terminal_bonus"] > 0:  # the goal step: reward = goal value
            reward = self.value
        return observation, float(reward), terminated, truncated, info


def parse_setting(text: str) -> tuple[str, Any]:
    """``KEY=VALUE`` with a YAML value."""
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise argparse.ArgumentTypeError(f"--set takes KEY=VALUE, got {text!r}")
    parsed = yaml.safe_load(value)
    if isinstance(parsed, str):
        # YAML 1.1 reads 1e-3 (no dot) as a string; SB3 wants the number.
        with contextlib.suppress(ValueError):
            parsed = float(parsed)
    return key, parsed


def screen(
    algo: str, seed: int, overrides: dict[str, Any], train_env: str, evals: list[str],
    goal_value: float | None, episodes: int,
) -> dict[str, Any]:  # fmt: skip
    """Train one run and score it; the JSON-able row."""
    params = {**load_hyperparams(algo, envs.ENV_ID), **overrides}
    kwargs = constructor_kwargs(params)
    torch.set_num_threads(1)
    random.seed(seed)
    np.random.seed(seed)  # noqa: NPY002  (SB3 draws from NumPy's global RNG)
    torch.manual_seed(seed)
    wrap = env_wrapper_factory(params.get("env_wrapper"))

    def wrapper(env: gym.Env[Any, Any]) -> gym.Env[Any, Any]:
        env = GoalValue(env, goal_value) if goal_value is not None else env
        return wrap(env) if wrap is not None else env

    start = time.process_time()
    venv = make_vec_env(EVAL_ENVS[train_env], n_envs=int(params.get("n_envs", 1)), seed=seed,
                        wrapper_class=wrapper)  # fmt: skip
    model = algo_class(algo)(params.get("policy", "MlpPolicy"), venv, seed=seed, device="cpu",
                             verbose=0, **kwargs)  # fmt: skip
    callbacks = make_callbacks(params.get("callback"))  # e.g. the best-snapshot selection
    model.learn(total_timesteps=int(params["n_timesteps"]), callback=callbacks or None)
    venv.close()
    selection = next((c for c in callbacks if isinstance(c, KeepBestOnValidation)), None)
    row: dict[str, Any] = {
        "algo": algo, "seed": seed, "overrides": overrides, "goal_value": goal_value,
        "train_env": train_env, "train_cpu_s": round(time.process_time() - start, 1),
        "validation_env_steps": 0 if selection is None else selection.env_steps,
        "chosen_env_steps": None if selection is None else selection.summary()["chosen_env_steps"],
    }  # fmt: skip
    policy = make_policy(model)
    for name in evals:
        env = gym.make(EVAL_ENVS[name])
        result = run_episodes(env, policy, evaluation_seeds(episodes))
        env.close()
        row[name] = {"success_rate": result.success_rate,
                     "mean_commands_to_ball": round(result.mean_commands_to_ball, 2),
                     "falls": result.falls}  # fmt: skip
    return row


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--algo", required=True, help="a name of baselines.sb3.algos.ALGOS")
    parser.add_argument("--seeds", type=int, nargs="+", default=[100])
    parser.add_argument("--set", type=parse_setting, action="append", default=[],
                        metavar="KEY=VALUE", help="override a hyperparameter (YAML value)")  # fmt: skip
    parser.add_argument("--train-env", choices=sorted(EVAL_ENVS), default="mujoco")
    parser.add_argument("--eval", choices=sorted(EVAL_ENVS), nargs="+", default=["mujoco"])
    parser.add_argument("--goal-value", type=float, default=None,
                        help="pay this at the goal step while training (a probe)")  # fmt: skip
    parser.add_argument("--episodes", type=int, default=100, help="held-out episodes")
    parser.add_argument("--output", type=Path, default=Path("results/sb3_screen.jsonl"))
    args = parser.parse_args(argv)
    overrides = dict(args.set)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    print(f"{'seed':>5} {'where':>7} {'success':>8} {'commands':>9} {'falls':>6} {'cpu s':>7}")
    for seed in args.seeds:
        row = screen(args.algo, seed, overrides, args.train_env, args.eval, args.goal_value,
                     args.episodes)  # fmt: skip
        with args.output.open("a") as stream:  # one whole line per finished run
            stream.write(json.dumps(row) + "\n")
        for name in args.eval:
            score = row[name]
            print(f"{seed:>5} {name:>7} {score['success_rate']:>8.0%} "
                  f"{score['mean_commands_to_ball']:>9.2f} {score['falls']:>6} "
                  f"{row['train_cpu_s']:>7}", flush=True)  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
