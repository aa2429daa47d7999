r"""Keep the best snapshot of an SB3 run, chosen on validation episodes (training seeds).

A deep-RL agent's last snapshot is not its best: on this task the greedy policies of DQN
and PPO still swing at 30k env steps (docs/baselines.md). :class:`KeepBestOnValidation`
is an SB3 callback that, over the last part of training, scores the current policy every
``eval_freq`` env steps on ``n_episodes`` validation episodes and, when training ends,
loads the best snapshot's parameters back into the model. The fuzzy GA's final selection
does the same with its top individuals (:func:`fuzzy_agent.learner.validate`).

The score is the speed fitness of the fuzzy GA, the mean commands to the ball with a
failure counted as the episode limit :math:`T_{\max}` (:data:`aibo_common.spec.MAX_EPISODE_STEPS`):

.. math::

    \bar C = \frac{1}{K} \sum_{k=1}^{K} C_k, \qquad
    C_k = \begin{cases} T_k & \text{episode } k \text{ reached the ball in } T_k
    \text{ commands} \\ T_{\max} & \text{otherwise} \end{cases}

lowest wins; on a tie the later snapshot (trained longer). Validation episodes are reset
with training seeds (below :data:`aibo_common.spec.EVAL_SEED_BASE`, never a held-out one), the
same ones at every validation (common random numbers), drawn from the run's seed as the
fuzzy GA draws its validation seeds. Their env steps are counted
(:attr:`KeepBestOnValidation.env_steps`) and reported beside the training steps.

Use it from a hyperparameter file, in the RL Zoo's ``callback`` form (the RL Zoo
instantiates it too)::

    callback:
      - baselines.sb3.selection.KeepBestOnValidation:
          eval_freq: 2000
          n_episodes: 30
          start_fraction: 0.5
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from aibo_common.validation import check_float, check_int
from baselines.sb3.periodic import RolloutBoundaryCallback
from envs.evaluation import (
    EvaluationResult,
    mean_commands_with_failures,
    run_episodes,
    training_seed,
)

SPAWN_VALIDATION = 3
"""Spawn key of validation seeds, the fuzzy GA's (:mod:`fuzzy_agent.learner.trials`)."""


def validation_seeds(seed: int, n_episodes: int) -> list[int]:
    """``n_episodes`` distinct reset seeds below ``EVAL_SEED_BASE``, drawn from ``seed``.

    Seed ``k`` is :func:`envs.evaluation.training_seed` ``(seed, 3, k)``; repeats are skipped.
    """
    seeds: list[int] = []
    k = 0
    while len(seeds) < n_episodes:
        candidate = training_seed(seed, SPAWN_VALIDATION, k)
        k += 1
        if candidate not in seeds:
            seeds.append(candidate)
    return seeds


def validation_score(result: EvaluationResult) -> float:
    """The score: :func:`envs.evaluation.mean_commands_with_failures` of the episodes."""
    return mean_commands_with_failures(e.commands_to_ball for e in result.episodes)


@dataclass(frozen=True)
class ValidationPoint:
    """One validation of the current policy.

    Attributes:
        env_steps: Training env steps of this phase when it ran.
        score: :func:`validation_score` (lower is better).
        success_rate: Fraction of validation episodes that reached the ball.
        validation_env_steps: Env steps the validation episodes took.
    """

    env_steps: int
    score: float
    success_rate: float
    validation_env_steps: int


class KeepBestOnValidation(RolloutBoundaryCallback):
    """Validate the policy during training; end training with the best snapshot's parameters.

    Validates at the first rollout boundary at or after ``start_fraction`` of this
    ``learn()`` call's steps, then every ``eval_freq`` env steps (counted over all
    training envs) and at the end of training. The validation env is a fresh
    ``gym.make`` of the first training env's id and kwargs; the policy sees the
    observation the training wrappers give it (:func:`baselines.sb3.policy.make_policy`).
    """

    def __init__(
        self,
        eval_freq: int = 2000,
        n_episodes: int = 30,
        start_fraction: float = 0.5,
        seed: int | None = None,
        verbose: int = 0,
    ) -> None:
        """Set up the callback.

        Args:
            eval_freq: Env steps between validations (>= 1).
            n_episodes: Validation episodes per validation (>= 1).
            start_fraction: Validate from this fraction of the training steps on, in
                ``[0, 1]`` (1: the final snapshot only, so nothing is selected).
            seed: Seed of the validation seeds (default: the model's ``seed``, else 0).
            verbose: 1: print one line per validation.

        Raises:
            TypeError: For a count that is not an integer (naming it).
            ValueError: For a count below 1 or a fraction outside ``[0, 1]`` (naming it).
        """
        super().__init__(period=check_int("eval_freq", eval_freq, low=1), verbose=verbose)
        self.n_episodes = check_int("n_episodes", n_episodes, low=1)
        self.start_fraction = check_float("start_fraction", start_fraction, low=0.0, high=1.0)
        self.seed = seed
        self.points: list[ValidationPoint] = []
        self.best: ValidationPoint | None = None
        self._best_parameters: dict[str, Any] | None = None
        self._env: gym.Env[Any, Any] | None = None
        self._env_kwargs: dict[str, Any] = {}
        self._seeds: list[int] = []

    @property
    def env_steps(self) -> int:
        """Env steps of all validation episodes so far."""
        return sum(point.validation_env_steps for point in self.points)

    def summary(self) -> dict[str, Any]:
        """What the selection did, as JSON-able data (for ``run.json``)."""
        return {
            "chosen_env_steps": None if self.best is None else self.best.env_steps,
            "validation_env_steps": self.env_steps,
            "seeds": list(self._seeds),
            "points": [asdict(point) for point in self.points],
        }

    def _on_training_start(self) -> None:
        spec = self.training_env.get_attr("spec", indices=[0])[0]
        self._env_kwargs = dict(spec.kwargs)
        self._env = gym.make(spec.id, **self._env_kwargs)
        seed = self.seed if self.seed is not None else (self.model.seed or 0)
        self._seeds = validation_seeds(int(seed), self.n_episodes)
        self.step_offset = self.num_timesteps
        total = self.model._total_timesteps - self.step_offset  # this learn() call's steps
        self.schedule(
            int(np.ceil(self.start_fraction * total)) if self.start_fraction < 1 else total
        )

    def consider(self, point: ValidationPoint) -> bool:
        """Record a validation; True if it is the new best (lower score; a tie: the later)."""
        self.points.append(point)
        if self.best is None or point.score <= self.best.score:
            self.best = point
            return True
        return False

    def act(self) -> None:
        """Validate the current policy; keep its parameters if it is the best so far."""
        from baselines.sb3.policy import make_policy

        assert self._env is not None
        started = time.perf_counter()
        policy = make_policy(self.model, self._env_kwargs)
        result = run_episodes(self._env, policy, self._seeds)
        point = ValidationPoint(
            env_steps=self.steps,
            score=validation_score(result),
            success_rate=result.success_rate,
            validation_env_steps=sum(e.length for e in result.episodes),
        )
        if self.consider(point):
            self._best_parameters = {
                key: value.detach().clone() for key, value in self.model.policy.state_dict().items()
            }
        if self.verbose >= 1 and self.best is not None:
            print(
                f"[validation] steps {point.env_steps:>7d}  success {point.success_rate:6.1%}"
                f"  score {point.score:6.2f}  best at {self.best.env_steps}"
                f"  ({time.perf_counter() - started:.1f} s)",
                flush=True,
            )

    def _on_training_end(self) -> None:
        super()._on_training_end()  # validates the last snapshot unless it just did
        assert self.best is not None and self._best_parameters is not None
        self.model.policy.load_state_dict(self._best_parameters)
        if self._env is not None:
            self._env.close()
            self._env = None
