"""Compare agents x seeds on the shared held-out evaluation protocol.

Usage::

    python -m baselines.compare --preset quick --output-dir results/quick --workers 2

Each (agent, seed) is one job: train the agent (learners only) for its env-step budget,
with periodic held-out evaluations (the learning curve), then evaluate the final policy
with :func:`envs.evaluation.evaluate_policy`. Jobs run in ``--workers`` processes, each
single-threaded and seeded by its own seed only, so the results do not depend on the
number of workers or on the order jobs finish in. A job's folder is
``{output_dir}/runs/{env}__{agent}__{seed}/``; its ``result.json`` is written last, and a
rerun skips jobs whose ``result.json`` matches the job's settings (``--force`` reruns
them). A failed job is reported (``error.txt`` in its folder, a line in the summary and a
non-zero exit status) and the others go on. The report (:mod:`baselines.report`) is then
written from all finished jobs: ``summary.md``, ``summary.csv``, ``runs.csv``,
``learning_curves.csv``, ``episodes.csv``, ``learning_curves.png``,
``commands_to_ball.png`` and ``summary.txt``.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import shutil
import sys
import time
import traceback
from collections.abc import Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import envs
from baselines.agents import AGENTS, PLANNED_AGENTS, AgentSpec, TrainRequest, get_agent
from baselines.train import write_csv_atomic, write_text_atomic
from envs.evaluation import EVAL_SEED_BASE, evaluate_policy

RESULT_FILE = "result.json"
ERROR_FILE = "error.txt"
EPISODES_FILE = "episodes.csv"
EPISODE_FIELDS = ("seed", "success", "commands_to_ball", "length", "episode_return", "fell")


@dataclass(frozen=True)
class Preset:
    """A named comparison setting.

    Attributes:
        name: Its ``--preset`` name.
        description: What it is for, and how long it takes on a 2-core machine.
        agents: Agent names, in table order.
        seeds: Seeds of every seeded agent.
        budgets: Env-step budget per learner (default: the agent's ``default_budget``).
        eval_freq: Env steps between periodic held-out evaluations of learners.
        eval_episodes: Held-out episodes per periodic evaluation (the learning curve).
        final_eval_episodes: Held-out episodes of each job's final evaluation.
    """

    name: str
    description: str
    agents: tuple[str, ...]
    seeds: tuple[int, ...]
    budgets: dict[str, int] = field(default_factory=dict)
    eval_freq: int = 2000
    eval_episodes: int = 20
    final_eval_episodes: int = 100

    def budget(self, agent: AgentSpec) -> int:
        """The env-step budget of ``agent`` in this preset (0 for fixed controllers)."""
        if not agent.is_learner:
            return 0
        return int(self.budgets.get(agent.name, agent.default_budget))


FULL_LINEUP = ("random", "handcrafted", "fuzzy_ahc_paper", "fuzzy_ahc_best", "dqn", "ppo")
"""Every registered agent, in table order."""

PRESETS: dict[str, Preset] = {
    "micro": Preset(
        name="micro",
        description="a smoke test of the whole pipeline (about 1 minute): tiny budgets, "
        "a few evaluation episodes; its numbers mean nothing",
        agents=FULL_LINEUP,
        seeds=(0,),
        budgets={"dqn": 256, "ppo": 512, "fuzzy_ahc_paper": 2400, "fuzzy_ahc_best": 2400},
        eval_freq=256,
        eval_episodes=2,
        final_eval_episodes=3,
    ),
    "quick": Preset(
        name="quick",
        description="the README's comparison (5.6 minutes with 2 workers on an idle "
        "2-core machine): 3 seeds, 10k env steps per learner, 10-episode "
        "learning-curve evaluations every 1k steps, 50-episode final evaluation",
        agents=FULL_LINEUP,
        seeds=(0, 1, 2),
        budgets={"dqn": 10_000, "ppo": 10_000, "fuzzy_ahc_paper": 10_000, "fuzzy_ahc_best": 10_000},
        eval_freq=1000,
        eval_episodes=10,
        final_eval_episodes=50,
    ),
    "full": Preset(
        name="full",
        description="the documented comparison (92 minutes of run time, about 46 minutes "
        "with 2 workers on a busy 2-core machine): 5 seeds, 30k env steps per SB3 learner "
        "and 50k per fuzzy learner, 20-episode learning-curve evaluations every 2k steps, "
        "100-episode final evaluation",
        agents=FULL_LINEUP,
        seeds=(0, 1, 2, 3, 4),
        budgets={"dqn": 30_000, "ppo": 30_000, "fuzzy_ahc_paper": 50_000, "fuzzy_ahc_best": 50_000},
        eval_freq=2000,
        eval_episodes=20,
        final_eval_episodes=100,
    ),
}
"""The presets of ``--preset``."""


@dataclass(frozen=True)
class Job:
    """One (agent, seed) run of a comparison.

    Attributes:
        agent: The agent.
        seed: Its seed.
        budget: Env-step budget (0 for fixed controllers).
        eval_freq: Env steps between learning-curve evaluations.
        eval_episodes: Episodes per learning-curve evaluation.
        final_eval_episodes: Episodes of the final evaluation.
        job_dir: The job's folder.
        verbose: Verbosity passed to the trainer.
    """

    agent: AgentSpec
    seed: int
    budget: int
    eval_freq: int
    eval_episodes: int
    final_eval_episodes: int
    job_dir: Path
    verbose: int = 1

    @property
    def key(self) -> dict[str, Any]:
        """The settings a finished result must match to be reused."""
        return {
            "agent": self.agent.name,
            "seed": self.seed,
            "budget": self.budget,
            "eval_freq": self.eval_freq if self.agent.is_learner else None,
            "eval_episodes": self.eval_episodes if self.agent.is_learner else None,
            "final_eval_episodes": self.final_eval_episodes,
            "fingerprint": self.agent.fingerprint() if self.agent.fingerprint else None,
        }

    @property
    def title(self) -> str:
        """Short name for progress lines."""
        return f"{self.agent.name} seed {self.seed}"


def make_jobs(preset: Preset, output_dir: Path, verbose: int = 1) -> list[Job]:
    """The jobs of a preset, in table order (agents as listed, then seeds).

    Raises:
        KeyError: For an agent name that is not registered.
        ValueError: For seeds that could reach the held-out evaluation seeds.
    """
    jobs: list[Job] = []
    for name in preset.agents:
        agent = get_agent(name)
        seeds = preset.seeds if agent.seeded else (0,)
        for seed in seeds:
            if not 0 <= seed < EVAL_SEED_BASE - 1000:
                raise ValueError(f"seed {seed} is not in [0, {EVAL_SEED_BASE - 1000})")
            jobs.append(
                Job(
                    agent=agent,
                    seed=seed,
                    budget=preset.budget(agent),
                    eval_freq=preset.eval_freq,
                    eval_episodes=preset.eval_episodes,
                    final_eval_episodes=preset.final_eval_episodes,
                    job_dir=output_dir / "runs" / f"{envs.ENV_ID}__{agent.name}__{seed}",
                    verbose=verbose,
                )
            )
    return jobs


def load_finished(job: Job) -> dict[str, Any] | None:
    """The stored result of ``job`` if it finished with the same settings, else None."""
    path = job.job_dir / RESULT_FILE
    if not path.is_file():
        return None
    try:
        result = json.loads(path.read_text())
    except json.JSONDecodeError:
        return None
    return result if result.get("key") == job.key else None


def run_job(job: Job) -> dict[str, Any]:
    """Train (if a learner) and evaluate one job; never raises.

    Returns:
        The job's result record: ``status`` ("ok" or "failed"), the key, the final
        evaluation summary, env steps, wall time and the learning-curve path; a failed
        job has ``error`` instead and its traceback in ``error.txt``.
    """
    import torch

    torch.set_num_threads(1)
    start = time.perf_counter()
    base: dict[str, Any] = {"key": job.key, "agent": job.agent.name, "seed": job.seed}
    try:
        if job.job_dir.exists():
            shutil.rmtree(job.job_dir)
        job.job_dir.mkdir(parents=True)
        env_steps, curve = 0, None
        if job.agent.train is not None:
            outcome = job.agent.train(
                TrainRequest(
                    seed=job.seed,
                    budget=job.budget,
                    run_dir=job.job_dir,
                    eval_freq=job.eval_freq,
                    eval_episodes=job.eval_episodes,
                    verbose=job.verbose,
                )
            )
            env_steps, curve = outcome.env_steps, outcome.learning_curve
        policy = job.agent.load_policy(job.job_dir, job.seed)
        evaluation = evaluate_policy(policy, n_episodes=job.final_eval_episodes)
        write_csv_atomic(job.job_dir / EPISODES_FILE, evaluation.to_records(), EPISODE_FIELDS)
        result = {
            **base,
            "status": "ok",
            "evaluation": evaluation.summary(),
            "env_steps": env_steps,
            "wall_time_s": round(time.perf_counter() - start, 3),
            "learning_curve": str(curve.relative_to(job.job_dir)) if curve else None,
        }
        write_text_atomic(job.job_dir / RESULT_FILE, json.dumps(result, indent=2) + "\n")
        return result
    except Exception as error:  # noqa: BLE001  (a failed job must not stop the others)
        job.job_dir.mkdir(parents=True, exist_ok=True)
        write_text_atomic(job.job_dir / ERROR_FILE, traceback.format_exc())
        return {
            **base,
            "status": "failed",
            "error": f"{type(error).__name__}: {error}",
            "wall_time_s": round(time.perf_counter() - start, 3),
        }


def _progress(done: int, total: int, job: Job, result: dict[str, Any], note: str = "") -> None:
    if result["status"] == "ok":
        summary = result["evaluation"]
        text = (
            f"success {summary['success_rate']:.1%}, commands "
            f"{summary['mean_commands_to_ball']:.1f}, return {summary['mean_return']:.2f}, "
            f"{result['env_steps']} env steps, {result['wall_time_s']:.0f} s"
        )
    else:
        text = f"FAILED ({result['error']}); see {job.job_dir / ERROR_FILE}"
    print(f"[{done}/{total}] {job.title}{note}: {text}", flush=True)


def run_comparison(
    preset: Preset,
    output_dir: str | Path,
    workers: int = 1,
    force: bool = False,
    verbose: int = 1,
    command: str | None = None,
) -> list[dict[str, Any]]:
    """Run (or reuse) every job of ``preset`` and write the report.

    Args:
        preset: What to compare.
        output_dir: The results folder.
        workers: Worker processes (1: run in this process).
        force: Rerun finished jobs.
        verbose: 0 quiet, 1 progress lines (and the trainers' evaluation lines).
        command: The command line to record in the report.

    Returns:
        One result record per job, in table order (see :func:`run_job`).
    """
    from baselines.report import write_report

    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    output = Path(output_dir)
    output.mkdir(parents=True, exist_ok=True)
    jobs = make_jobs(preset, output, verbose=verbose)
    results: dict[int, dict[str, Any]] = {}
    pending: list[int] = []
    for index, job in enumerate(jobs):
        finished = None if force else load_finished(job)
        if finished is not None:
            results[index] = finished
            if verbose:
                _progress(len(results), len(jobs), job, finished, note=" (finished before)")
        else:
            pending.append(index)
    # Longest jobs first (learners, larger budgets): better packing on few workers.
    pending.sort(key=lambda i: (-jobs[i].budget, i))
    start = time.perf_counter()
    if workers == 1 or len(pending) <= 1:
        for index in pending:
            results[index] = run_job(jobs[index])
            if verbose:
                _progress(len(results), len(jobs), jobs[index], results[index])
    else:
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
            futures: dict[Future[dict[str, Any]], int] = {
                pool.submit(run_job, jobs[index]): index for index in pending
            }
            for future in as_completed(futures):
                index = futures[future]
                try:
                    results[index] = future.result()
                except Exception as error:  # noqa: BLE001  (e.g. a worker killed by a signal)
                    results[index] = {
                        "key": jobs[index].key,
                        "agent": jobs[index].agent.name,
                        "seed": jobs[index].seed,
                        "status": "failed",
                        "error": f"worker process failed: {type(error).__name__}: {error}",
                        "wall_time_s": float("nan"),
                    }
                if verbose:
                    _progress(len(results), len(jobs), jobs[index], results[index])
    ordered = [results[index] for index in range(len(jobs))]
    write_report(
        output,
        preset,
        jobs,
        ordered,
        command=command,
        elapsed_s=time.perf_counter() - start,
        workers=workers,
    )
    return ordered


def build_parser() -> argparse.ArgumentParser:
    """The command-line parser."""
    parser = argparse.ArgumentParser(
        prog="python -m baselines.compare",
        description="Compare agents x seeds on the held-out protocol of AiboApproachBall-v0.",
        epilog="Presets: "
        + "; ".join(f"{p.name}: {p.description}" for p in PRESETS.values())
        + f". Agents: {', '.join(AGENTS)} (planned: {', '.join(PLANNED_AGENTS)}).",
    )
    parser.add_argument("--preset", choices=sorted(PRESETS), default="quick", help="what to run")
    parser.add_argument(
        "--output-dir", default=None, help="results folder (default: results/PRESET)"
    )
    parser.add_argument(
        "--workers",
        type=int,
        default=os.cpu_count() or 1,
        help="parallel worker processes (default: the CPU count; results do not depend on it)",
    )
    parser.add_argument("--force", action="store_true", help="rerun finished jobs too")
    parser.add_argument(
        "--agents", nargs="+", default=None, help="only these agents of the preset (names)"
    )
    parser.add_argument(
        "--seeds", nargs="+", type=int, default=None, help="override the preset's seeds"
    )
    parser.add_argument("--quiet", action="store_true", help="no progress lines")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Command-line entry point; returns 0 if every job succeeded, 1 otherwise."""
    parser = build_parser()
    args = parser.parse_args(argv)
    preset = PRESETS[args.preset]
    if args.workers < 1:
        parser.error(f"--workers must be >= 1, got {args.workers}")
    output_dir = Path(args.output_dir or Path("results") / preset.name)
    overrides: dict[str, Any] = {}
    if args.agents is not None:
        for name in args.agents:
            try:
                get_agent(name)
            except KeyError as error:
                parser.error(str(error).strip("'\""))
        overrides["agents"] = tuple(args.agents)
    if args.seeds is not None:
        bad = [seed for seed in args.seeds if not 0 <= seed < EVAL_SEED_BASE - 1000]
        if bad:
            parser.error(f"seeds must be in [0, {EVAL_SEED_BASE - 1000}), got {bad}")
        overrides["seeds"] = tuple(dict.fromkeys(args.seeds))
    if overrides:
        preset = Preset(**{**asdict(preset), **overrides})
    command = "python -m baselines.compare " + " ".join(argv if argv is not None else sys.argv[1:])
    results = run_comparison(
        preset,
        output_dir,
        workers=args.workers,
        force=args.force,
        verbose=0 if args.quiet else 1,
        command=command,
    )
    failed = [r for r in results if r["status"] != "ok"]
    if failed:
        print(
            f"{len(failed)} of {len(results)} jobs failed: "
            + ", ".join(f"{r['agent']} seed {r['seed']}" for r in failed),
            file=sys.stderr,
        )
    print(f"results: {output_dir / 'summary.md'}")
    return 1 if failed else 0


if __name__ == "__main__":
    os.environ.setdefault("MPLBACKEND", "Agg")
    sys.exit(main())
