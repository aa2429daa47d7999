"""The comparison's cost model, measured: CPU seconds per unit of work of its jobs.

Prints, on this machine, what ``baselines/cost_model.py`` holds:

1. a job's start-up: a spawned process that imports the jobs' modules (torch, SB3,
   MuJoCo, ...) against a process forked from the local backend's preloaded fork server;
2. one command of a held-out episode on MuJoCo (the handcrafted controller, and an SB3
   policy, whose choice costs more) and on the kinematic twin (SB3 policy);
3. one training env step of every SB3 algorithm of the comparison (its YAML's settings,
   gradient updates included), on the twin and on MuJoCo;
4. one training env step of the fuzzy learner (an actor's command and the critic's TD
   step), on the twin and on MuJoCo;

and what a held-out episode costs at 25 (an agent that reaches the ball) and 180
commands (one that does not). Times are CPU seconds of the process that did the work
(``time.process_time``; a shared machine's wall clock counts other processes' turns);
wall seconds beside them. One core; run it under the project's heavy lock.

    python benchmarks/compare_cost.py           # about 2 minutes of CPU
    python benchmarks/compare_cost.py --quick   # a smoke run (numbers meaningless)
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import envs
from aibo_common.spec import ENV_ID
from baselines.compare import JOB_PRELOAD
from baselines.harness.jobs import Job, JobContext, JobOutput
from baselines.harness.local import LocalBackend
from baselines.harness.run import run_jobs

SUMMARY = {"episodes": 1.0, "success_rate": 1.0, "mean_commands_to_ball": 25.0,
           "std_commands_to_ball": 0.0, "mean_return": 28.9, "falls": 0.0}  # fmt: skip
ALGOS = ("ppo", "a2c", "dqn", "qrdqn")


class Clock:
    """CPU and wall time of a block (this process)."""

    def __enter__(self) -> Clock:
        self.cpu, self.wall = time.process_time(), time.perf_counter()
        return self

    def __exit__(self, *exc: object) -> None:
        self.cpu = time.process_time() - self.cpu
        self.wall = time.perf_counter() - self.wall


def children_cpu() -> float:
    """CPU seconds of this process's finished children so far."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def empty_runner(config: Mapping[str, Any], context: JobContext) -> JobOutput:
    """A job that does nothing but write its process's CPU time so far (its start-up)."""
    del config
    (context.job_dir / "cpu.txt").write_text(repr(time.process_time()))
    return JobOutput(evaluation=SUMMARY)


def start_up(jobs: int) -> dict[str, tuple[float, float]]:
    """Per job: (CPU, wall) of a spawned import of the jobs' modules, and of forked empty jobs."""
    costs: dict[str, tuple[float, float]] = {}
    code = "".join(f"import {module}\n" for module in JOB_PRELOAD)
    before, wall = children_cpu(), time.perf_counter()
    for _ in range(2):
        subprocess.run([sys.executable, "-c", code], check=True)
    costs["spawned process importing the jobs' modules"] = (
        (children_cpu() - before) / 2, (time.perf_counter() - wall) / 2)  # fmt: skip
    batch = [Job(name=f"empty{i}", group="g", label="G", seed=i, title=f"empty {i}",
                 runner=empty_runner) for i in range(jobs + 1)]  # fmt: skip
    with tempfile.TemporaryDirectory() as folder:
        backend = LocalBackend(1, preload=JOB_PRELOAD, start_method="forkserver")
        run_jobs(batch[:1], Path(folder) / "warm", backend, verbose=0)  # starts the server
        wall = time.perf_counter()
        run_jobs(batch[1:], Path(folder) / "timed", backend, verbose=0)
        forked_wall = (time.perf_counter() - wall) / jobs
        # A forked job's CPU clock starts at its fork; it wrote the clock at its end.
        runs = Path(folder) / "timed" / "runs"
        forked_cpu = sum(float((runs / j.name / "cpu.txt").read_text()) for j in batch[1:])
    costs["job forked from the preloaded server (empty job)"] = (forked_cpu / jobs, forked_wall)
    return costs


def eval_step(policy: Callable[[np.ndarray], int], env_id: str, episodes: int) -> tuple[float, int]:
    """CPU seconds per command of ``episodes`` held-out episodes of ``policy`` on ``env_id``."""
    from envs.evaluation import evaluation_seeds, run_episodes

    env = gym.make(env_id)
    run_episodes(env, policy, evaluation_seeds(1))  # first-use costs (numba, caches)
    with Clock() as clock:
        result = run_episodes(env, policy, evaluation_seeds(episodes))
    env.close()
    commands = sum(e.length for e in result.episodes)
    return clock.cpu / commands, commands


def sb3_model(algo: str, env_id: str) -> Any:
    """A fresh SB3 model of ``algo`` with its YAML's settings, on ``env_id`` (as training does)."""
    import torch
    from stable_baselines3.common.env_util import make_vec_env

    from baselines.sb3.algos import algo_class
    from baselines.sb3.hyperparams import load_hyperparams
    from baselines.sb3.training import InfoListVecEnv, constructor_kwargs, env_wrapper_factory

    torch.set_num_threads(1)
    torch.distributions.Distribution.set_default_validate_args(False)
    hyperparams = load_hyperparams(algo, ENV_ID)
    vec_env = make_vec_env(
        env_id, n_envs=int(hyperparams.get("n_envs", 1)), seed=0,
        wrapper_class=env_wrapper_factory(hyperparams.get("env_wrapper")),
        vec_env_cls=InfoListVecEnv,
    )  # fmt: skip
    return algo_class(algo)(
        hyperparams.get("policy", "MlpPolicy"), vec_env, seed=0, device="cpu", verbose=0,
        **constructor_kwargs(hyperparams),
    )  # fmt: skip


def train_step(algo: str, env_id: str, steps: int) -> float:
    """CPU seconds per training env step of ``algo`` on ``env_id`` (after 1024 warm-up steps)."""
    model = sb3_model(algo, env_id)
    model.learn(min(1024, steps))
    with Clock() as clock:
        model.learn(steps, reset_num_timesteps=False)
    model.get_env().close()
    return clock.cpu / steps


def fuzzy_step(env_id: str, trials: int) -> float:
    """CPU seconds per trial env step of the fuzzy learner (random actors, the TD critic)."""
    from fuzzy_agent.encodings import FreeEncoding
    from fuzzy_agent.handcrafted import handcrafted_actor, handcrafted_critic
    from fuzzy_agent.learner.trials import TrialRunner, TrialSetup, TrialTask

    template = handcrafted_actor()
    critic = handcrafted_critic(template)
    encoding = FreeEncoding(template, [False, True])
    rng = np.random.default_rng(0)
    runner = TrialRunner(TrialSetup(template, critic.inputs, 0.1, 0.9, 0.7, "paper", env_id))
    tasks = [TrialTask(tuple(encoding.decode(encoding.random(rng)).tolist()),
                       tuple(critic.consequents.tolist()), (i,)) for i in range(trials + 1)]  # fmt: skip
    runner.run(tasks[0])  # first-use costs
    with Clock() as clock:
        steps = sum(runner.run(task).steps for task in tasks[1:])
    runner.close()
    return clock.cpu / steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="a smoke run: tiny samples")
    args = parser.parse_args()
    quick = args.quick
    print(f"{platform.node()}, {os.cpu_count()} CPUs, {platform.processor() or platform.machine()}, "
          f"Python {platform.python_version()}, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")  # fmt: skip
    print(f"load average at the start: {os.getloadavg()[0]:.2f}\n")

    print("| start-up of a job | CPU s | wall s |\n|---|---|---|")
    for what, (cpu, wall) in start_up(2 if quick else 6).items():
        print(f"| {what} | {cpu:.2f} | {wall:.2f} |")

    from baselines.sb3.policy import make_policy
    from fuzzy_agent.handcrafted import handcrafted_actor

    actor = handcrafted_actor()
    ppo = sb3_model("ppo", ENV_ID)
    sb3_policy = make_policy(ppo)
    episodes = 2 if quick else 20
    print("\n| one command of an evaluation episode | CPU ms | commands |\n|---|---|---|")
    rows = {
        f"{ENV_ID}, handcrafted controller": eval_step(actor.command, ENV_ID, episodes),
        f"{ENV_ID}, SB3 PPO policy": eval_step(sb3_policy, ENV_ID, max(1, episodes // 4)),
        f"{envs.KINEMATIC_ENV_ID}, SB3 PPO policy": eval_step(
            sb3_policy, envs.KINEMATIC_ENV_ID, episodes * 5
        ),
    }
    for what, (seconds, commands) in rows.items():
        print(f"| {what} | {1e3 * seconds:.3f} | {commands} |")
    mujoco_eval = rows[f"{ENV_ID}, SB3 PPO policy"][0]
    print(f"\nA held-out episode on MuJoCo (SB3 policy): {25 * mujoco_eval:.2f} CPU s at 25 "
          f"commands (an agent that reaches the ball), {180 * mujoco_eval:.2f} at 180 (one "
          "that does not).")  # fmt: skip

    print("\n| one training env step | on the twin, CPU ms | on MuJoCo, CPU ms |\n|---|---|---|")
    twin_steps, mujoco_steps = (256, 128) if quick else (4096, 1536)
    for algo in ALGOS:
        twin = train_step(algo, envs.KINEMATIC_ENV_ID, twin_steps)
        mujoco = train_step(algo, ENV_ID, mujoco_steps)
        print(f"| SB3 {algo} | {1e3 * twin:.3f} | {1e3 * mujoco:.3f} |")
    trials = 2 if quick else 40
    twin = fuzzy_step(envs.KINEMATIC_ENV_ID, trials * 5)
    mujoco = fuzzy_step(ENV_ID, max(1, trials // 4))
    print(f"| fuzzy learner (actor + TD critic) | {1e3 * twin:.3f} | {1e3 * mujoco:.3f} |")
    print(f"\nload average at the end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
