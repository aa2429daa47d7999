r"""One individual's trials on the env, the run's seeds, and the worker processes.

An individual (an actor's genes) runs ``trials`` episodes of the run's env
(``LearnerConfig.env_id``: ``AiboApproachBall-v0`` or its kinematic twin) while a copy
of the critic learns by TD(:math:`\lambda`). The trial env uses
``episode_ending="absorbing"`` with the discount :data:`RETURN_FITNESS_GAMMA`: its
episodes end exactly as the paper's trials do (at the ball, at a fall, or after
:data:`~fuzzy_agent.learner.config.MAX_TRIAL_COMMANDS` commands), the critic learns from the paper's reward
:math:`r = d / 5280` (``info["reward_ball_size"]``), and the ``"return"`` fitness is the
discounted sum of the env's own rewards, whose last term carries the env's absorbing
bonus (``info["reward_terminal_bonus"]``).

**Seeds.** Everything random derives from ``LearnerConfig.seed`` through
:class:`numpy.random.SeedSequence` spawn keys: the initial population ``(0,)``, the
optimiser of generation ``g`` ``(1, g)``, trial ``k`` of individual ``i`` in generation
``g`` ``(2, g, i, k)`` (``(2, g, 0, k)`` for everyone when ``shared_trials``).
"""

from __future__ import annotations

import atexit
import os
import threading
from collections.abc import Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from multiprocessing import get_context
from typing import Any

import numpy as np

from aibo_common import spec
from aibo_common.processes import become_worker
from envs.evaluation import mean_commands_with_failures, training_seed
from envs.memory import SightingMemory
from fuzzy_agent.actor import FuzzyActor
from fuzzy_agent.critic import FuzzyCritic
from fuzzy_agent.learner.config import FITNESS_KINDS, RETURN_FITNESS_GAMMA, LearnerConfig
from fuzzy_agent.learner.fitness import FITNESSES
from fuzzy_agent.memory import memory_state, remembers
from fuzzy_agent.td import TDLearner
from fuzzy_agent.variables import InputVariable

SPAWN_INIT, SPAWN_OPTIMIZER, SPAWN_TRIAL, SPAWN_VALIDATION = 0, 1, 2, 3
"""First spawn-key entries of the initial population, the optimiser, the trials and the
final validation."""


def run_generator(seed: int, *key: int) -> np.random.Generator:
    """The Generator of ``SeedSequence(seed, spawn_key=key)``."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=key))


def optimizer_seed(config: LearnerConfig) -> np.random.SeedSequence:
    """The optimiser's seed sequence; its generation ``g`` draws from spawn key ``(1, g)``."""
    return np.random.SeedSequence(config.seed, spawn_key=(SPAWN_OPTIMIZER,))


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
        training_seed(config.seed, SPAWN_TRIAL, generation, who, k) for k in range(config.trials)
    )


def validation_seeds(config: LearnerConfig, generations: int) -> tuple[int, ...]:
    """The env seeds of the final validation: training seeds none of the run's trials used.

    Seed ``k`` of the sequence is drawn from spawn key ``(3, k)`` (below
    ``EVAL_SEED_BASE``, so never a held-out seed); a draw that some trial of the first
    ``generations`` generations used, or that repeats an earlier draw, is skipped.

    Args:
        config: The run's config (``seed``, ``validation_episodes``, the trial settings).
        generations: Generations the run has completed.

    Returns:
        ``config.validation_episodes`` distinct seeds.
    """
    who = 1 if config.shared_trials else config.population
    used = {s for g in range(generations) for i in range(who) for s in trial_seeds(config, g, i)}
    seeds: list[int] = []
    k = 0
    while len(seeds) < config.validation_episodes:
        candidate = training_seed(config.seed, SPAWN_VALIDATION, k)
        k += 1
        if candidate not in used and candidate not in seeds:
            seeds.append(candidate)
    return tuple(seeds)


@dataclass(frozen=True)
class IndividualResult:
    r"""What one individual's trials produced.

    Attributes:
        steps: Env steps (commands) used.
        successes: Trials that reached the ball.
        commands_to_ball: Commands to the ball of the successful trials.
        returns: Undiscounted return of each trial in the paper's reward (no bonus).
        fitness_returns: Discounted return of each trial under the absorbing env reward
            (the ``"return"`` fitness).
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

    @property
    def trials(self) -> int:
        """Trials run."""
        return len(self.returns)

    @property
    def mean_commands(self) -> float:
        r"""Mean commands to the ball, a failure counted as the episode limit.

        :func:`envs.evaluation.mean_commands_with_failures` of the trials (the limit,
        :data:`~fuzzy_agent.learner.config.MAX_TRIAL_COMMANDS`, is the env's 200):

        .. math::

            \bar C = \frac{1}{K} \sum_{k=1}^{K} C_k, \qquad
            C_k = \begin{cases} T_k & \text{trial } k \text{ reached the ball in } T_k
            \text{ commands} \\ 200 & \text{it fell or hit the time limit} \end{cases}
        """
        failures = self.trials - self.successes
        return mean_commands_with_failures([*self.commands_to_ball, *[None] * failures])

    def fitness(self, kind: str) -> float:
        r"""The individual's fitness of the given kind.

        - ``"td"``: :math:`f = 1 / (\overline{|\varepsilon|} + 10^{-3})`, the mean over all
          steps of all trials;
        - ``"return"``: the mean of :attr:`fitness_returns`;
        - ``"commands"``: :math:`f = -\bar C` (:attr:`mean_commands`).

        The function is :data:`fuzzy_agent.learner.fitness.FITNESSES`' entry ``kind``.

        Raises:
            ValueError: On an unknown kind.
        """
        if kind not in FITNESSES:
            raise ValueError(f"fitness kind must be one of {FITNESS_KINDS}, got {kind!r}")
        return FITNESSES[kind].of(self)


@dataclass(frozen=True)
class TrialSetup:
    """What every worker needs for the whole run (sent once per process).

    Attributes:
        template: The encoding actor; an individual is ``template.with_parameters(genes)``.
        critic_inputs: The critic's (fixed) input partition.
        beta: Critic learning rate.
        gamma: Critic discount.
        lam: Trace decay.
        td_form: ``"paper"`` or ``"textbook"``.
        env_id: The trial env (``LearnerConfig.env_id``, one of
            :data:`~fuzzy_agent.learner.config.TRAINING_ENV_IDS`).
    """

    template: FuzzyActor
    critic_inputs: tuple[InputVariable, InputVariable]
    beta: float
    gamma: float
    lam: float
    td_form: str
    env_id: str = spec.ENV_ID


@dataclass(frozen=True)
class TrialTask:
    """One individual of one generation: its genes, the critic snapshot and its trial seeds."""

    genes: tuple[float, ...]
    consequents: tuple[float, ...]
    seeds: tuple[int, ...]


class TrialRunner:
    """Runs individuals' trials on one env (``setup.env_id``), created on first use; :meth:`close` closes it.

    Args:
        setup: The run's template, critic inputs and TD settings.
    """

    def __init__(self, setup: TrialSetup) -> None:
        self.setup = setup
        self._env: Any = None

    def _trial_env(self) -> Any:
        if self._env is None:
            import gymnasium as gym

            import envs  # noqa: F401  (registers the env ids)

            self._env = gym.make(
                self.setup.env_id, episode_ending="absorbing", gamma=RETURN_FITNESS_GAMMA
            )
        return self._env

    def run(self, task: TrialTask) -> IndividualResult:
        """Run one individual's trials (see the module docstring)."""
        setup = self.setup
        actor = setup.template.with_parameters(np.array(task.genes))
        critic = FuzzyCritic(setup.critic_inputs, np.array(task.consequents))
        start = critic.consequents.copy()
        learner = TDLearner(critic, setup.beta, setup.gamma, setup.lam, setup.td_form)  # type: ignore[arg-type]
        env = self._trial_env()
        steps, successes, abs_td = 0, 0, 0.0
        to_ball: list[int] = []
        returns: list[float] = []
        scores: list[float] = []
        # A remembering actor (fuzzy_agent.memory) and its critic read the sighting memory's
        # (theta, d_or_lost) instead of the env's [theta, d]; the memory is the actor's own.
        memory = SightingMemory() if remembers(actor) else None
        for seed in task.seeds:
            observation, _ = env.reset(seed=seed)
            if memory is not None:
                observation = memory_state(memory.reset(observation))
            learner.reset()
            total, score, discount = 0.0, 0.0, 1.0
            while True:
                command = actor.command(observation)
                next_observation, reward, terminated, truncated, info = env.step(command)
                if memory is not None:
                    next_observation = memory_state(memory.step(command, next_observation))
                plain = float(info["reward_ball_size"])  # the paper's reward, no bonus
                abs_td += abs(learner.step(observation, plain, next_observation, terminated))
                total += plain
                score += discount * float(reward)
                discount *= RETURN_FITNESS_GAMMA
                steps += 1
                observation = next_observation
                if terminated or truncated:
                    break
            if bool(info["is_success"]) and not bool(info["fell"]):
                successes += 1
                to_ball.append(int(info["commands_to_success"]))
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

    def close(self) -> None:
        """Close the env (if one was made)."""
        if self._env is not None:
            self._env.close()
            self._env = None


_WORKER_RUNNER: TrialRunner | None = None


def _start_worker(setup: TrialSetup, parent: int) -> None:
    global _WORKER_RUNNER
    become_worker(parent)  # exit with the parent; Ctrl-C is the parent's to handle
    _WORKER_RUNNER = TrialRunner(setup)
    atexit.register(_WORKER_RUNNER.close)  # spawned workers exit normally: atexit runs


def _run_in_worker(task: TrialTask) -> IndividualResult:
    if _WORKER_RUNNER is None:
        raise RuntimeError("worker process was not initialised with a TrialSetup")
    return _WORKER_RUNNER.run(task)


def _ignore_thread_error(args: threading.ExceptHookArgs) -> None:
    """A thread's exception after Ctrl-C stopped the pool: nothing to report."""
    del args


class TrialPool:
    """Evaluates a generation's tasks in this process (``workers == 1``) or in worker processes.

    Results come back in task order, so they do not depend on ``workers``. A context
    manager: leaving it shuts the workers down (closing their envs) or closes the env.

    Args:
        setup: Sent to every worker once.
        workers: Processes (1: run in this process).
    """

    def __init__(self, setup: TrialSetup, workers: int) -> None:
        self._runner: TrialRunner | None = None
        self._executor: ProcessPoolExecutor | None = None
        if workers > 1:
            self._executor = ProcessPoolExecutor(
                workers,
                mp_context=get_context("spawn"),
                initializer=_start_worker,
                initargs=(setup, os.getpid()),
            )
        else:
            self._runner = TrialRunner(setup)

    def imap(self, tasks: Sequence[TrialTask]) -> Iterator[IndividualResult]:
        """Run every task; yield the results in task order, each as soon as it is there."""
        if self._executor is not None:
            yield from self._executor.map(_run_in_worker, tasks)
            return
        assert self._runner is not None
        for task in tasks:
            yield self._runner.run(task)

    def map(self, tasks: Sequence[TrialTask]) -> list[IndividualResult]:
        """Run every task; results in task order."""
        return list(self.imap(tasks))

    def close(self) -> None:
        """Stop the workers (cancelling queued tasks) or close this process's env."""
        if self._executor is not None:
            self._executor.shutdown(cancel_futures=True)
        if self._runner is not None:
            self._runner.close()

    def __enter__(self) -> TrialPool:
        return self

    def __exit__(self, kind: type[BaseException] | None, *exc: object) -> None:
        if self._executor is not None and kind is not None and issubclass(kind, KeyboardInterrupt):
            # Ctrl-C: the workers ignore it (aibo_common.processes); stop them now, not after
            # their current trials. The executor keeps no public handle on its processes.
            # Its helper threads may then fail on the broken pipes; the process is ending
            # with the interrupt's own message, so their tracebacks would only mislead.
            threading.excepthook = _ignore_thread_error
            for process in list(getattr(self._executor, "_processes", {}).values()):
                process.terminate()
        self.close()
