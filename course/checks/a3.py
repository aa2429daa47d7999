"""Assignment 3: tune the controller's membership functions with a genetic algorithm.

Submission: ``submission.py`` with ``tune(template, fitness, *, generations, population,
rng) -> FuzzyActor`` (the student's GA), and ``actor.json`` (``fuzzy_agent.io.save``), the
controller it tuned: the handcrafted controller's rules and command singletons with new
membership functions. On the grader's seeds it must reach the ball at least as often as
the handcrafted controller and in fewer commands.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from course.checks import actor_from, board, describe, evaluate, json_file
from course.evaluation import evaluate_locked
from course.grading import Assignment, Check, CheckFailed, Context
from fuzzy_agent import FuzzyActor, as_policy, handcrafted_actor, save
from fuzzy_agent.genetic import random_individual
from fuzzy_agent.io import to_dict

TUNE_GENERATIONS = 10
"""Generations of the GA check."""
TUNE_POPULATION = 10
"""Population of the GA check."""
TUNE_SEED = 3
"""Seed of the GA check's target and generator."""
TRAINING_SEED_START = 100
"""First reset seed of the tuning episodes (far below the evaluation seeds)."""
TUNE_IMPROVEMENT = 0.1
"""Share of the template's distance to the target that the GA must remove."""


def _same_structure(actor: FuzzyActor, template: FuzzyActor, what: str) -> None:
    if actor.rules != template.rules or actor.output != template.output:
        raise CheckFailed(
            f"{what} must keep the handcrafted controller's rules and command singletons "
            "(tune only the membership functions)"
        )
    names = [(v.name, v.set_names, v.minimum, v.maximum) for v in actor.inputs]
    if names != [(v.name, v.set_names, v.minimum, v.maximum) for v in template.inputs]:
        raise CheckFailed(f"{what} must keep the handcrafted inputs' names, sets and ranges")


def check_tune(context: Context) -> str:
    """``tune`` moves the membership functions toward a hidden target partition.

    The submission's GA runs in its process on the test fitness; the grader rebuilds the
    actor it returns and measures the distance itself.
    """
    template = handcrafted_actor()
    low, high = template.parameter_bounds
    target = random_individual(template, np.random.default_rng(TUNE_SEED))

    def fitness(actor: FuzzyActor) -> float:
        return -float(np.mean(np.abs(actor.parameters - target) / (high - low)))

    answer = context.call(
        "tune", template=to_dict(template), target=target.tolist(),
        generations=TUNE_GENERATIONS, population=TUNE_POPULATION, seed=TUNE_SEED,
    )  # fmt: skip
    actor = actor_from(answer, "tune(...)")
    _same_structure(actor, template, "tune(...)'s actor")
    before, after = -fitness(template), -fitness(actor)
    verdict = (
        f"on a test fitness (minus the distance to a hidden partition), {TUNE_GENERATIONS} "
        f"generations of {TUNE_POPULATION} took the distance from {before:.3f} to {after:.3f}"
    )
    if after <= before * (1 - TUNE_IMPROVEMENT):
        return verdict
    raise CheckFailed(f"{verdict}; expected at most {before * (1 - TUNE_IMPROVEMENT):.3f}")


def _submitted_actor(context: Context) -> FuzzyActor:
    actor = actor_from(json_file(context, "actor.json"), "actor.json")
    _same_structure(actor, handcrafted_actor(), "actor.json")
    return actor


def check_actor_file(context: Context) -> str:
    """``actor.json`` is the handcrafted structure with its own membership functions."""
    actor = _submitted_actor(context)
    if actor == handcrafted_actor():
        raise CheckFailed("actor.json is the untuned handcrafted controller")
    return "the handcrafted rules and commands with tuned membership functions"


def check_beats_handcrafted(context: Context) -> tuple[str, dict[str, float]]:
    """At least the handcrafted success rate, and fewer commands to the ball, on the same seeds.

    The handcrafted controller's evaluation is the bar, not an entry: it gets no results
    file.
    """
    actor = _submitted_actor(context)
    tuned = evaluate(context, as_policy(actor), "policy")
    baseline = evaluate_locked(as_policy(handcrafted_actor()), context.seeds, verbose=False)
    verdict = f"tuned: {describe(tuned)}\nhandcrafted: {describe(baseline)}"
    if tuned.success_rate < baseline.success_rate:
        raise CheckFailed(f"{verdict}\nthe tuned controller reaches the ball less often")
    if not tuned.mean_commands_to_ball < baseline.mean_commands_to_ball:
        raise CheckFailed(f"{verdict}\nthe tuned controller is not faster")
    return verdict, board(tuned)


ASSIGNMENT = Assignment(
    id="a3",
    title="Tune the controller with a genetic algorithm",
    checks=(
        Check("tune() improves a fitness", 2, 120, check_tune),
        Check(
            "actor.json keeps the rules, tunes the membership functions", 1, 30, check_actor_file
        ),
        Check(
            "beats the handcrafted controller on the grader's seeds", 7, 30, check_beats_handcrafted
        ),
    ),
    default_episodes=50,
    standard_env_kwargs={"policy": {}},
)


def tune_main(
    submission_file: str,
    tune: Callable[..., FuzzyActor],
    speed_fitness: Callable[[list[int]], Callable[[FuzzyActor], float]],
    argv: Sequence[str] | None = None,
) -> int:
    """The command line of a submission: ``--tune`` writes ``actor.json``, else grade it.

    Args:
        submission_file: The submission's ``__file__``; ``actor.json`` goes beside it.
        tune: The submission's GA.
        speed_fitness: Makes the fitness from the training seeds.
        argv: Arguments (default ``sys.argv[1:]``); unknown ones go to the grader.

    Returns:
        The exit code.
    """
    from course.grade import main as grade

    folder = Path(submission_file).resolve().parent
    parser = argparse.ArgumentParser(description="Assignment 3: tune, or grade this folder.")
    parser.add_argument("--tune", action="store_true", help="run the GA and write actor.json")
    parser.add_argument("--generations", type=int, default=8)
    parser.add_argument("--population", type=int, default=8)
    parser.add_argument("--episodes", type=int, default=24, help="training episodes per fitness")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--output", type=Path, default=folder / "actor.json")
    args, rest = parser.parse_known_args(argv)
    if not args.tune:
        return grade(["a3", str(folder), *rest])
    seeds = list(range(TRAINING_SEED_START, TRAINING_SEED_START + args.episodes))
    actor = tune(
        handcrafted_actor(), speed_fitness(seeds), generations=args.generations,
        population=args.population, rng=np.random.default_rng(args.seed),
    )  # fmt: skip
    print("wrote", save(actor, args.output))
    return 0
