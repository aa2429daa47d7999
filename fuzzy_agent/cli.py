r"""Command line of the AHC learner: ``python -m fuzzy_agent train|evaluate``.

Examples::

    python -m fuzzy_agent train --generations 40 --population 10 --seed 0 \
        --budget 50000 --fitness return --run-dir runs/ahc_return_0
    python -m fuzzy_agent train --run-dir runs/ahc_return_0 --generations 60 --resume
    python -m fuzzy_agent evaluate runs/ahc_return_0/actor.json --episodes 100
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from fuzzy_agent.learner import (
    FITNESS_KINDS,
    INIT_KINDS,
    CheckpointError,
    LearnerConfig,
    train,
)
from fuzzy_agent.td import TD_FORMS

_DEFAULTS = LearnerConfig()


def _budget(text: str) -> int | None:
    if text.lower() in ("none", "0", "inf"):
        return None
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"budget must be an integer or 'none', got {text!r}"
        ) from None


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``python -m fuzzy_agent``."""
    parser = argparse.ArgumentParser(
        prog="python -m fuzzy_agent",
        description="Fuzzy actor-critic (AHC) + genetic algorithm of Gu & Hu (2002).",
    )
    commands = parser.add_subparsers(dest="command", required=True)
    t = commands.add_parser("train", help="train a fuzzy controller; writes a run directory")
    d = _DEFAULTS
    t.add_argument("--generations", type=int, default=d.generations, help="max generations")
    t.add_argument("--population", type=int, default=d.population, help="individuals (>= 2)")
    t.add_argument("--seed", type=int, default=d.seed, help="run seed (>= 0)")
    t.add_argument(
        "--budget", type=_budget, default=d.budget_steps, help="env-step budget ('none': no budget)"
    )
    t.add_argument("--patience", type=int, default=None, help="stop after N gens w/o new best")
    t.add_argument("--fitness", choices=FITNESS_KINDS, default=d.fitness)
    t.add_argument("--td-form", choices=TD_FORMS, default=d.td_form)
    t.add_argument(
        "--init", default=d.init, help=f"one of {INIT_KINDS} or an actor JSON path to seed from"
    )
    t.add_argument("--trials", type=int, default=d.trials, help="trials per individual")
    t.add_argument(
        "--individual-trials",
        action="store_true",
        help="give each individual its own trial seeds (default: shared within a generation)",
    )
    t.add_argument("--beta", type=float, default=d.beta, help="critic learning rate")
    t.add_argument("--gamma", type=float, default=d.gamma, help="critic discount")
    t.add_argument("--lam", type=float, default=d.lam, help="trace decay lambda (0: TD(0))")
    t.add_argument("--p-c", type=float, default=d.p_c, help="crossover probability")
    t.add_argument("--p-m", type=float, default=d.p_m, help="mutation probability per gene")
    t.add_argument("--sigma", type=float, default=d.sigma_fraction, help="mutation std / range")
    t.add_argument("--elite", type=int, default=d.elite, help="elitism: individuals kept")
    t.add_argument(
        "--min-evaluations", type=int, default=d.min_evaluations, help="for the best controller"
    )
    t.add_argument("--eval-every", type=int, default=5, help="held-out eval period (0: never)")
    t.add_argument("--eval-episodes", type=int, default=d.eval_episodes)
    t.add_argument("--workers", type=int, default=d.workers, help="processes (result unchanged)")
    t.add_argument(
        "--run-dir", type=Path, default=None, help="default: runs/ahc__<fitness>__<seed>"
    )
    t.add_argument("--resume", action="store_true", help="continue the run in --run-dir")
    t.add_argument("--no-progress", action="store_true", help="no tqdm progress bar")

    e = commands.add_parser("evaluate", help="evaluate a controller on the held-out protocol")
    e.add_argument("controller", type=Path, help="actor JSON file (e.g. RUN_DIR/actor.json)")
    e.add_argument("--episodes", type=int, default=100)
    e.add_argument("--json", action="store_true", help="print the summary as JSON")
    return parser


def _train(args: argparse.Namespace) -> int:
    config = LearnerConfig(
        generations=args.generations,
        population=args.population,
        seed=args.seed,
        budget_steps=args.budget,
        patience=args.patience,
        fitness=args.fitness,
        td_form=args.td_form,
        init=args.init,
        trials=args.trials,
        shared_trials=not args.individual_trials,
        beta=args.beta,
        gamma=args.gamma,
        lam=args.lam,
        p_c=args.p_c,
        p_m=args.p_m,
        sigma_fraction=args.sigma,
        elite=args.elite,
        min_evaluations=args.min_evaluations,
        eval_every=args.eval_every,
        eval_episodes=args.eval_episodes,
        workers=args.workers,
    )
    run_dir = (
        args.run_dir or Path("runs") / f"ahc__{config.fitness}__{config.td_form}__{config.seed}"
    )
    result = train(config, run_dir, resume=args.resume, progress=not args.no_progress)
    print(
        f"{result.stop_reason}: {result.generations} generations, {result.env_steps} env steps, "
        f"{result.wall_time:.1f} s; best fitness {result.best_fitness:.4g}; "
        f"best controller {result.best_actor_path}"
    )
    return 0


def _evaluate(args: argparse.Namespace) -> int:
    from envs.evaluation import evaluate_policy
    from fuzzy_agent.learner import load_policy

    if args.episodes < 1:
        raise ValueError(f"--episodes must be >= 1, got {args.episodes}")
    summary = evaluate_policy(load_policy(args.controller), n_episodes=args.episodes).summary()
    if args.json:
        print(json.dumps(summary))
    else:
        print(
            f"{args.controller}: success rate {summary['success_rate']:.1%} over "
            f"{int(summary['episodes'])} held-out episodes; commands to ball "
            f"{summary['mean_commands_to_ball']:.2f} +- {summary['std_commands_to_ball']:.2f}; "
            f"mean return {summary['mean_return']:.3f}; falls {int(summary['falls'])}"
        )
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; bad values exit with status 2 and a one-line message.

    Args:
        argv: Arguments (default: ``sys.argv[1:]``).

    Returns:
        The exit status.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return _train(args) if args.command == "train" else _evaluate(args)
    except (ValueError, CheckpointError, FileNotFoundError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
