"""How far results on the kinematic twin carry over to the MuJoCo env (the transfer gap).

On the common held-out protocol (``envs.evaluation`` seeds, default settings), each policy
runs on ``AiboApproachBall-v0`` and on ``AiboApproachBallKinematic-v0`` with the same
seeds: the greedy script, the handcrafted fuzzy controller, a random policy (its own
generator per episode, seeded by the episode's seed), PPO trained on MuJoCo and PPO trained on the twin only
(SB3, ``baselines/ppo.yml``'s settings, ``baselines.wrappers.ScaleObservation``; each
trained once and cached under ``runs/twin_transfer/``). Targets per policy (issue 12): success within 3 percentage points, mean
commands to the ball within 7 %.

Also plots the ball's pixels of both envs for the same seeds: MuJoCo's greedy episode,
the same commands replayed open loop on the twin, and the twin's own greedy episode.

    python benchmarks/twin_transfer.py                      # about 10 min (PPO: 30k steps)
    python benchmarks/twin_transfer.py --episodes 10 --no-ppo --out /tmp/transfer
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import envs
from baselines.model_files import load_model, save_model
from baselines.wrappers import ScaleObservation, scale_observation
from envs.evaluation import EvaluationResult, evaluation_seeds, run_episode
from envs.files import save_figure_atomic, write_text_atomic
from envs.scripted import greedy_policy
from envs.spec import DEFAULT_GAMMA, EVAL_EPISODES, N_COMMANDS
from fuzzy_agent.handcrafted import handcrafted_actor
from fuzzy_agent.learner import as_policy

Policy = Callable[[np.ndarray], int]
PolicyFactory = Callable[[int], Policy]
"""Seed -> the policy of that episode (a fresh generator for the random one)."""

SUCCESS_TOLERANCE = 0.03
COMMANDS_TOLERANCE = 0.07
PPO_SETTINGS: dict[str, Any] = {
    "n_steps": 256, "batch_size": 64, "n_epochs": 10, "gamma": DEFAULT_GAMMA,
    "gae_lambda": 0.95, "learning_rate": 3.0e-4, "clip_range": 0.2, "ent_coef": 0.0,
}  # fmt: skip
"""``baselines/ppo.yml``'s PPO settings (2 envs)."""


def random_factory(seed: int) -> Policy:
    """Uniform random commands from a generator seeded by the episode's seed."""
    rng = np.random.default_rng(seed)
    return lambda observation: int(rng.integers(N_COMMANDS))


def train_ppo(path: Path, steps: int, env_id: str = envs.ENV_ID, seed: int = 0) -> Policy:
    """Train PPO on ``env_id`` (or load ``path``) and return its deterministic policy."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    torch.set_num_threads(1)  # a small MLP: threads only contend with the env

    if path.exists():
        model = load_model(PPO, path, device="cpu")  # refuses a zip this script did not save
    else:
        vec = make_vec_env(env_id, n_envs=2, seed=seed, wrapper_class=ScaleObservation)
        model = PPO("MlpPolicy", vec, seed=seed, device="cpu", verbose=0, **PPO_SETTINGS)
        model.learn(total_timesteps=steps)
        path.parent.mkdir(parents=True, exist_ok=True)
        save_model(model, path)

    def policy(observation: np.ndarray) -> int:
        action, _ = model.predict(scale_observation(observation), deterministic=True)
        return int(action)

    return policy


def evaluate(
    env_id: str, factory: PolicyFactory, seeds: list[int], **env_kwargs: Any
) -> EvaluationResult:
    """One episode per seed of ``factory(seed)`` on ``env_id``."""
    env = gym.make(env_id, **env_kwargs)
    try:
        return EvaluationResult(tuple(run_episode(env, factory(seed), seed) for seed in seeds))
    finally:
        env.close()


def pixel_trajectories(seed: int) -> dict[str, np.ndarray]:
    """Ball pixels per command from ``seed``, in three runs.

    MuJoCo's greedy episode, the same commands replayed on the twin (open loop), and the
    twin's own greedy episode.
    """
    mujoco_env = gym.make(envs.ENV_ID)
    obs, _ = mujoco_env.reset(seed=seed)
    mujoco_d, commands = [float(obs[1])], []
    terminated = truncated = False
    while not (terminated or truncated):
        commands.append(greedy_policy(obs))
        obs, _, terminated, truncated, _ = mujoco_env.step(commands[-1])
        mujoco_d.append(float(obs[1]))
    mujoco_env.close()
    twin = gym.make(envs.KINEMATIC_ENV_ID, episode_ending="continue")
    obs, _ = twin.reset(seed=seed)
    replay_d = [float(obs[1])]
    for command in commands:
        obs, *_ = twin.step(command)
        replay_d.append(float(obs[1]))
    twin.close()
    twin = gym.make(envs.KINEMATIC_ENV_ID)
    obs, _ = twin.reset(seed=seed)
    own_d = [float(obs[1])]
    terminated = truncated = False
    while not (terminated or truncated):
        obs, _, terminated, truncated, _ = twin.step(greedy_policy(obs))
        own_d.append(float(obs[1]))
    return {"mujoco": np.array(mujoco_d), "replay": np.array(replay_d), "twin": np.array(own_d)}


def plot_trajectories(seeds: list[int], path: Path) -> Path:
    """Ball pixels of MuJoCo and the twin for each seed (one panel per seed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, len(seeds), figsize=(4.4 * len(seeds), 3.6), squeeze=False)
    for ax, seed in zip(axes[0], seeds):
        runs = pixel_trajectories(seed)
        ax.plot(runs["mujoco"], color="tab:blue", label="MuJoCo, greedy")
        ax.plot(runs["replay"], color="tab:orange", linestyle="--", label="twin, same commands")
        ax.plot(runs["twin"], color="tab:green", linestyle=":", label="twin, greedy")
        ax.set_yscale("symlog", linthresh=10.0)
        ax.set_xlabel("command")
        ax.set_ylabel("ball pixels d")
        ax.set_title(f"seed {seed}")
    axes[0, 0].legend(loc="upper left", fontsize=8)
    figure.tight_layout()
    saved = save_figure_atomic(figure, path, dpi=110)
    plt.close(figure)
    return saved


def main(argv: list[str] | None = None) -> None:
    """Run every policy on both envs, print and write the table, draw the figure."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--episodes", type=int, default=EVAL_EPISODES, help="held-out episodes")
    parser.add_argument("--no-ppo", action="store_true", help="skip the PPO row")
    parser.add_argument("--ppo-steps", type=int, default=30000, help="PPO training steps on MuJoCo")
    parser.add_argument("--ppo-model", type=Path, default=Path("runs/twin_transfer/ppo_mujoco.zip"),
                        help="trained model (trained and saved there if missing)")  # fmt: skip
    parser.add_argument("--out", type=Path, default=Path("docs/figures"), help="output folder")
    args = parser.parse_args(argv)
    seeds = evaluation_seeds(args.episodes)
    actor = handcrafted_actor()
    factories: dict[str, PolicyFactory] = {
        "greedy": lambda seed: greedy_policy,
        "handcrafted fuzzy": lambda seed: as_policy(actor),
        "random": random_factory,
    }
    if not args.no_ppo:
        steps = f"{args.ppo_steps // 1000}k steps"
        ppo = train_ppo(args.ppo_model, args.ppo_steps)
        factories[f"PPO trained on MuJoCo ({steps})"] = lambda seed: ppo
        twin_model = args.ppo_model.with_name(
            args.ppo_model.stem.replace("mujoco", "twin") + ".zip"
        )
        ppo_twin = train_ppo(twin_model, args.ppo_steps, envs.KINEMATIC_ENV_ID)
        factories[f"PPO trained on the twin only ({steps})"] = lambda seed: ppo_twin
    lines = [
        f"Held-out seeds {seeds[0]}..{seeds[-1]} ({len(seeds)} episodes), default settings.",
        "",
        "| policy | success MuJoCo | success twin | gap (pp) | commands MuJoCo | commands twin | gap | within targets |",
        "|---|---|---|---|---|---|---|---|",
    ]
    rows: list[tuple[str, PolicyFactory, dict[str, Any]]] = [
        (n, f, {}) for n, f in factories.items()
    ]
    rows += [  # the randomised gait and the occlusion model, on the greedy script
        ("greedy, randomize_dynamics=True", factories["greedy"], {"randomize_dynamics": True}),
        ("greedy, num_obstacles=2", factories["greedy"], {"num_obstacles": 2}),
    ]
    for name, factory, kwargs in rows:
        real = evaluate(envs.ENV_ID, factory, seeds, **kwargs)
        twin = evaluate(envs.KINEMATIC_ENV_ID, factory, seeds, **kwargs)
        gap = twin.success_rate - real.success_rate
        rel = (twin.mean_commands_to_ball - real.mean_commands_to_ball) / real.mean_commands_to_ball
        ok = abs(gap) <= SUCCESS_TOLERANCE + 1e-9 and (
            math.isnan(rel) or abs(rel) <= COMMANDS_TOLERANCE
        )
        lines.append(
            f"| {name} | {real.success_rate:.0%} | {twin.success_rate:.0%} | {100 * gap:+.0f} "
            f"| {real.mean_commands_to_ball:.1f} | {twin.mean_commands_to_ball:.1f} | {rel:+.1%} "
            f"| {'yes' if ok else 'no'} |"
        )
        print(lines[-1], flush=True)
    table = "\n".join(lines)
    print(table)
    write_text_atomic(args.out / "twin_transfer.md", table + "\n")
    figure = plot_trajectories(seeds[:3], args.out / "twin_transfer_pixels.png")
    print(f"wrote {args.out / 'twin_transfer.md'} and {figure}")


if __name__ == "__main__":
    main()
