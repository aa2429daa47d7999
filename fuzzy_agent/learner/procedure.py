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
from contextlib import nullcontext
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from aibo_common import spec
from aibo_common.files import write_csv_atomic, write_text_atomic
from aibo_common.locks import DirectoryLock
from aibo_common.progress import ProgressBar, StepKind, report_steps, reporting_to
from aibo_common.provenance import provenance
from aibo_common.reading import read_json_object, verify_checksum, with_checksum
from fuzzy_agent import io as fio
from fuzzy_agent.actor import FuzzyActor
from fuzzy_agent.critic import FuzzyCritic
from fuzzy_agent.encodings import Encoding, FreeEncoding, PaperEncoding
from fuzzy_agent.genetic import gaussian_mutation, repair
from fuzzy_agent.handcrafted import (
    handcrafted_actor,
    handcrafted_critic,
    remembering_actor,
    remembering_critic,
)
from fuzzy_agent.learner.archive import final_candidates, pick_final
from fuzzy_agent.learner.checkpoint import (
    LOG_FIELDS,
    CheckpointError,
    TrainingState,
    load_checkpoint,
    save_checkpoint,
)
from fuzzy_agent.learner.config import BALL_SIZE_INPUT, MAX_TRIAL_COMMANDS, LearnerConfig
from fuzzy_agent.learner.trials import (
    SPAWN_INIT,
    IndividualResult,
    TrialPool,
    TrialSetup,
    TrialTask,
    optimizer_seed,
    run_generator,
    trial_seeds,
    validation_seeds,
)
from fuzzy_agent.optimizers import OPTIMIZERS, Optimizer
from fuzzy_agent.policy import as_policy, check_env_actor, check_observation_inputs
from fuzzy_agent.terms import FloatArray

Callback = Callable[[dict[str, Any], FuzzyActor], None]
"""Called after each generation with its log row and the best controller so far."""


# --- setting a run up --------------------------------------------------------------------------


def template_actor(config: LearnerConfig) -> FuzzyActor:
    """The run's default template: the handcrafted actor of ``config.controller``."""
    return remembering_actor() if config.controller == "remembering" else handcrafted_actor()


def template_critic(config: LearnerConfig, template: FuzzyActor) -> FuzzyCritic:
    """The run's default initial critic: the handcrafted critic of ``config.controller``."""
    if config.controller == "remembering":
        return remembering_critic(template)
    return handcrafted_critic(template)


def make_encoding(config: LearnerConfig, template: FuzzyActor) -> Encoding:
    """The gene encoding ``config.encoding`` of the template (:mod:`fuzzy_agent.encodings`).

    With ``log_ball_size`` the ball-size input (:data:`BALL_SIZE_INPUT`) is on a log axis.
    """
    if config.encoding == "free":
        flags = [config.log_ball_size and k == BALL_SIZE_INPUT for k in range(len(template.inputs))]
        return FreeEncoding(template, flags)
    return PaperEncoding(template)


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
    template = template or template_actor(config)
    encoding = make_encoding(config, template)
    rng = run_generator(config.seed, SPAWN_INIT)
    if config.init == "random":
        return np.stack([encoding.decode(encoding.random(rng)) for _ in range(config.population)])
    start = template if config.init == "handcrafted" else fio.load_actor(config.init)
    check_env_actor(start, what=f"init actor {config.init!r}")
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
    genes = encoding.encode(repair(template, start.parameters))
    sigma = encoding.sigmas(config.sigma_fraction)
    rows = [genes] + [
        encoding.repair(gaussian_mutation(genes, sigma, config.p_m, rng))
        for _ in range(config.population - 1)
    ]
    return np.stack([encoding.decode(row) for row in rows])


def make_optimizer(config: LearnerConfig, template: FuzzyActor) -> Optimizer:
    """The optimiser ``config.optimizer`` at generation 0 (its ``from_config``).

    Each starts from :func:`initial_population`: the GA breeds it, CMA-ES centres its
    distribution on it (:data:`fuzzy_agent.optimizers.OPTIMIZERS`).
    """
    initial = initial_population(config, template)
    encoding = make_encoding(config, template)
    return OPTIMIZERS[config.optimizer].from_config(
        config, template, optimizer_seed(config), initial, encoding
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
        validation: The final validation (``final_candidates > 0``), else None.
        env_id: The env the trials and the validation ran on (``LearnerConfig.env_id``).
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
    validation: Validation | None = None
    env_id: str = spec.ENV_ID

    @property
    def env_steps_with_validation(self) -> int:
        """Every step the run took on ``env_id``: training plus the final validation.

        Held-out evaluations (``eval_every``, on ``AiboApproachBall-v0``) are not counted.
        """
        return self.env_steps + (self.validation.env_steps if self.validation else 0)


@dataclass(frozen=True)
class Validation:
    """The final validation of the top archived individuals (``final_candidates > 0``).

    Attributes:
        seeds: The validation env seeds (training seeds no trial of the run used).
        candidates: The candidates' genes, the archive's champion first.
        fitness: Each candidate's fitness (the run's kind) over all validation episodes.
        mean_commands: Each candidate's mean commands to the ball, a failure counted as 200.
        success_rate: Each candidate's validation success rate.
        chosen: Index of the chosen candidate (:func:`~fuzzy_agent.learner.archive.pick_final`).
        env_steps: Env steps the validation used (not part of ``TrainResult.env_steps``).
    """

    seeds: tuple[int, ...]
    candidates: tuple[FloatArray, ...]
    fitness: tuple[float, ...]
    mean_commands: tuple[float, ...]
    success_rate: tuple[float, ...]
    chosen: int
    env_steps: int

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (no genes)."""
        return {
            "seeds": list(self.seeds),
            "fitness": list(self.fitness),
            "mean_commands": list(self.mean_commands),
            "success_rate": list(self.success_rate),
            "chosen": self.chosen,
            "env_steps": self.env_steps,
        }


def train(
    config: LearnerConfig,
    run_dir: str | os.PathLike[str],
    *,
    resume: bool = False,
    progress: bool = False,
    callback: Callback | None = None,
    template: FuzzyActor | None = None,
    critic: FuzzyCritic | None = None,
    pool_factory: Callable[[TrialSetup], TrialPool] | None = None,
) -> TrainResult:
    """Run the AHC procedure (:mod:`fuzzy_agent.learner`) and write the run directory.

    Args:
        config: The run's settings.
        run_dir: Output directory (created). Without ``resume`` it must not already hold a
            checkpoint.
        resume: Continue from ``run_dir/checkpoint.json``; the result equals that of an
            uninterrupted run with the same config. ``generations``, ``budget_steps``,
            ``patience`` and ``workers`` may differ from the checkpoint's.
        progress: Show a progress bar of the env steps of the budget, the final
            validation included (:class:`aibo_common.progress.ProgressBar`: a terminal
            bar, or a line every 30 s in a log).
        callback: Called after each generation with its log row and the best controller
            so far (e.g. to evaluate it for a learning curve against env steps).
        template: The encoding actor: its rule table, output singletons and set counts
            stay fixed, its membership functions are what is learned (default: the
            handcrafted actor).
        critic: The initial critic; its input partition stays fixed (default:
            :func:`~fuzzy_agent.handcrafted.handcrafted_critic` of the template, which
            needs 3 x 3 sets).
        pool_factory: Makes the pool that evaluates the individuals from the run's
            :class:`~fuzzy_agent.learner.trials.TrialSetup` (default:
            ``TrialPool(setup, config.workers)``; e.g.
            :class:`~fuzzy_agent.learner.ray_pool.RayTrialPool` for Ray). Results do not
            depend on it.

    Returns:
        The best controller and the run's figures.

    Raises:
        ValueError: If the template does not read the env's observation or send its
            commands (:func:`~fuzzy_agent.policy.check_env_actor`), or the critic does not
            read the observation.
        CheckpointError: On resume without a checkpoint, a corrupted checkpoint or one of a
            different run; or without resume when the directory holds a run.
        aibo_common.locks.DirectoryLockedError: If another live process is training in
            ``run_dir`` (the directory is locked for the whole run).
    """
    template = template or template_actor(config)
    critic = critic or template_critic(config, template)
    check_env_actor(template, what="template actor")
    check_observation_inputs(critic, what="initial critic")
    directory = Path(run_dir)
    # Owned before anything is read or written: two runs never mix their files.
    with DirectoryLock(directory, "run directory"):
        return _train(config, directory, resume, progress, callback, template, critic, pool_factory)


def _train(
    config: LearnerConfig,
    directory: Path,
    resume: bool,
    progress: bool,
    callback: Callback | None,
    template: FuzzyActor,
    critic: FuzzyCritic,
    pool_factory: Callable[[TrialSetup], TrialPool] | None,
) -> TrainResult:
    checkpoint_path = directory / "checkpoint.json"
    if resume:
        state = load_checkpoint(checkpoint_path, config, template, critic,
                                initial_optimizer=make_optimizer(config, template))  # fmt: skip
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
        template,
        critic.inputs,
        config.beta,
        config.gamma,
        config.lam,
        config.td_form,
        config.env_id,
    )
    bar = _LearnerBar(config, state) if progress else None
    validation: Validation | None = None
    try:
        pool = pool_factory(setup) if pool_factory else TrialPool(setup, config.workers)
        with pool, reporting_to(bar) if bar is not None else nullcontext():
            while (reason := stop_reason(config, state)) is None:
                row = run_generation(state, config, pool, template)
                save_checkpoint(checkpoint_path, state, config, template, critic)
                _write_log(directory / "log.csv", state.rows)
                if callback:
                    callback(row, _best_actor(state, template))
                if bar is not None:
                    bar.generation_done(state)
            state.stop_reason = reason
            save_checkpoint(checkpoint_path, state, config, template, critic)
            if config.final_candidates:
                if bar is not None:
                    bar.validating(state)
                validation = validate(state, config, pool)
    finally:
        if bar is not None:
            bar.close()
    return finish(config, directory, state, template, critic, validation)


def validate(state: TrainingState, config: LearnerConfig, pool: TrialPool) -> Validation:
    r"""Re-evaluate the top archived individuals on validation seeds and choose the best.

    The candidates (:func:`~fuzzy_agent.learner.archive.final_candidates`) are the
    archive's champion and the ``final_candidates - 1`` other archived individuals with
    the highest mean fitness; each runs the same ``validation_episodes`` episodes
    (:func:`~fuzzy_agent.learner.trials.validation_seeds`, common random numbers) from the
    final critic, and the one with the highest fitness of the run's kind over them is
    chosen (ties: the earlier, so the champion stays unless beaten).
    Deterministic: a resumed run validates to the same choice.
    """
    if state.best_genes is None:
        raise CheckpointError("cannot validate before the first generation")
    seeds = validation_seeds(config, state.generation)
    candidates = final_candidates(state.archive, state.best_genes, config.final_candidates)
    snapshot = tuple(state.consequents.tolist())
    results = run_tasks(
        pool, [TrialTask(tuple(genes.tolist()), snapshot, seeds) for genes in candidates], config
    )
    fitness = tuple(r.fitness(config.fitness) for r in results)
    return Validation(
        seeds=seeds,
        candidates=tuple(candidates),
        fitness=fitness,
        mean_commands=tuple(r.mean_commands for r in results),
        success_rate=tuple(r.successes / r.trials for r in results),
        chosen=pick_final(fitness),
        env_steps=sum(r.steps for r in results),
    )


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
    results = run_tasks(pool, tasks, config)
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


def run_tasks(
    pool: TrialPool, tasks: Sequence[TrialTask], config: LearnerConfig
) -> list[IndividualResult]:
    """The pool's results of ``tasks``, in order; each one's env steps reported as it arrives.

    The steps go to :func:`aibo_common.progress.report_steps` (``"train"`` steps of
    ``config.env_id``), so a progress bar moves within a generation.
    """
    results: list[IndividualResult] = []
    for result in pool.imap(tasks):
        report_steps("train", config.env_id, result.steps)
        results.append(result)
    return results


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
    validation: Validation | None = None,
) -> TrainResult:
    """Write the run directory's controllers, log, result and plots; return the result.

    With a ``validation``, its chosen candidate is the best controller (``actor.json``).
    """
    result = _result(config, directory, state, template, critic, validation)
    assert state.initial_best_genes is not None  # _result raised otherwise
    initial = template.with_parameters(state.initial_best_genes)
    best = result.best_actor
    fio.save(best, result.best_actor_path)
    fio.save(initial, directory / "initial_actor.json")
    fio.save(result.critic, directory / "critic.json")
    _write_log(directory / "log.csv", state.rows)
    summary = {
        "env_id": config.env_id,
        "best_fitness": result.best_fitness,
        "env_steps": result.env_steps,
        "wall_time": result.wall_time,
        "generations": result.generations,
        "stop_reason": result.stop_reason,
        "best_actor": "actor.json",
        "provenance": provenance((config.env_id,)),
    }
    if validation is not None:
        summary["validation"] = validation.to_dict()
    write_text_atomic(
        directory / "result.json", json.dumps(with_checksum(summary), indent=2) + "\n"
    )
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


def load_result(
    config: LearnerConfig,
    run_dir: str | os.PathLike[str],
    *,
    template: FuzzyActor | None = None,
    critic: FuzzyCritic | None = None,
    as_stopped: bool = False,
) -> TrainResult | None:
    """The result of a finished run, read from its directory: no env step, no file written.

    Args:
        config: The run's config (checked against the checkpoint as on resume).
        run_dir: The run directory.
        template: Its template actor (default: the handcrafted one).
        critic: Its initial critic (default: the handcrafted critic of the template).
        as_stopped: Take the run as it stopped, even if ``config``'s stop rule would let
            it continue (its ``generations``, ``budget_steps`` or ``patience`` grew).

    Returns:
        What :func:`train` returned when the run finished; None if it is not finished
        under ``config`` (its stop rule would let it continue, e.g. with a larger
        ``budget_steps``, unless ``as_stopped``; or it stopped before writing
        ``result.json``, e.g. interrupted during the final validation): then
        ``train(..., resume=True)`` completes it.

    Raises:
        CheckpointError: As :func:`~fuzzy_agent.learner.checkpoint.load_checkpoint`
            (no checkpoint, a corrupted one, or one of a different run).
    """
    template = template or template_actor(config)
    critic = critic or template_critic(config, template)
    directory = Path(run_dir)
    state = load_checkpoint(directory / "checkpoint.json", config, template, critic,
                            initial_optimizer=make_optimizer(config, template))  # fmt: skip
    go_on = not as_stopped and stop_reason(config, state) is None
    if state.stop_reason is None or go_on or state.best_genes is None:
        return None
    try:
        summary = read_json_object(directory / "result.json")
        verify_checksum(summary, directory / "result.json", required=False)  # before checksums
        done = (summary["env_steps"], summary["generations"]) == (state.env_steps, state.generation)
        validation = _saved_validation(summary, config, state) if config.final_candidates else None
    except (OSError, ValueError, KeyError, TypeError, OverflowError):
        return None  # no result file, or not this state's: the run did not finish writing it
    if not done or not (directory / "actor.json").is_file():
        return None
    if config.final_candidates and validation is None:
        return None
    return _result(config, directory, state, template, critic, validation)


# --- helpers -------------------------------------------------------------------------------------


def _saved_validation(
    summary: dict[str, Any], config: LearnerConfig, state: TrainingState
) -> Validation | None:
    """The final validation recorded in ``result.json`` (None if it does not fit the state).

    The candidates' genes are not in the file; they follow from the archive, as when
    they were validated.
    """
    assert state.best_genes is not None
    saved = summary["validation"]
    candidates = tuple(final_candidates(state.archive, state.best_genes, config.final_candidates))
    validation = Validation(
        seeds=validation_seeds(config, state.generation),
        candidates=candidates,
        fitness=tuple(float(v) for v in saved["fitness"]),
        mean_commands=tuple(float(v) for v in saved["mean_commands"]),
        success_rate=tuple(float(v) for v in saved["success_rate"]),
        chosen=int(saved["chosen"]),
        env_steps=int(saved["env_steps"]),
    )
    sizes = {len(validation.fitness), len(validation.mean_commands), len(validation.success_rate)}
    if sizes != {len(candidates)} or not 0 <= validation.chosen < len(candidates):
        return None
    if validation.chosen != pick_final(validation.fitness) or not all(
        0.0 <= rate <= 1.0 for rate in validation.success_rate
    ):
        return None  # not what this validation chose: the file was not written by the run
    return validation


def _result(
    config: LearnerConfig,
    directory: Path,
    state: TrainingState,
    template: FuzzyActor,
    critic: FuzzyCritic,
    validation: Validation | None,
) -> TrainResult:
    """The :class:`TrainResult` of a stopped run's state (its files are not touched)."""
    if state.best_genes is None or state.initial_best_genes is None:
        raise CheckpointError(f"{directory}: the run has not completed a generation")
    genes = state.best_genes if validation is None else validation.candidates[validation.chosen]
    return TrainResult(
        best_actor=template.with_parameters(genes),
        best_actor_path=directory / "actor.json",
        best_fitness=state.best_fitness,
        critic=FuzzyCritic(critic.inputs, state.consequents),
        env_steps=state.env_steps,
        wall_time=state.wall_time,
        generations=state.generation,
        stop_reason=state.stop_reason or "generations",
        rows=tuple(state.rows),
        run_dir=directory,
        validation=validation,
        env_id=config.env_id,
    )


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


class _LearnerBar:
    """The run's progress in env steps: the budget, then the final validation.

    A sink of :func:`aibo_common.progress.report_steps`: counts the ``"train"`` steps of
    ``config.env_id`` (the trials and the validation, :func:`run_tasks`), on top of those
    of a resumed run. The
    total is the budget plus the validation's worst case (``final_candidates x
    validation_episodes x`` :data:`MAX_TRIAL_COMMANDS`); when training stops the
    validation's share becomes its estimate at the run's mean trial length, and at the
    end the steps done. Without a budget the total is the generations' worst case.
    """

    def __init__(self, config: LearnerConfig, state: TrainingState) -> None:
        self.config = config
        episodes = config.final_candidates * config.validation_episodes
        plan = (
            config.budget_steps
            if config.budget_steps is not None
            else config.generations * config.generation_worst_case
        )
        self.steps = state.env_steps
        """Env steps of the run so far (trials and validation)."""
        self.bar = ProgressBar(plan + episodes * MAX_TRIAL_COMMANDS, "fuzzy learner")
        self.bar.set(self.steps)
        self._note(state)

    def add(self, kind: StepKind, env_id: str, steps: int) -> None:
        """Count the run's own steps (held-out evaluations are not part of the budget)."""
        if kind == "train" and env_id == self.config.env_id:
            self.steps += steps
            self.bar.set(self.steps)

    def _note(self, state: TrainingState, doing: str = "") -> None:
        budget = self.config.budget_steps
        best = "" if state.best_genes is None else f", best fitness {state.best_fitness:.4g}"
        self.bar.set_note(
            f"{self.bar.done:,.0f} env steps"
            + (f" (budget {budget:,} + validation)" if budget is not None else "")
            + f", generation {state.generation}{best}{doing}"
        )

    def generation_done(self, state: TrainingState) -> None:
        """After a generation: show its number and the best fitness."""
        self.bar.set(self.steps)
        self._note(state)

    def validating(self, state: TrainingState) -> None:
        """Training stopped: the validation's share at the run's mean trial length."""
        config = self.config
        trials = max(1, state.generation * config.population * config.trials)
        episodes = config.final_candidates * config.validation_episodes
        self.bar.set_total(self.steps + episodes * state.env_steps / trials)
        self.bar.set(self.steps)
        self._note(state, f"; validating {config.final_candidates} candidates")

    def close(self) -> None:
        """The bar ends at the steps done."""
        self.bar.set_total(self.steps)
        self.bar.set(self.steps)
        self.bar.set_note(f"{self.steps:,} env steps")
        self.bar.close()
