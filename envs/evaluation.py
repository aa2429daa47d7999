"""The evaluation protocol every agent of this project is measured by.

One fixed set of held-out seeds, the registered env with its default settings (the
"absorbing" ending, 200-command time limit), deterministic policies, and the same
metrics for all: success rate, commands to the ball (over successful episodes), return.
Training never uses these seeds: learners train on seeds below ``EVAL_SEED_BASE``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

import envs
from aibo_common.progress import report_steps
from aibo_common.spec import EVAL_EPISODES, EVAL_SEED_BASE, MAX_EPISODE_STEPS

__all__ = [
    "EVAL_EPISODES",
    "EVAL_SEED_BASE",
    "EpisodeResult",
    "EvaluationResult",
    "Policy",
    "evaluate_policy",
    "evaluation_seeds",
    "mean_commands_with_failures",
    "run_episode",
    "run_episodes",
    "start_episode",
    "training_seed",
]

Policy = Callable[[NDArray[np.float32]], int]
"""A deterministic policy: observation ``[theta, d]`` -> command index.

A policy with memory (:class:`envs.memory.MemoryPolicy`, a recurrent SB3 model's
:class:`baselines.sb3.policy.RecurrentModelPolicy`) also has a ``reset()`` method, which
every episode runner calls before the episode's first observation
(:func:`start_episode`)."""


def start_episode(policy: Policy) -> None:
    """Tell ``policy`` an episode starts: call its ``reset()`` if it has one (a policy with memory)."""
    reset = getattr(policy, "reset", None)
    if callable(reset):
        reset()


def evaluation_seeds(n_episodes: int = EVAL_EPISODES) -> list[int]:
    """The held-out reset seeds of the first ``n_episodes`` evaluation episodes."""
    if n_episodes < 1:
        raise ValueError(f"n_episodes must be >= 1, got {n_episodes}")
    return [EVAL_SEED_BASE + index for index in range(n_episodes)]


def training_seed(seed: int, *key: int) -> int:
    """A training reset seed, below ``EVAL_SEED_BASE``, drawn from ``seed`` and a spawn key.

    ``SeedSequence(seed, spawn_key=key)``'s first 64-bit word modulo ``EVAL_SEED_BASE``:
    the fuzzy learner's trial and validation seeds and the SB3 agents' validation seeds.
    """
    state = np.random.SeedSequence(seed, spawn_key=key).generate_state(1, np.uint64)[0]
    # int() first: numpy 1.x promotes uint64 % int to float64, which rounds the draw.
    return int(state) % EVAL_SEED_BASE


def mean_commands_with_failures(commands_to_ball: Iterable[int | None]) -> float:
    r"""Mean commands to the ball, an episode that never reached it counted as the limit.

    .. math::

        \bar C = \frac{1}{K} \sum_{k=1}^{K} C_k, \qquad
        C_k = \begin{cases} T_k & \text{episode } k \text{ reached the ball in } T_k
        \text{ commands} \\ T_{\max} & \text{otherwise (None)} \end{cases}

    with :math:`T_{\max}` = :data:`aibo_common.spec.MAX_EPISODE_STEPS` (200): the fuzzy GA's speed
    fitness and the SB3 agents' best-snapshot score.
    """
    commands = [MAX_EPISODE_STEPS if c is None else c for c in commands_to_ball]
    return sum(commands) / len(commands)


@dataclass(frozen=True)
class EpisodeResult:
    """One evaluation episode.

    Attributes:
        seed: Its reset seed.
        success: Whether the ball filled ``goal_ball_pixels``.
        commands_to_ball: Commands until then (None if never).
        length: Commands in the episode.
        episode_return: Undiscounted sum of rewards.
        fell: Whether the robot fell.
    """

    seed: int
    success: bool
    commands_to_ball: int | None
    length: int
    episode_return: float
    fell: bool


@dataclass(frozen=True)
class EvaluationResult:
    """Summary of an evaluation over held-out seeds.

    Attributes:
        episodes: Per-episode results, in seed order.
    """

    episodes: tuple[EpisodeResult, ...] = field(default_factory=tuple)

    @property
    def success_rate(self) -> float:
        """Share of episodes that reached the ball."""
        return float(np.mean([e.success for e in self.episodes]))

    @property
    def commands_to_ball(self) -> NDArray[np.float64]:
        """Commands to the ball of the successful episodes."""
        return np.array([e.commands_to_ball for e in self.episodes if e.success], dtype=float)

    @property
    def mean_commands_to_ball(self) -> float:
        """Mean commands to the ball over successful episodes (NaN if none)."""
        values = self.commands_to_ball
        return float(values.mean()) if values.size else math.nan

    @property
    def std_commands_to_ball(self) -> float:
        """Standard deviation of the same (NaN if none)."""
        values = self.commands_to_ball
        return float(values.std()) if values.size else math.nan

    @property
    def mean_return(self) -> float:
        """Mean undiscounted return."""
        return float(np.mean([e.episode_return for e in self.episodes]))

    @property
    def falls(self) -> int:
        """Episodes in which the robot fell."""
        return sum(e.fell for e in self.episodes)

    def summary(self) -> dict[str, float]:
        """The headline figures as a flat dict."""
        return {
            "episodes": float(len(self.episodes)),
            "success_rate": self.success_rate,
            "mean_commands_to_ball": self.mean_commands_to_ball,
            "std_commands_to_ball": self.std_commands_to_ball,
            "mean_return": self.mean_return,
            "falls": float(self.falls),
        }

    def to_records(self) -> list[dict[str, Any]]:
        """Per-episode rows, e.g. for a CSV."""
        return [asdict(episode) for episode in self.episodes]


def run_episode(env: gym.Env[Any, Any], policy: Policy, seed: int) -> EpisodeResult:
    """Run one episode of ``policy`` from ``env.reset(seed=seed)`` (and :func:`start_episode`).

    Its env steps are reported as ``"eval"`` steps (:func:`aibo_common.progress.report_steps`).
    """
    observation, info = env.reset(seed=seed)
    start_episode(policy)
    total, length = 0.0, 0
    while True:
        observation, reward, terminated, truncated, info = env.step(policy(observation))
        total += float(reward)
        length += 1
        if terminated or truncated:
            break
    report_steps("eval", env.spec.id if env.spec is not None else type(env).__name__, length)
    steps = int(info["commands_to_success"])
    return EpisodeResult(
        seed=seed,
        success=bool(info["is_success"]),
        commands_to_ball=steps if steps >= 0 else None,
        length=length,
        episode_return=total,
        fell=bool(info["fell"]),
    )


def run_episodes(env: gym.Env[Any, Any], policy: Policy, seeds: Iterable[int]) -> EvaluationResult:
    """One episode of ``policy`` per seed on ``env`` (the caller's env, left open)."""
    return EvaluationResult(tuple(run_episode(env, policy, seed) for seed in seeds))


def evaluate_policy(
    policy: Policy,
    n_episodes: int = EVAL_EPISODES,
    seeds: Sequence[int] | None = None,
    env_kwargs: Mapping[str, Any] | None = None,
    env_id: str = envs.ENV_ID,
) -> EvaluationResult:
    """Evaluate a deterministic policy on the held-out seeds.

    Args:
        policy: Maps an observation to a command index.
        n_episodes: Number of evaluation episodes (ignored if ``seeds`` is given).
        seeds: Explicit reset seeds (default: ``evaluation_seeds(n_episodes)``).
        env_kwargs: Extra ``gym.make`` keyword arguments; the standard protocol uses none.
        env_id: The task (default ``AiboApproachBall-v0``; a suite's variant, ``envs.tasks``).
    """
    seed_list = list(seeds) if seeds is not None else evaluation_seeds(n_episodes)
    env = gym.make(env_id, **(env_kwargs or {}))
    try:
        return run_episodes(env, policy, seed_list)
    finally:
        env.close()
