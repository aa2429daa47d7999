"""PPO on each ``episode_ending`` mode of AiboApproachBall-v0, evaluated on one protocol.

Trains PPO (the shipped hyperparameters, ``baselines/sb3/ppo.yml``) with the env's
``episode_ending`` set to each of :data:`aibo_common.spec.EPISODE_ENDINGS`, several seeds each,
and evaluates every final policy on the shared held-out protocol (``envs.evaluation``:
100 episodes of the default env; success = the ball filled ``goal_ball_pixels``). Every
(mode, seed) is a job of :mod:`baselines.harness.jobs` (finished jobs are skipped, a changed
config or code reruns) and the report is :mod:`baselines.harness.report`'s, one row per mode::

    python benchmarks/episode_endings.py --timesteps 30000 --seeds 0 1 2 --output-dir runs/endings

The table lands in ``{output-dir}/summary.md`` (summarised in docs/episode_endings.md).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from aibo_common.files import write_text_atomic
from aibo_common.spec import ENV_ID, EPISODE_ENDINGS, EVAL_EPISODES
from baselines.harness.cli import fail, parse
from baselines.harness.jobs import Job, JobContext, JobOutput, evaluate_into, seeded_jobs
from baselines.harness.local import LocalBackend
from baselines.harness.report import ReportInfo, write_report
from baselines.harness.run import run_jobs
from baselines.sb3.algos import default_conf_file

MIN_TIMESTEPS = 1000
"""Smallest budget that gives a learning curve of a few points."""


@dataclass(frozen=True)
class Study:
    """Options of the episode-ending study (``python benchmarks/episode_endings.py --help``)."""

    timesteps: int = 30_000
    """PPO budget per run, in env steps."""
    seeds: tuple[int, ...] = (0, 1, 2)
    """Training seeds of every mode."""
    modes: tuple[str, ...] = EPISODE_ENDINGS
    """The training envs' episode endings (aibo_common.spec.EPISODE_ENDINGS)."""
    eval_episodes: int = 20
    """Held-out episodes of each of the three learning-curve points (on the default env)."""
    final_eval_episodes: int = EVAL_EPISODES
    """Held-out episodes of each final evaluation (on the default env)."""
    output_dir: Path = Path("runs/endings")
    """The study's folder (jobs under runs/, the report at the top)."""
    workers: int = 1
    """Parallel training processes (results do not depend on it)."""


def run_mode(config: Mapping[str, Any], context: JobContext) -> JobOutput:
    """Train PPO with the env's ``episode_ending`` set to the mode, then evaluate it."""
    from baselines.sb3.policy import load_policy
    from baselines.sb3.training import Args, train

    conf = yaml.safe_load(default_conf_file("ppo").read_text())
    conf[ENV_ID]["env_kwargs"] = {"episode_ending": config["mode"]}
    conf_file = write_text_atomic(context.job_dir / "ppo.yml", yaml.safe_dump(conf))
    result = train(
        Args(algo="ppo", timesteps=config["timesteps"], seed=config["seed"],
             conf_file=str(conf_file), run_dir=str(context.job_dir / "ppo"), tensorboard=False,
             verbose=context.verbose, eval_freq=config["timesteps"] // 3,
             eval_episodes=config["eval_episodes"], final_eval_episodes=0)
    )  # fmt: skip
    evaluation = evaluate_into(load_policy(result.run_dir), context.job_dir,
                               config["final_eval_episodes"])  # fmt: skip
    curve = str(result.learning_curve_path.relative_to(context.job_dir))
    return JobOutput(evaluation=evaluation, env_steps=result.env_steps, learning_curve=curve)


def make_jobs(study: Study) -> list[Job]:
    """One job per (mode, seed), modes in the order of ``study.modes``."""
    config = {"timesteps": study.timesteps, "eval_episodes": study.eval_episodes,
              "final_eval_episodes": study.final_eval_episodes}  # fmt: skip
    return [
        job
        for mode in study.modes
        for job in seeded_jobs(
            mode,
            f"`{mode}`" + (" (default)" if mode == EPISODE_ENDINGS[0] else ""),
            study.seeds,
            run_mode,
            {**config, "mode": mode},
            title=f"{study.timesteps} steps",
            cost=study.timesteps,
        )  # fmt: skip
    ]


def main(argv: list[str] | None = None) -> int:
    """Run every (mode, seed) and write the report; returns 1 if a job failed."""
    prog = "python benchmarks/episode_endings.py"
    study = parse(Study, argv, prog, (__doc__ or "").splitlines()[0])
    if study.timesteps < MIN_TIMESTEPS:
        fail(prog, f"--timesteps must be >= {MIN_TIMESTEPS}, got {study.timesteps}")
    unknown = [m for m in study.modes if m not in EPISODE_ENDINGS]
    if unknown:
        fail(prog, f"unknown modes {unknown}; choose from {', '.join(EPISODE_ENDINGS)}")
    jobs = make_jobs(study)
    run = run_jobs(jobs, study.output_dir, LocalBackend(study.workers),
                   description="episode endings")  # fmt: skip
    write_report(
        study.output_dir, jobs, run.records,
        ReportInfo(
            title="PPO on each episode ending of AiboApproachBall-v0",
            description="PPO (baselines/sb3/ppo.yml) trained with each episode_ending, every "
            "final policy evaluated on the default env's held-out protocol.",
            settings=f"Seeds {list(study.seeds)}; {study.timesteps} env steps per run; "
            f"learning curve every {study.timesteps // 3} env steps on {study.eval_episodes} "
            f"held-out episodes, final evaluation on {study.final_eval_episodes}; all "
            "evaluations on the default env (absorbing ending).",
            command=" ".join([prog, *(argv if argv is not None else sys.argv[1:])]),
            workers=study.workers, wall_time_s=run.wall_time_s,
            curve_episodes=study.eval_episodes,
            row_title="Training `episode_ending`",
        ),
    )  # fmt: skip
    print(f"report: {study.output_dir / 'summary.md'}")
    return 1 if run.failed else 0


if __name__ == "__main__":
    os.environ.setdefault("MPLBACKEND", "Agg")
    sys.exit(main())
