"""How far results on the kinematic twin carry over to the MuJoCo env (the transfer gap).

On the common held-out protocol (``envs.evaluation`` seeds, default settings), each policy
runs on ``AiboApproachBall-v0`` and on ``AiboApproachBallKinematic-v0`` with the same
seeds: the greedy script, the handcrafted fuzzy controller, a random policy (its own
generator per episode, seeded by the episode's seed), PPO trained on MuJoCo and PPO
trained on the twin only (``python -m baselines.train --algo ppo``, the second with
``--pretrain-env AiboApproachBallKinematic-v0 --timesteps 0``), and the speed-fitness
fuzzy GA (``fuzzy_agent.learner`` defaults) trained on MuJoCo and on the twin only
(``LearnerConfig.env_id``); each learner trained once, seed 0, and cached under
``runs/twin_transfer/``. Targets per policy (issue 12): success within 3 percentage
points, mean commands to the ball within 7 %.

Also plots the ball's pixels of both envs for the same seeds: MuJoCo's greedy episode,
the same commands replayed open loop on the twin, and the twin's own greedy episode.

    python benchmarks/twin_transfer.py                      # about 20 min (training included)
    python benchmarks/twin_transfer.py --episodes 10 --no-learners --out /tmp/transfer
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
from aibo_common.files import save_figure_atomic, write_text_atomic
from aibo_common.spec import EVAL_EPISODES, N_COMMANDS
from envs.evaluation import EvaluationResult, evaluation_seeds, run_episode
from envs.scripted import greedy_policy
from fuzzy_agent.handcrafted import handcrafted_actor
from fuzzy_agent.learner import LearnerConfig, as_policy, load_policy, train

Policy = Callable[[np.ndarray], int]
PolicyFactory = Callable[[int], Policy]
"""Seed -> the policy of that episode (a fresh generator for the random one)."""

SUCCESS_TOLERANCE = 0.03
COMMANDS_TOLERANCE = 0.07
FUZZY_BUDGET = 50_000
"""Env steps of the fuzzy learner's runs (the full comparison's budget)."""


def random_factory(seed: int) -> Policy:
    """Uniform random commands from a generator seeded by the episode's seed."""
    rng = np.random.default_rng(seed)
    return lambda observation: int(rng.integers(N_COMMANDS))


def train_ppo(run_dir: Path, steps: int, on_twin: bool = False, seed: int = 0) -> Policy:
    """PPO trained by :mod:`baselines.train` (or loaded from its finished ``run_dir``).

    ``on_twin``: all ``steps`` on the kinematic twin (pre-training) and none on MuJoCo.
    """
    from baselines.sb3.policy import RUN_FILE
    from baselines.sb3.policy import load_policy as load_sb3_policy
    from baselines.sb3.training import Args
    from baselines.sb3.training import train as train_sb3

    if not (run_dir / RUN_FILE).is_file():
        twin = {"pretrain_env": envs.KINEMATIC_ENV_ID, "pretrain_steps": steps, "timesteps": 0}
        train_sb3(Args(algo="ppo", seed=seed, run_dir=str(run_dir), final_eval_episodes=0,
                       tensorboard=False, verbose=0, eval_freq=0, eval_episodes=1,
                       **(twin if on_twin else {"timesteps": steps})))  # fmt: skip
    return load_sb3_policy(run_dir)


def train_fuzzy(run_dir: Path, env_id: str, seed: int = 0) -> Policy:
    """The speed-fitness GA's best actor, trained on ``env_id`` (or loaded from ``run_dir``)."""
    actor = run_dir / "actor.json"
    if not actor.is_file():
        config = LearnerConfig(seed=seed, budget_steps=FUZZY_BUDGET, env_id=env_id)
        actor = train(config, run_dir).best_actor_path
    return load_policy(actor)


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
    parser.add_argument("--no-learners", action="store_true", help="skip the PPO and fuzzy GA rows")
    parser.add_argument("--ppo-steps", type=int, default=30000, help="PPO training steps")
    parser.add_argument("--runs", type=Path, default=Path("runs/twin_transfer"),
                        help="the learners' run folders (trained there if missing)")  # fmt: skip
    parser.add_argument("--out", type=Path, default=Path("docs/figures"), help="output folder")
    args = parser.parse_args(argv)
    seeds = evaluation_seeds(args.episodes)
    actor = handcrafted_actor()
    factories: dict[str, PolicyFactory] = {
        "greedy": lambda seed: greedy_policy,
        "handcrafted fuzzy": lambda seed: as_policy(actor),
        "random": random_factory,
    }
    if not args.no_learners:
        steps = f"{args.ppo_steps // 1000}k steps"
        ppo = train_ppo(args.runs / "ppo_mujoco", args.ppo_steps)
        factories[f"PPO trained on MuJoCo ({steps})"] = lambda seed: ppo
        ppo_twin = train_ppo(args.runs / "ppo_twin", args.ppo_steps, on_twin=True)
        factories[f"PPO trained on the twin only ({steps})"] = lambda seed: ppo_twin
        budget = f"{FUZZY_BUDGET // 1000}k steps"
        fuzzy = train_fuzzy(args.runs / "fuzzy_mujoco", envs.ENV_ID)
        factories[f"fuzzy GA trained on MuJoCo ({budget})"] = lambda seed: fuzzy
        fuzzy_twin = train_fuzzy(args.runs / "fuzzy_twin", envs.KINEMATIC_ENV_ID)
        factories[f"fuzzy GA trained on the twin only ({budget})"] = lambda seed: fuzzy_twin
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
