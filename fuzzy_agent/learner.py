r"""The adaptive-heuristic-critic learner of Gu & Hu (2002): a GA over actors, a TD critic.

Procedure (section IV of the paper), one *generation* at a time:

1. Generation 0 is ``population`` random valid actors (``init="random"``), or
   the handcrafted actor (``"handcrafted"``) or an actor JSON file (a path)
   plus mutated copies of it; the critic starts as :func:`handcrafted_critic`.
2. Every individual runs ``trials`` trials of ``AiboApproachBall-v0`` with
   ``episode_ending="terminate"`` (the paper's trial: it ends at the ball, the
   reward is the plain :math:`d / 5280`) while a copy of the critic learns by
   TD(:math:`\lambda`) (:mod:`fuzzy_agent.td`). The actor is deterministic;
   exploration comes from the GA only.
3. Fitness (``fitness``), aggregated over all the individual's trials:

   - ``"td"`` (the paper's :math:`f = 1/\varepsilon`):
     :math:`f = 1 / (\overline{|\varepsilon|} + 10^{-3})`, the mean absolute TD
     error over every step of the trials; always positive and finite.
   - ``"return"``: the mean over trials of the discounted return of the trial
     with an absorbing goal, :math:`G = \sum_{t=0}^{T-1} \gamma_f^t r_t +
     [\text{reached}]\, \gamma_f^{T} r_{T-1} / (1 - \gamma_f)` with
     :math:`\gamma_f` = :data:`RETURN_FITNESS_GAMMA` (the env's absorbing
     discount): reaching the ball, and reaching it early, always pays more
     than hovering near it. Always :math:`\ge 0`.

4. The critic is merged deterministically: every individual of a generation
   starts from the same critic snapshot and learns its own copy; afterwards
   the snapshot moves by the mean of the individuals' consequent changes, in
   individual order. So results do not depend on ``workers``.
5. The GA (:mod:`fuzzy_agent.genetic`) breeds the next generation.

It stops after ``generations`` generations, when the next generation could
exceed ``budget_steps`` env steps in the worst case (``population * trials *
200`` commands; so the steps used never exceed the budget), or after
``patience`` generations without a new best fitness.

**Seeds.** Everything random derives from ``seed`` through
:class:`numpy.random.SeedSequence` with a spawn key: the initial population
``(0,)``, the GA of generation ``g`` ``(1, g)``, and trial ``k`` of individual
``i`` in generation ``g`` ``(2, g, i, k)`` (``(2, g, 0, k)`` for everyone when
``shared_trials``, so all individuals of a generation meet the same balls).
Training env seeds are below ``envs.evaluation.EVAL_SEED_BASE``. Same config,
same result, bit for bit, whatever ``workers``; a resumed run ends exactly
like an uninterrupted one (the wall time aside).

**Best controller** (no extra env steps): fitness is noisy (a few random
balls per trial, and some generations meet easier balls than others), so the
learner keeps an archive of every distinct individual with the sum and count
of its fitness over the generations it took part in (elites and unchanged
copies are re-evaluated on new trials). After each generation the best
controller is, among the individuals *of that generation*, the one with the
highest archived *mean* fitness among those evaluated at least
``min(min_evaluations, most evaluations among them)`` times (first in
population order on ties): the surviving champion, not an early lucky
individual that later generations never re-tested.

**Run directory**: ``config.json``, ``log.csv`` (one row per generation, see
:data:`LOG_FIELDS`), ``checkpoint.json`` (written atomically every
generation), ``actor.json`` (best controller, :mod:`fuzzy_agent.io`),
``initial_actor.json`` (best of generation 0), ``critic.json`` (final critic),
``result.json`` and the plots ``learning_curves.png`` and
``membership_comparison.png``.
"""

from __future__ import annotations

import csv
import io as _io
import json
import math
import os
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field, fields
from multiprocessing import get_context
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from fuzzy_agent import io as fio
from fuzzy_agent.actor import FuzzyActor
from fuzzy_agent.critic import FuzzyCritic
from fuzzy_agent.genetic import (
    check_probability,
    gaussian_mutation,
    mutation_sigmas,
    next_generation,
    random_individual,
    repair,
)
from fuzzy_agent.handcrafted import handcrafted_actor
from fuzzy_agent.io import write_text_atomic
from fuzzy_agent.td import TD_FORMS, TDForm, TDLearner, check_td_parameters
from fuzzy_agent.terms import FloatArray

FitnessKind = Literal["td", "return"]
FITNESS_KINDS: tuple[str, ...] = ("td", "return")
"""The selectable fitness functions (see the module docstring)."""
INIT_KINDS: tuple[str, ...] = ("random", "handcrafted")
"""Named initial populations; any other ``init`` value is a path to an actor JSON file."""
TD_FITNESS_EPSILON = 1e-3
r"""The small constant in the ``"td"`` fitness :math:`1 / (\overline{|\varepsilon|} + 10^{-3})`."""
RETURN_FITNESS_GAMMA = 0.99
"""Discount of the ``"return"`` fitness (the env's default absorbing discount)."""
MAX_TRIAL_COMMANDS = 200
"""Commands per trial before the env's time limit truncates it (``envs.MAX_EPISODE_STEPS``)."""
TRAINING_SEED_LIMIT = 1_000_000
"""Training env seeds are below this (``envs.evaluation.EVAL_SEED_BASE``)."""
CHECKPOINT_FORMAT = "fuzzy_agent.ahc_checkpoint"
CHECKPOINT_VERSION = 1
RESUMABLE_FIELDS = frozenset({"generations", "budget_steps", "patience", "workers"})
"""Config fields that may change when a run is resumed (they do not change its course)."""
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
"""Columns of ``log.csv``: per generation, the fitness of its best and mean
individual, the mean fitness of the best-so-far
controller and its number of evaluations (see "Best controller"), success rate and mean commands-to-ball of all its
trials, cumulative env steps and wall time (s), and (every ``eval_every``
generations, else empty) the best-so-far actor on the held-out evaluation."""

_SPAWN_INIT, _SPAWN_GA, _SPAWN_TRIAL = 0, 1, 2
HANDCRAFTED_CRITIC_BASE = (0.01, 0.05, 0.3)
"""Handcrafted critic values for ball size Small, Middle, Large (``theta`` Zero)."""
HANDCRAFTED_CRITIC_SIDE_FACTOR = 0.7
"""Factor on those values when ``theta`` is Left or Right (the ball is off to one side)."""


@dataclass(frozen=True)
class LearnerConfig:
    """Settings of one AHC + GA training run (immutable; validated on creation).

    Attributes:
        generations: Maximum number of generations (>= 1).
        population: Individuals per generation, ``p`` (>= 2).
        seed: Run seed (>= 0); every random draw derives from it.
        budget_steps: Env-step (command) budget; a generation starts only if its
            worst case fits. ``None``: no budget.
        patience: Stop after this many generations without a new best fitness
            (``None``: never).
        fitness: ``"td"`` (paper, 1 / mean |TD error|) or ``"return"``.
        td_form: Critic update, ``"paper"`` (equations 8, 9) or ``"textbook"``.
        init: ``"random"``, ``"handcrafted"`` or the path of an actor JSON file to
            seed generation 0 with (plus mutated copies).
        trials: Trials (episodes) per individual and generation (>= 1).
        shared_trials: All individuals of a generation use the same trial seeds.
        beta: Critic learning rate.
        gamma: Critic discount.
        lam: Trace decay lambda (0: TD(0)).
        p_c: Crossover probability per parent pair.
        p_m: Mutation probability per gene.
        sigma_fraction: Mutation standard deviation as a fraction of each gene's range.
        elite: Fittest individuals copied unchanged into the next generation (< population).
        min_evaluations: Evaluations an archived individual needs to be the best controller.
        eval_every: Held-out evaluation of the best actor every this many generations
            and after the last one (0: never); logging only, never used for selection.
        eval_episodes: Episodes of that evaluation.
        workers: Processes evaluating the population (results do not depend on it).
    """

    generations: int = 40
    population: int = 10
    seed: int = 0
    budget_steps: int | None = 50_000
    patience: int | None = None
    fitness: FitnessKind = "return"
    td_form: TDForm = "paper"
    init: str = "random"
    trials: int = 2
    shared_trials: bool = True
    beta: float = 0.1
    gamma: float = 0.9
    lam: float = 0.7
    p_c: float = 0.7
    p_m: float = 0.15
    sigma_fraction: float = 0.05
    elite: int = 2
    min_evaluations: int = 3
    eval_every: int = 0
    eval_episodes: int = 20
    workers: int = 1

    def __post_init__(self) -> None:
        _check_int("generations", self.generations, 1)
        _check_int("population", self.population, 2)
        _check_int("seed", self.seed, 0)
        if self.budget_steps is not None:
            _check_int("budget_steps", self.budget_steps, 1)
        if self.patience is not None:
            _check_int("patience", self.patience, 1)
        if self.fitness not in FITNESS_KINDS:
            raise ValueError(f"fitness must be one of {FITNESS_KINDS}, got {self.fitness!r}")
        if self.td_form not in TD_FORMS:
            raise ValueError(f"td_form must be one of {TD_FORMS}, got {self.td_form!r}")
        if not isinstance(self.init, str) or not self.init:
            raise ValueError(
                f"init must be one of {INIT_KINDS} or an actor JSON path, got {self.init!r}"
            )
        if self.init not in INIT_KINDS and not Path(self.init).is_file():
            raise ValueError(
                f"init must be one of {INIT_KINDS} or the path of an existing actor JSON "
                f"file, got {self.init!r}"
            )
        _check_int("trials", self.trials, 1)
        if not isinstance(self.shared_trials, bool):
            raise ValueError(f"shared_trials must be a bool, got {self.shared_trials!r}")
        check_td_parameters(self.beta, self.gamma, self.lam, self.td_form)
        check_probability("p_c", self.p_c)
        check_probability("p_m", self.p_m)
        if not (isinstance(self.sigma_fraction, (int, float)) and 0 < self.sigma_fraction <= 1):
            raise ValueError(f"sigma_fraction must be in (0, 1], got {self.sigma_fraction!r}")
        _check_int("elite", self.elite, 0)
        if self.elite >= self.population:
            raise ValueError(f"elite must be < population ({self.population}), got {self.elite}")
        _check_int("min_evaluations", self.min_evaluations, 1)
        _check_int("eval_every", self.eval_every, 0)
        _check_int("eval_episodes", self.eval_episodes, 1)
        _check_int("workers", self.workers, 1)
        if self.budget_steps is not None and self.budget_steps < self.generation_worst_case:
            raise ValueError(
                f"budget_steps={self.budget_steps} cannot fit one generation: its worst case "
                f"is population x trials x {MAX_TRIAL_COMMANDS} = {self.generation_worst_case}"
            )

    @property
    def generation_worst_case(self) -> int:
        """Most env steps one generation can take."""
        return self.population * self.trials * MAX_TRIAL_COMMANDS

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict of every field."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> LearnerConfig:
        """Rebuild from :meth:`to_dict` output; unknown keys raise ValueError."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"unknown config fields {unknown}; allowed: {sorted(known)}")
        return cls(**data)


def _check_int(name: str, value: object, minimum: int) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value!r}")


def handcrafted_critic(actor: FuzzyActor | None = None) -> FuzzyCritic:
    r"""The initial critic: the handcrafted actor's (fixed) input partition and heuristic values.

    Rule :math:`(j, k)` (``theta`` set :math:`j` in Right, Zero, Left; ball size
    :math:`k` in Small, Middle, Large) gets
    :math:`v_{jk} = w_j\, b_k`, :math:`b = (0.01, 0.05, 0.3)`
    (:data:`HANDCRAFTED_CRITIC_BASE`: the larger the ball, the nearer the goal
    and its reward of about 0.28) and :math:`w = (0.7, 1, 0.7)`
    (:data:`HANDCRAFTED_CRITIC_SIDE_FACTOR`: a ball off to the side needs a turn first).

    Args:
        actor: Actor whose inputs to copy (default: the handcrafted one; must have 3 x 3 sets).

    Returns:
        A new critic.
    """
    inputs = (actor or handcrafted_actor()).inputs
    if (inputs[0].n_sets, inputs[1].n_sets) != (3, 3):
        raise ValueError(
            f"handcrafted_critic needs 3 x 3 sets, got {inputs[0].n_sets} x {inputs[1].n_sets}"
        )
    side = HANDCRAFTED_CRITIC_SIDE_FACTOR
    values = np.outer([side, 1.0, side], HANDCRAFTED_CRITIC_BASE)
    return FuzzyCritic(inputs, values)


# --- one individual's trials (runs in a worker process) ---------------------------------------


@dataclass(frozen=True)
class IndividualResult:
    r"""What one individual's trials produced.

    Attributes:
        steps: Env steps (commands) used.
        successes: Trials that reached the ball.
        commands_to_ball: Commands to the ball of the successful trials.
        returns: Undiscounted return of each trial.
        fitness_returns: Discounted absorbing return of each trial (``"return"`` fitness).
        abs_td_sum: Sum of :math:`|\varepsilon|` over all steps.
        critic_delta: Change of the critic consequents over its trials.
    """

    steps: int
    successes: int
    commands_to_ball: tuple[int, ...]
    returns: tuple[float, ...]
    fitness_returns: tuple[float, ...]
    abs_td_sum: float
    critic_delta: tuple[float, ...]

    def fitness(self, kind: str) -> float:
        """The individual's fitness of the given kind (see the module docstring)."""
        if kind == "td":
            return 1.0 / (self.abs_td_sum / max(self.steps, 1) + TD_FITNESS_EPSILON)
        return float(np.mean(self.fitness_returns))


@dataclass(frozen=True)
class _Task:
    genes: tuple[float, ...]
    consequents: tuple[float, ...]
    seeds: tuple[int, ...]
    beta: float
    gamma: float
    lam: float
    td_form: str


_WORKER_CACHE: dict[str, Any] = {}


def _worker_env() -> Any:
    env = _WORKER_CACHE.get("env")
    if env is None:
        import gymnasium as gym

        import envs

        env = gym.make(envs.ENV_ID, episode_ending="terminate")
        _WORKER_CACHE["env"] = env
    return env


def _run_task(task: _Task) -> IndividualResult:
    template = _WORKER_CACHE.setdefault("template", handcrafted_actor())
    actor = template.with_parameters(np.array(task.genes))
    critic = handcrafted_critic(template)
    critic.consequents = np.array(task.consequents)
    start = critic.consequents.copy()
    learner = TDLearner(critic, task.beta, task.gamma, task.lam, task.td_form)  # type: ignore[arg-type]
    env = _worker_env()
    steps, successes, abs_td = 0, 0, 0.0
    to_ball: list[int] = []
    returns: list[float] = []
    scores: list[float] = []
    for seed in task.seeds:
        observation, _ = env.reset(seed=seed)
        learner.reset()
        total, score, discount, reward = 0.0, 0.0, 1.0, 0.0
        while True:
            next_observation, reward, terminated, truncated, info = env.step(
                actor.command(observation)
            )
            abs_td += abs(learner.step(observation, float(reward), next_observation, terminated))
            total += float(reward)
            score += discount * float(reward)
            discount *= RETURN_FITNESS_GAMMA
            steps += 1
            observation = next_observation
            if terminated or truncated:
                break
        reached = bool(info["is_success"]) and not bool(info["fell"])
        if reached:
            successes += 1
            to_ball.append(int(info["commands_to_success"]))
            score += discount * float(reward) / (1.0 - RETURN_FITNESS_GAMMA)
        returns.append(total)
        scores.append(score)
    delta = critic.consequents - start
    return IndividualResult(
        steps,
        successes,
        tuple(to_ball),
        tuple(returns),
        tuple(scores),
        abs_td,
        tuple(delta.tolist()),
    )


# --- seeds --------------------------------------------------------------------------------------


def _rng(seed: int, *key: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=key))


def trial_seeds(config: LearnerConfig, generation: int, index: int) -> tuple[int, ...]:
    """The env reset seeds of individual ``index``'s trials in ``generation`` (< EVAL_SEED_BASE).

    Args:
        config: The run's config (``seed``, ``trials``, ``shared_trials``).
        generation: Generation number, from 0.
        index: Individual index in the generation.

    Returns:
        ``config.trials`` seeds.
    """
    who = 0 if config.shared_trials else index
    return tuple(
        int(
            np.random.SeedSequence(
                config.seed, spawn_key=(_SPAWN_TRIAL, generation, who, k)
            ).generate_state(1, np.uint64)[0]
            % TRAINING_SEED_LIMIT
        )
        for k in range(config.trials)
    )


def initial_population(config: LearnerConfig, template: FuzzyActor | None = None) -> FloatArray:
    """Generation 0 as a ``(population, genes)`` array (see ``LearnerConfig.init``).

    Args:
        config: The run's config.
        template: The encoding actor (default: the handcrafted one).

    Returns:
        Valid gene vectors, one row per individual.
    """
    template = template or handcrafted_actor()
    rng = _rng(config.seed, _SPAWN_INIT)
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
            f"init actor {config.init!r} must have the handcrafted rules, output and set "
            f"counts {[v.n_sets for v in template.inputs]} (only memberships are learned)"
        )
    genes = repair(template, start.parameters)
    sigma = mutation_sigmas(template, config.sigma_fraction)
    rows = [genes] + [
        repair(template, gaussian_mutation(genes, sigma, config.p_m, rng))
        for _ in range(config.population - 1)
    ]
    return np.stack(rows)


# --- training state, checkpoints -------------------------------------------------------------


@dataclass
class _State:
    generation: int
    population: FloatArray
    consequents: FloatArray
    best_genes: FloatArray | None = None
    best_fitness: float = -math.inf
    initial_best_genes: FloatArray | None = None
    archive: list[dict[str, Any]] = field(default_factory=list)
    best_evaluations: int = 0
    record_fitness: float = -math.inf
    env_steps: int = 0
    wall_time: float = 0.0
    stale: int = 0
    rows: list[dict[str, Any]] = field(default_factory=list)
    stop_reason: str | None = None

    def to_dict(self, config: LearnerConfig) -> dict[str, Any]:
        def vec(x: FloatArray | None) -> list[float] | None:
            return None if x is None else [float(v) for v in x]

        return {
            "format": CHECKPOINT_FORMAT,
            "version": CHECKPOINT_VERSION,
            "config": config.to_dict(),
            "generation": self.generation,
            "population": [vec(row) for row in self.population],
            "consequents": vec(self.consequents),
            "best_genes": vec(self.best_genes),
            "best_fitness": self.best_fitness if math.isfinite(self.best_fitness) else None,
            "initial_best_genes": vec(self.initial_best_genes),
            "archive": self.archive,
            "best_evaluations": self.best_evaluations,
            "record_fitness": (self.record_fitness if math.isfinite(self.record_fitness) else None),
            "env_steps": self.env_steps,
            "wall_time": self.wall_time,
            "stale": self.stale,
            "rows": self.rows,
            "stop_reason": self.stop_reason,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> _State:
        def arr(x: Any) -> FloatArray | None:
            return None if x is None else np.array(x, dtype=np.float64)

        population = np.array(data["population"], dtype=np.float64)
        consequents = np.array(data["consequents"], dtype=np.float64)
        best = data["best_fitness"]
        return cls(
            generation=int(data["generation"]),
            population=population,
            consequents=consequents,
            best_genes=arr(data["best_genes"]),
            best_fitness=-math.inf if best is None else float(best),
            initial_best_genes=arr(data["initial_best_genes"]),
            archive=list(data["archive"]),
            best_evaluations=int(data["best_evaluations"]),
            record_fitness=(
                -math.inf if data["record_fitness"] is None else float(data["record_fitness"])
            ),
            env_steps=int(data["env_steps"]),
            wall_time=float(data["wall_time"]),
            stale=int(data["stale"]),
            rows=list(data["rows"]),
            stop_reason=data["stop_reason"],
        )


class CheckpointError(ValueError):
    """A checkpoint is missing, corrupted or belongs to a different run."""


def load_checkpoint(path: Path, config: LearnerConfig) -> _State:
    """Read a checkpoint and check that it belongs to ``config``'s run.

    Args:
        path: The ``checkpoint.json`` file.
        config: The config of the run being resumed.

    Returns:
        The training state to continue from.

    Raises:
        CheckpointError: If it is unreadable, malformed, or its config differs in a
            field outside :data:`RESUMABLE_FIELDS`.
    """
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise CheckpointError(f"cannot resume: no checkpoint at {path}") from None
    except (OSError, json.JSONDecodeError, UnicodeDecodeError) as error:
        raise CheckpointError(f"checkpoint {path} is corrupted (not valid JSON: {error})") from None
    if not isinstance(data, dict) or data.get("format") != CHECKPOINT_FORMAT:
        raise CheckpointError(f"{path} is not a {CHECKPOINT_FORMAT} checkpoint")
    if data.get("version") != CHECKPOINT_VERSION:
        raise CheckpointError(
            f"checkpoint {path} has version {data.get('version')!r}; this code reads "
            f"version {CHECKPOINT_VERSION}"
        )
    saved = data.get("config")
    if not isinstance(saved, dict):
        raise CheckpointError(f"checkpoint {path} has no config")
    current = config.to_dict()
    differing = sorted(
        k
        for k in set(saved) | set(current)
        if k not in RESUMABLE_FIELDS and saved.get(k) != current.get(k)
    )
    if differing:
        details = ", ".join(
            f"{k}: checkpoint {saved.get(k)!r} vs now {current.get(k)!r}" for k in differing
        )
        raise CheckpointError(
            f"checkpoint {path} belongs to a different run ({details}); only "
            f"{sorted(RESUMABLE_FIELDS)} may change on resume"
        )
    try:
        state = _State.from_dict(data)
        template = handcrafted_actor()
        if state.population.shape != (config.population, template.parameters.size):
            raise ValueError(f"population shape {state.population.shape}")
        for row in state.population:
            template.with_parameters(row)
        handcrafted_critic(template).consequents = state.consequents
    except (KeyError, TypeError, ValueError) as error:
        raise CheckpointError(f"checkpoint {path} is corrupted ({error!r})") from None
    return state


# --- the procedure ---------------------------------------------------------------------------


@dataclass(frozen=True)
class TrainResult:
    """Outcome of :func:`train`.

    Attributes:
        best_actor: The best controller found (highest fitness).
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


def _format_row(row: dict[str, Any]) -> dict[str, str]:
    return {
        k: (
            "" if row.get(k) is None else repr(row[k]) if isinstance(row[k], float) else str(row[k])
        )
        for k in LOG_FIELDS
    }


def _write_log(path: Path, rows: Sequence[dict[str, Any]]) -> None:
    buffer = _io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=LOG_FIELDS, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow(_format_row(row))
    write_text_atomic(path, buffer.getvalue())


def _held_out(actor: FuzzyActor, episodes: int) -> tuple[float, float]:
    from envs.evaluation import evaluate_policy

    result = evaluate_policy(as_policy(actor), n_episodes=episodes)
    return result.success_rate, result.mean_commands_to_ball


def _update_archive(state: _State, fitness: FloatArray, min_evaluations: int) -> None:
    """Add this generation's fitness to the archive and re-select the best controller."""
    index = {tuple(entry["genes"]): k for k, entry in enumerate(state.archive)}
    alive: list[int] = []
    for row, value in zip(state.population, fitness, strict=True):
        key = tuple(float(v) for v in row)
        if key in index:
            entry = state.archive[index[key]]
            if index[key] not in alive:  # a duplicate in one generation counts once
                entry["sum"] += float(value)
                entry["count"] += 1
        else:
            index[key] = len(state.archive)
            state.archive.append({"genes": list(key), "sum": float(value), "count": 1})
        if index[key] not in alive:
            alive.append(index[key])
    most = max(state.archive[k]["count"] for k in alive)
    need = min(min_evaluations, most)
    best_k, best_mean = -1, -math.inf
    for k in alive:
        entry = state.archive[k]
        mean = entry["sum"] / entry["count"]
        if entry["count"] >= need and mean > best_mean:
            best_k, best_mean = k, mean
    chosen = state.archive[best_k]
    state.best_genes = np.array(chosen["genes"], dtype=np.float64)
    state.best_fitness = best_mean
    state.best_evaluations = int(chosen["count"])


def _should_stop(config: LearnerConfig, state: _State) -> str | None:
    if state.generation >= config.generations:
        return "generations"
    if config.budget_steps is not None and (
        state.env_steps + config.generation_worst_case > config.budget_steps
    ):
        return "budget"
    if config.patience is not None and state.stale >= config.patience:
        return "patience"
    return None


def train(
    config: LearnerConfig,
    run_dir: str | os.PathLike[str],
    *,
    resume: bool = False,
    progress: bool = False,
    callback: Callable[[dict[str, Any], FuzzyActor], None] | None = None,
) -> TrainResult:
    """Run the AHC + GA procedure (module docstring) and write the run directory.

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

    Returns:
        The best controller and the run's figures.

    Raises:
        CheckpointError: On resume without a checkpoint, a corrupted checkpoint or one of a
            different config; or without resume when the directory holds a run.
    """
    directory = Path(run_dir)
    checkpoint_path = directory / "checkpoint.json"
    template = handcrafted_actor()
    if resume:
        state = load_checkpoint(checkpoint_path, config)
        state.stop_reason = None
    else:
        if checkpoint_path.exists():
            raise CheckpointError(
                f"{directory} already holds a run (checkpoint.json); pass resume=True "
                "(--resume) to continue it or choose another run directory"
            )
        state = _State(
            0, initial_population(config, template), handcrafted_critic().consequents.copy()
        )
    directory.mkdir(parents=True, exist_ok=True)
    write_text_atomic(directory / "config.json", json.dumps(config.to_dict(), indent=2) + "\n")
    sigma = mutation_sigmas(template, config.sigma_fraction)

    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(
            total=config.generations, initial=min(state.generation, config.generations), unit="gen"
        )
    executor = (
        ProcessPoolExecutor(config.workers, mp_context=get_context("spawn"))
        if config.workers > 1
        else None
    )
    try:
        while (reason := _should_stop(config, state)) is None:
            started = time.perf_counter()
            generation = state.generation
            snapshot = tuple(state.consequents.tolist())
            tasks = [
                _Task(
                    tuple(row.tolist()),
                    snapshot,
                    trial_seeds(config, generation, index),
                    config.beta,
                    config.gamma,
                    config.lam,
                    config.td_form,
                )
                for index, row in enumerate(state.population)
            ]
            results = list(executor.map(_run_task, tasks) if executor else map(_run_task, tasks))
            fitness = np.array([r.fitness(config.fitness) for r in results])
            deltas = np.array([r.critic_delta for r in results])
            state.consequents = state.consequents + deltas.mean(axis=0)
            best_index = int(np.argmax(fitness))
            if fitness[best_index] > state.record_fitness:
                state.record_fitness = float(fitness[best_index])
                state.stale = 0
            else:
                state.stale += 1
            _update_archive(state, fitness, config.min_evaluations)
            if generation == 0:
                state.initial_best_genes = state.population[best_index].copy()
            state.env_steps += sum(r.steps for r in results)
            n_trials = config.population * config.trials
            to_ball = [c for r in results for c in r.commands_to_ball]
            row: dict[str, Any] = {
                "generation": generation,
                "best_fitness": float(fitness[best_index]),
                "mean_fitness": float(fitness.mean()),
                "best_so_far_fitness": state.best_fitness,
                "best_so_far_evaluations": state.best_evaluations,
                "success_rate": sum(r.successes for r in results) / n_trials,
                "mean_commands_to_ball": float(np.mean(to_ball)) if to_ball else None,
                "env_steps": state.env_steps,
                "eval_success_rate": None,
                "eval_mean_commands_to_ball": None,
            }
            state.population = next_generation(
                state.population,
                fitness,
                template,
                _rng(config.seed, _SPAWN_GA, generation),
                p_c=config.p_c,
                p_m=config.p_m,
                sigma=sigma,
                elite=config.elite,
            )
            state.generation = generation + 1
            last = _should_stop(config, state) is not None
            if config.eval_every and (state.generation % config.eval_every == 0 or last):
                assert state.best_genes is not None
                rate, commands = _held_out(
                    template.with_parameters(state.best_genes), config.eval_episodes
                )
                row["eval_success_rate"] = rate
                row["eval_mean_commands_to_ball"] = None if math.isnan(commands) else commands
            state.wall_time += time.perf_counter() - started
            row["wall_time"] = state.wall_time
            state.rows.append(row)
            write_text_atomic(checkpoint_path, json.dumps(state.to_dict(config)) + "\n")
            _write_log(directory / "log.csv", state.rows)
            if callback:
                assert state.best_genes is not None
                callback(row, template.with_parameters(state.best_genes))
            if bar is not None:
                bar.update(1)
                bar.set_postfix(best=f"{state.best_fitness:.4g}", steps=state.env_steps)
    finally:
        if executor is not None:
            executor.shutdown(cancel_futures=True)
        if bar is not None:
            bar.close()
    state.stop_reason = reason
    write_text_atomic(checkpoint_path, json.dumps(state.to_dict(config)) + "\n")
    return _finish(config, directory, state, template)


def _finish(
    config: LearnerConfig, directory: Path, state: _State, template: FuzzyActor
) -> TrainResult:
    assert state.best_genes is not None and state.initial_best_genes is not None
    best = template.with_parameters(state.best_genes)
    initial = template.with_parameters(state.initial_best_genes)
    critic = handcrafted_critic(template)
    critic.consequents = state.consequents
    actor_path = fio.save(best, directory / "actor.json")
    fio.save(initial, directory / "initial_actor.json")
    fio.save(critic, directory / "critic.json")
    _write_log(directory / "log.csv", state.rows)
    result = TrainResult(
        best_actor=best,
        best_actor_path=actor_path,
        best_fitness=state.best_fitness,
        critic=critic,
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
        plot_run(state.rows, directory / "learning_curves.png", title=f"fitness={config.fitness}")
        from fuzzy_agent.plots import plot_membership_comparison

        plot_membership_comparison(
            initial,
            best,
            directory / "membership_comparison.png",
            labels=("generation 0 best", "learned"),
        )
    except ImportError:  # matplotlib missing: the run itself is complete
        pass
    return result


def plot_run(
    rows: Sequence[dict[str, Any]], path: str | os.PathLike[str], *, title: str = ""
) -> Path:
    """Save learning curves (fitness, trial success rate, held-out success) against env steps.

    Args:
        rows: Log rows as in ``log.csv``.
        path: Image file.
        title: Figure title.

    Returns:
        The path written.
    """
    from matplotlib.figure import Figure

    steps = [r["env_steps"] for r in rows]
    figure = Figure(figsize=(10, 3.5), layout="constrained")
    axes = figure.subplots(1, 2)
    axes[0].plot(steps, [r["best_fitness"] for r in rows], label="generation best")
    axes[0].plot(steps, [r["mean_fitness"] for r in rows], label="generation mean")
    axes[0].plot(steps, [r["best_so_far_fitness"] for r in rows], "--", label="best so far")
    axes[0].set_xlabel("env steps")
    axes[0].set_ylabel("fitness")
    axes[0].legend(fontsize="small")
    axes[1].plot(steps, [r["success_rate"] for r in rows], label="training trials")
    evaluated = [
        (r["env_steps"], r["eval_success_rate"])
        for r in rows
        if r.get("eval_success_rate") is not None
    ]
    if evaluated:
        axes[1].plot(*zip(*evaluated, strict=True), "o-", label="best so far, held-out")
    axes[1].set_xlabel("env steps")
    axes[1].set_ylabel("success rate")
    axes[1].set_ylim(-0.02, 1.02)
    axes[1].legend(fontsize="small")
    if title:
        figure.suptitle(title)
    destination = Path(path)
    destination.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(destination, dpi=110)
    return destination


def load_policy(path: str | os.PathLike[str]) -> Callable[[NDArray[np.float32]], int]:
    """Load a saved controller (e.g. ``run_dir/actor.json``) as a policy ``obs -> command``.

    Args:
        path: An actor JSON file written by :func:`train` or :func:`fuzzy_agent.io.save`.

    Returns:
        The actor's deterministic :meth:`~fuzzy_agent.actor.FuzzyActor.command`.
    """
    return as_policy(fio.load_actor(path))


def as_policy(actor: FuzzyActor) -> Callable[[NDArray[np.float32]], int]:
    """Wrap an actor as a policy ``obs -> command`` (the type ``envs.evaluation.Policy``).

    Args:
        actor: A fuzzy actor.

    Returns:
        A function mapping an observation ``[theta, d]`` to the actor's command index.
    """

    def policy(observation: NDArray[np.float32]) -> int:
        return actor.command((float(observation[0]), float(observation[1])))

    return policy


__all__ = [
    "CheckpointError",
    "IndividualResult",
    "LearnerConfig",
    "TrainResult",
    "handcrafted_critic",
    "initial_population",
    "as_policy",
    "load_policy",
    "plot_run",
    "train",
    "trial_seeds",
]
