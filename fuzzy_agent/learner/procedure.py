"""The AHC procedure: set up a run, then one generation at a time until a stop rule fires.

Read top to bottom: :func:`initial_population` and :func:`make_optimizer` set a run up,
:func:`train` is the loop, :func:`run_generation` its body, :func:`stop_reason` the stop
rules and :func:`finish` writes the run directory.
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from envs.files import write_csv_atomic, write_text_atomic
from fuzzy_agent import io as fio
from fuzzy_agent.actor import FuzzyActor
from fuzzy_agent.critic import FuzzyCritic
from fuzzy_agent.genetic import gaussian_mutation, mutation_sigmas, random_individual, repair
from fuzzy_agent.handcrafted import handcrafted_actor, handcrafted_critic
from fuzzy_agent.learner.checkpoint import (
    CheckpointError,
    TrainingState,
    load_checkpoint,
    save_checkpoint,
)
from fuzzy_agent.learner.config import LearnerConfig
from fuzzy_agent.learner.trials import (
    SPAWN_INIT,
    TrialPool,
    TrialSetup,
    TrialTask,
    optimizer_seed,
    run_generator,
    trial_seeds,
)
from fuzzy_agent.optimizers import CMAESOptimizer, GeneticOptimizer, Optimizer
from fuzzy_agent.policy import as_policy
from fuzzy_agent.terms import FloatArray

LOG_FIELDS: tuple[str, ...] = (
    "generation",
    "best_fitness",
    "mean_fitness",
    "best_so_far_fitness",
    "best_so_far_evaluations",
    "success_rate",
    "mean_commands_to_ball",
    "env_steps",
    "wall_time",
    "eval_success_rate",
    "eval_mean_commands_to_ball",
)
"""Columns of ``log.csv``: per generation, the fitness of its best and mean individual,
the mean fitness of the best-so-far controller and its number of evaluations (see
:mod:`~fuzzy_agent.learner.archive`), success rate and mean commands-to-ball of all its
trials, cumulative env steps and wall time (s), and (every ``eval_every`` generations,
else empty) the best-so-far actor on the held-out evaluation."""

Callback = Callable[[dict[str, Any], FuzzyActor], None]
"""Called after each generation with its log row and the best controller so far."""


# --- setting a run up --------------------------------------------------------------------------


def initial_population(config: LearnerConfig, template: FuzzyActor | None = None) -> FloatArray:
    """Generation 0 as a ``(population, genes)`` array (see ``LearnerConfig.init``).

    Args:
        config: The run's config.
        template: The encoding actor (default: the handcrafted one).

    Returns:
        Valid gene vectors, one row per individual.

    Raises:
        ValueError: If an init actor has other rules, output or set counts than the template.
    """
    template = template or handcrafted_actor()
    rng = run_generator(config.seed, SPAWN_INIT)
    if config.init == "random":
        return np.stack([random_individual(template, rng) for _ in range(config.population)])
    start = template if config.init == "handcrafted" else fio.load_actor(config.init)
    counts = [v.n_sets for v in start.inputs]
    if (
        counts != [v.n_sets for v in template.inputs]
        or start.rules != template.rules
        or start.output != template.output
    ):
        raise ValueError(
            f"init actor {config.init!r} must have the template's rules, output and set "
            f"counts {[v.n_sets for v in template.inputs]} (only memberships are learned)"
        )
    genes = repair(template, start.parameters)
    sigma = mutation_sigmas(template, config.sigma_fraction)
    rows = [genes] + [
        repair(template, gaussian_mutation(genes, sigma, config.p_m, rng))
        for _ in range(config.population - 1)
    ]
    return np.stack(rows)


def make_optimizer(config: LearnerConfig, template: FuzzyActor) -> Optimizer:
    """The optimiser ``config.optimizer`` at generation 0.

    The GA starts from :func:`initial_population`. CMA-ES starts its distribution at the
    init actor (``init`` "handcrafted" or a file), or at the centroid of the random
    generation 0 (``init="random"``), repaired, with step size ``cmaes_sigma0``.
    """
    initial = initial_population(config, template)
    seed = optimizer_seed(config)
    if config.optimizer == "cmaes":
        mean = initial.mean(axis=0) if config.init == "random" else initial[0]
        return CMAESOptimizer(
            template,
            seed,
            mean=mean,
            population=config.population,
            sigma0=config.cmaes_sigma0,
        )
    return GeneticOptimizer(
        template,
        seed,
        initial=initial,
        p_c=config.p_c,
        p_m=config.p_m,
        sigma_fraction=config.sigma_fraction,
        elite=config.elite,
    )


# --- the procedure ---------------------------------------------------------------------------


@dataclass(frozen=True)
class TrainResult:
    """Outcome of :func:`train`.

    Attributes:
        best_actor: The best controller found (see :mod:`~fuzzy_agent.learner.archive`).
        best_actor_path: Where it was saved (``run_dir/actor.json``).
        best_fitness: Its mean fitness over its evaluations.
        critic: The final critic.
        env_steps: Env steps (commands) used for training.
        wall_time: Training wall time in seconds (summed over resumed sessions).
        generations: Generations completed.
        stop_reason: ``"generations"``, ``"budget"`` or ``"patience"``.
        rows: The log rows (as in ``log.csv``).
        run_dir: The run directory.
    """

    best_actor: FuzzyActor
    best_actor_path: Path
    best_fitness: float
    critic: FuzzyCritic
    env_steps: int
    wall_time: float
    generations: int
    stop_reason: str
    rows: tuple[dict[str, Any], ...]
    run_dir: Path


def train(
    config: LearnerConfig,
    run_dir: str | os.PathLike[str],
    *,
    resume: bool = False,
    progress: bool = False,
    callback: Callback | None = None,
    template: FuzzyActor | None = None,
    critic: FuzzyCritic | None = None,
) -> TrainResult:
    """Run the AHC procedure (:mod:`fuzzy_agent.learner`) and write the run directory.

    Args:
        config: The run's settings.
        run_dir: Output directory (created). Without ``resume`` it must not already hold a
            checkpoint.
        resume: Continue from ``run_dir/checkpoint.json``; the result equals that of an
            uninterrupted run with the same config. ``generations``, ``budget_steps``,
            ``patience`` and ``workers`` may differ from the checkpoint's.
        progress: Show a tqdm progress bar over generations.
        callback: Called after each generation with its log row and the best controller
            so far (e.g. to evaluate it for a learning curve against env steps).
        template: The encoding actor: its rule table, output singletons and set counts
            stay fixed, its membership functions are what is learned (default: the
            handcrafted actor).
        critic: The initial critic; its input partition stays fixed (default:
            :func:`~fuzzy_agent.handcrafted.handcrafted_critic` of the template, which
            needs 3 x 3 sets).

    Returns:
        The best controller and the run's figures.

    Raises:
        CheckpointError: On resume without a checkpoint, a corrupted checkpoint or one of a
            different run; or without resume when the directory holds a run.
    """
    template = template or handcrafted_actor()
    critic = critic or handcrafted_critic(template)
    directory = Path(run_dir)
    checkpoint_path = directory / "checkpoint.json"
    if resume:
        state = load_checkpoint(checkpoint_path, config, template, critic)
        state.stop_reason = None
    else:
        if checkpoint_path.exists():
            raise CheckpointError(
                f"{directory} already holds a run (checkpoint.json); pass resume=True "
                "(--resume) to continue it or choose another run directory"
            )
        state = TrainingState(0, make_optimizer(config, template), critic.consequents.copy())
    directory.mkdir(parents=True, exist_ok=True)
    write_text_atomic(directory / "config.json", json.dumps(config.to_dict(), indent=2) + "\n")
    setup = TrialSetup(
        template, critic.inputs, config.beta, config.gamma, config.lam, config.td_form
    )
    bar = _progress_bar(config, state) if progress else None
    try:
        with TrialPool(setup, config.workers) as pool:
            while (reason := stop_reason(config, state)) is None:
                row = run_generation(state, config, pool, template)
                save_checkpoint(checkpoint_path, state, config, template, critic)
                _write_log(directory / "log.csv", state.rows)
                if callback:
                    callback(row, _best_actor(state, template))
                if bar is not None:
                    bar.update(1)
                    bar.set_postfix(best=f"{state.best_fitness:.4g}", steps=state.env_steps)
    finally:
        if bar is not None:
            bar.close()
    state.stop_reason = reason
    save_checkpoint(checkpoint_path, state, config, template, critic)
    return finish(config, directory, state, template, critic)


def run_generation(
    state: TrainingState, config: LearnerConfig, pool: TrialPool, template: FuzzyActor
) -> dict[str, Any]:
    """Evaluate the optimiser's generation, update the critic, archive and optimiser.

    Every individual starts from the same critic snapshot and learns its own copy;
    afterwards the snapshot moves by the mean of their consequent changes, in
    individual order, so the result does not depend on ``workers``.

    Returns:
        The generation's log row (also appended to ``state.rows``).
    """
    started = time.perf_counter()
    generation = state.generation
    population = state.optimizer.ask()
    snapshot = tuple(state.consequents.tolist())
    tasks = [
        TrialTask(tuple(genes.tolist()), snapshot, trial_seeds(config, generation, index))
        for index, genes in enumerate(population)
    ]
    results = pool.map(tasks)
    fitness = np.array([r.fitness(config.fitness) for r in results])
    deltas = np.array([r.critic_delta for r in results])
    state.consequents = state.consequents + deltas.mean(axis=0)
    best_index = int(np.argmax(fitness))
    if fitness[best_index] > state.record_fitness:
        state.record_fitness = float(fitness[best_index])
        state.stale = 0
    else:
        state.stale += 1
    champion = state.archive.record(population, fitness, config.min_evaluations)
    state.best_genes = champion.genes
    state.best_fitness = champion.mean_fitness
    state.best_evaluations = champion.evaluations
    if generation == 0:
        state.initial_best_genes = population[best_index].copy()
    state.env_steps += sum(r.steps for r in results)
    to_ball = [c for r in results for c in r.commands_to_ball]
    row: dict[str, Any] = {
        "generation": generation,
        "best_fitness": float(fitness[best_index]),
        "mean_fitness": float(fitness.mean()),
        "best_so_far_fitness": state.best_fitness,
        "best_so_far_evaluations": state.best_evaluations,
        "success_rate": sum(r.successes for r in results) / (config.population * config.trials),
        "mean_commands_to_ball": float(np.mean(to_ball)) if to_ball else None,
        "env_steps": state.env_steps,
        "eval_success_rate": None,
        "eval_mean_commands_to_ball": None,
    }
    state.optimizer.tell(fitness)
    state.generation = generation + 1
    last = stop_reason(config, state) is not None
    if config.eval_every and (state.generation % config.eval_every == 0 or last):
        rate, commands = _held_out(_best_actor(state, template), config.eval_episodes)
        row["eval_success_rate"] = rate
        row["eval_mean_commands_to_ball"] = None if math.isnan(commands) else commands
    state.wall_time += time.perf_counter() - started
    row["wall_time"] = state.wall_time
    state.rows.append(row)
    return row


def stop_reason(config: LearnerConfig, state: TrainingState) -> str | None:
    """Why the run stops before the next generation, or None to continue.

    ``"generations"`` when they are all done; ``"budget"`` when the next generation's
    worst case could exceed ``budget_steps`` (so the budget is never exceeded);
    ``"patience"`` after ``patience`` generations without a new record generation-best.
    """
    if state.generation >= config.generations:
        return "generations"
    if config.budget_steps is not None and (
        state.env_steps + config.generation_worst_case > config.budget_steps
    ):
        return "budget"
    if config.patience is not None and state.stale >= config.patience:
        return "patience"
    return None


def finish(
    config: LearnerConfig,
    directory: Path,
    state: TrainingState,
    template: FuzzyActor,
    critic: FuzzyCritic,
) -> TrainResult:
    """Write the run directory's controllers, log, result and plots; return the result."""
    if state.best_genes is None or state.initial_best_genes is None:
        raise CheckpointError(f"{directory}: the run has not completed a generation")
    best = template.with_parameters(state.best_genes)
    initial = template.with_parameters(state.initial_best_genes)
    final_critic = FuzzyCritic(critic.inputs, state.consequents)
    actor_path = fio.save(best, directory / "actor.json")
    fio.save(initial, directory / "initial_actor.json")
    fio.save(final_critic, directory / "critic.json")
    _write_log(directory / "log.csv", state.rows)
    result = TrainResult(
        best_actor=best,
        best_actor_path=actor_path,
        best_fitness=state.best_fitness,
        critic=final_critic,
        env_steps=state.env_steps,
        wall_time=state.wall_time,
        generations=state.generation,
        stop_reason=state.stop_reason or "generations",
        rows=tuple(state.rows),
        run_dir=directory,
    )
    summary = {
        "best_fitness": result.best_fitness,
        "env_steps": result.env_steps,
        "wall_time": result.wall_time,
        "generations": result.generations,
        "stop_reason": result.stop_reason,
        "best_actor": "actor.json",
    }
    write_text_atomic(directory / "result.json", json.dumps(summary, indent=2) + "\n")
    try:
        from fuzzy_agent.plots import plot_membership_comparison, plot_run

        plot_run(
            state.rows,
            directory / "learning_curves.png",
            title=f"fitness={config.fitness}, optimizer={config.optimizer}",
        )
        plot_membership_comparison(
            initial,
            best,
            directory / "membership_comparison.png",
            labels=("generation 0 best", "learned"),
        )
    except ImportError:  # matplotlib missing: the run itself is complete
        pass
    return result


# --- helpers -------------------------------------------------------------------------------------


def _best_actor(state: TrainingState, template: FuzzyActor) -> FuzzyActor:
    if state.best_genes is None:
        raise RuntimeError("no best controller before the first generation")
    return template.with_parameters(state.best_genes)


def _held_out(actor: FuzzyActor, episodes: int) -> tuple[float, float]:
    from envs.evaluation import evaluate_policy

    result = evaluate_policy(as_policy(actor), n_episodes=episodes)
    return result.success_rate, result.mean_commands_to_ball


def _format_value(value: Any) -> str:
    return "" if value is None else repr(value) if isinstance(value, float) else str(value)


def _write_log(path: Path, rows: Sequence[dict[str, Any]]) -> None:
    formatted = [{k: _format_value(row.get(k)) for k in LOG_FIELDS} for row in rows]
    write_csv_atomic(path, formatted, LOG_FIELDS)


def _progress_bar(config: LearnerConfig, state: TrainingState) -> Any:
    from tqdm import tqdm

    return tqdm(
        total=config.generations, initial=min(state.generation, config.generations), unit="gen"
    )
