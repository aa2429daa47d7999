"""Reproduce the AHC learner table of docs/learner.md, on the experiment harness.

Trains every variant of the fuzzy AHC learner on every training seed (50,000 env-step
budget), evaluates the best controller on the shared held-out protocol (100 episodes,
``envs.evaluation``), and also evaluates the handcrafted controller and random initial
actors (generation 0, 4 per seed). The study is data (:class:`Study`, its variants a
table); every run is a job of :mod:`baselines.harness.jobs` (folder
``runs/learner_study/runs/<variant>__<seed>/``; finished jobs are skipped, interrupted
learner runs resume from their checkpoint, a changed config or code reruns), and the
report is :mod:`baselines.harness.report`'s (``summary.md`` with 95 % intervals, plots, CSVs).

Usage (two processes at a time on a 2-core machine)::

    python benchmarks/learner_study.py --variants paper textbook --seeds 0 1 2 --workers 2
    python benchmarks/learner_study.py --variants return return_hc --seeds 0 1 2 --workers 2
    python benchmarks/learner_study.py --report-only      # the report from finished runs
    python benchmarks/learner_study.py --backend ray --ray-address auto   # on a Ray cluster
"""

from __future__ import annotations

import os
import shutil
import sys
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Annotated, Any

import tyro

from aibo_common.files import write_csv_atomic
from baselines.agents import load_fuzzy_ahc_policy, train_fuzzy_ahc
from baselines.harness.cli import fail, parse
from baselines.harness.contract import TrainRequest
from baselines.harness.jobs import (
    EPISODE_FIELDS,
    EPISODES_FILE,
    Job,
    JobContext,
    JobOutput,
    collect_finished,
    evaluate_into,
    seeded_jobs,
)
from baselines.harness.ray_backend import BackendKind, RayOptions, make_backend
from baselines.harness.report import ReportInfo, write_report
from baselines.harness.run import run_jobs
from envs.evaluation import EvaluationResult, evaluate_policy
from fuzzy_agent import handcrafted_actor
from fuzzy_agent.learner import PAPER_SETTINGS, LearnerConfig, as_policy, initial_population

VARIANTS: dict[str, tuple[str, dict[str, Any]]] = {
    "paper": ("learned: td fitness (paper, 1 / mean abs TD error), paper TD form, random init",
              {**PAPER_SETTINGS, "init": "random"}),
    "textbook": ("learned: td fitness, textbook TD(lambda), random init",
                 {**PAPER_SETTINGS, "td_form": "textbook", "init": "random"}),
    "return": ("learned: return fitness (paper's GA otherwise), random init",
               {**PAPER_SETTINGS, "fitness": "return", "init": "random"}),
    "return_hc": ("learned: return fitness (paper's GA otherwise), handcrafted init",
                  {**PAPER_SETTINGS, "fitness": "return", "init": "handcrafted"}),
    "speed": ("learned: speed fitness GA (the defaults), random init", {"init": "random"}),
    "speed_hc": ("learned: speed fitness GA (the defaults), handcrafted init",
                 {"init": "handcrafted"}),
}  # fmt: skip
"""The learner variants: (label, :class:`~fuzzy_agent.learner.LearnerConfig` settings)."""


@dataclass(frozen=True)
class Study:
    """Options of the learner study (``python benchmarks/learner_study.py --help``)."""

    variants: tuple[str, ...] = tuple(VARIANTS)
    """Learner variants to run: paper, textbook, return, return_hc, speed, speed_hc."""
    seeds: tuple[int, ...] = (0, 1, 2)
    """Training seeds of every variant (and of the random initial actors)."""
    budget: int = 50_000
    """Env-step budget of each learner run."""
    eval_freq: int = 5000
    """Env steps between held-out evaluations of the best controller (the learning curve)."""
    eval_episodes: int = 20
    """Held-out episodes per learning-curve point."""
    final_eval_episodes: int = 100
    """Held-out episodes of each final evaluation."""
    random_actors: int = 4
    """Random initial actors evaluated per seed (the "no learning" row)."""
    baselines: bool = True
    """Also evaluate the handcrafted controller and the random initial actors."""
    output_dir: Path = Path("runs/learner_study")
    """The study's folder (jobs under runs/, the report at the top)."""
    workers: int = 1
    """Parallel processes, or the CPUs of a local Ray instance (results do not depend on it)."""
    backend: BackendKind = "local"
    """Where jobs run: local (worker processes) or ray (Ray tasks; docs/ray.md)."""
    ray: Annotated[RayOptions, tyro.conf.arg(name="")] = RayOptions()
    """Ray backend options."""
    report_only: bool = False
    """Run nothing: write the report from the finished runs."""
    figures: Path | None = None
    """Also copy the learning curves and each variant's seed-0 membership plot here."""


def run_learner(config: Mapping[str, Any], context: JobContext) -> JobOutput:
    """Train one variant on one seed (resuming an interrupted run), then evaluate it."""
    outcome = train_fuzzy_ahc(
        config["settings"],
        TrainRequest(seed=config["seed"], budget=config["budget"], run_dir=context.job_dir,
                     eval_freq=config["eval_freq"], eval_episodes=config["eval_episodes"],
                     verbose=context.verbose, resume=context.resume),
    )  # fmt: skip
    policy = load_fuzzy_ahc_policy(context.job_dir, config["seed"])
    evaluation = evaluate_into(policy, context.job_dir, config["final_eval_episodes"])
    assert outcome.learning_curve is not None
    curve = str(outcome.learning_curve.relative_to(context.job_dir))
    return JobOutput(evaluation=evaluation, env_steps=outcome.env_steps, learning_curve=curve)


def run_handcrafted(config: Mapping[str, Any], context: JobContext) -> JobOutput:
    """Evaluate the handcrafted controller."""
    policy = as_policy(handcrafted_actor())
    return JobOutput(evaluate_into(policy, context.job_dir, config["final_eval_episodes"]))


def run_random_actors(config: Mapping[str, Any], context: JobContext) -> JobOutput:
    """Evaluate the first random initial actors of a seed; their episodes pooled."""
    template = handcrafted_actor()
    population = initial_population(
        LearnerConfig.paper(seed=config["seed"], init="random"), template
    )
    episodes = tuple(
        episode
        for genes in population[: config["actors"]]
        for episode in evaluate_policy(
            as_policy(template.with_parameters(genes)), n_episodes=config["final_eval_episodes"]
        ).episodes
    )
    pooled = EvaluationResult(episodes=episodes)
    write_csv_atomic(context.job_dir / EPISODES_FILE, pooled.to_records(), EPISODE_FIELDS)
    return JobOutput(evaluation=pooled.summary())


def make_jobs(study: Study) -> list[Job]:
    """The study's jobs: baselines first, then variants x seeds."""
    evaluation = {"final_eval_episodes": study.final_eval_episodes}
    jobs: list[Job] = []
    if study.baselines:
        jobs.append(Job(name="handcrafted", group="handcrafted", label="handcrafted controller",
                        seed=0, title="handcrafted controller", runner=run_handcrafted,
                        config=evaluation))  # fmt: skip
        jobs += seeded_jobs(
            "random", f"random initial actors (generation 0, {study.random_actors} per seed)",
            study.seeds, run_random_actors, {**evaluation, "actors": study.random_actors},
            title="random initial actors", cost=study.random_actors,
        )  # fmt: skip
    for name in study.variants:
        label, settings = VARIANTS[name]
        config = {**evaluation, "settings": settings, "budget": study.budget,
                  "eval_freq": study.eval_freq, "eval_episodes": study.eval_episodes}  # fmt: skip
        jobs += seeded_jobs(name, label, study.seeds, run_learner, config,
                            title=f"{study.budget // 1000}k steps", cost=study.budget / 1000,
                            resumable=True)  # fmt: skip
    return jobs


def main(argv: list[str] | None = None) -> int:
    """Run the study (or only its report); returns 1 if a job failed."""
    prog = "python benchmarks/learner_study.py"
    study = parse(Study, argv, prog, (__doc__ or "").splitlines()[0])
    unknown = [v for v in study.variants if v not in VARIANTS]
    if unknown:
        fail(prog, f"unknown variants {unknown}; choose from {', '.join(VARIANTS)}")
    if study.budget < 1:
        fail(prog, f"--budget must be a whole number of env steps >= 1, got {study.budget}")
    jobs = make_jobs(study)
    failed = 0
    wall = 0.0
    if not study.report_only:
        try:
            backend = make_backend(study.backend, study.workers, study.ray)
        except (ImportError, OSError, ValueError) as error:
            fail(prog, f"--backend {study.backend}: {error}")
        run = run_jobs(jobs, study.output_dir, backend, description="learner study")
        failed, wall = len(run.failed), run.wall_time_s
    # The report covers every variant finished in the folder, not only this invocation's.
    every = make_jobs(replace(study, variants=tuple(VARIANTS), baselines=True))
    finished, records, missing = collect_finished(every, study.output_dir)
    if not finished:
        fail(prog, f"no finished run in {study.output_dir}")
    write_report(
        study.output_dir, finished, records,
        ReportInfo(
            title="Fuzzy AHC learner study",
            description="The fuzzy actor-critic + GA learner's variants on AiboApproachBall-v0.",
            settings=f"Seeds {list(study.seeds)}; {study.budget} env steps per learner run; "
            f"learning curve: the best controller so far every {study.eval_freq} env steps on "
            f"{study.eval_episodes} held-out episodes; final evaluation on "
            f"{study.final_eval_episodes} held-out episodes (random actors: "
            f"{study.random_actors} per seed, their episodes pooled).",
            command=" ".join([prog, *(argv if argv is not None else sys.argv[1:])]),
            workers=study.workers, wall_time_s=wall, curve_episodes=study.eval_episodes,
            left_out=tuple(job.title for job in missing),
        ),
    )  # fmt: skip
    print(f"report: {study.output_dir / 'summary.md'}")
    if study.figures is not None:
        study.figures.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(study.output_dir / "learning_curves.png",
                        study.figures / "learner_curves.png")  # fmt: skip
        for job in finished:
            source = study.output_dir / "runs" / job.name / "learner" / "membership_comparison.png"
            if job.seed == 0 and source.exists():
                shutil.copyfile(source, study.figures / f"learner_membership_{job.group}.png")
    return 1 if failed else 0


if __name__ == "__main__":
    os.environ.setdefault("MPLBACKEND", "Agg")
    sys.exit(main())
