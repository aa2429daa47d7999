"""The held-out evaluation protocol on the twin, for many policies in one batch.

``evaluate_batched([p1, p2, ...], seeds)`` runs every policy on every seed at once (one
twin batch of ``len(policies) * len(seeds)`` envs) and returns, per policy, the same
:class:`envs.evaluation.EvaluationResult` that :func:`envs.evaluation.evaluate_policy`
gives on the MuJoCo env: a GA generation's fitness in one call. A batch policy maps
``(m, 2)`` observations to ``(m,)`` commands, e.g. ``FuzzyActor.command_batch``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from aibo_common.spec import EVAL_EPISODES, MAX_EPISODE_STEPS
from envs.evaluation import EpisodeResult, EvaluationResult, evaluation_seeds
from envs.kinematic.vector_env import AiboApproachBallKinematicVectorEnv

BatchPolicy = Callable[[NDArray[np.float32]], Any]
"""Observations ``(m, 2)`` -> commands ``(m,)``."""


def evaluate_batched(
    policies: Sequence[BatchPolicy],
    seeds: Sequence[int] | None = None,
    env_kwargs: dict[str, Any] | None = None,
    max_episode_steps: int = MAX_EPISODE_STEPS,
) -> list[EvaluationResult]:
    """One episode per (policy, seed), all stepped together on the twin.

    Args:
        policies: Batch policies.
        seeds: Reset seeds (default: the first ``EVAL_EPISODES`` held-out seeds).
        env_kwargs: Twin kwargs (the standard protocol uses none).
        max_episode_steps: The time limit.

    Returns:
        One result per policy, episodes in seed order.
    """
    seed_list = list(seeds) if seeds is not None else evaluation_seeds(EVAL_EPISODES)
    n_seeds = len(seed_list)
    vec = AiboApproachBallKinematicVectorEnv(
        num_envs=len(policies) * n_seeds, max_episode_steps=max_episode_steps, **(env_kwargs or {})
    )
    obs, _ = vec.reset(seed=seed_list * len(policies))
    batch = vec.batch
    running = np.ones(vec.num_envs, dtype=bool)
    returns = np.zeros(vec.num_envs)
    lengths = np.zeros(vec.num_envs, dtype=np.int64)
    actions = np.zeros(vec.num_envs, dtype=np.int64)
    while running.any():
        for p, policy in enumerate(policies):
            rows = slice(p * n_seeds, (p + 1) * n_seeds)
            actions[rows] = np.asarray(policy(obs[rows]), dtype=np.int64)
        batch.step(actions, running)  # finished episodes stay frozen (no autoreset)
        obs = batch.observations()
        returns += np.where(running, batch.reward_ball_size + batch.reward_terminal_bonus, 0.0)
        lengths += running
        running &= ~batch.terminated() & (batch.commands < max_episode_steps)
    results = []
    for p in range(len(policies)):
        episodes = []
        for k, seed in enumerate(seed_list):
            i = p * n_seeds + k
            steps = int(batch.commands_to_success[i])
            episodes.append(
                EpisodeResult(
                    seed=seed,
                    success=steps >= 0,
                    commands_to_ball=steps if steps >= 0 else None,
                    length=int(lengths[i]),
                    episode_return=float(returns[i]),
                    fell=bool(batch.fell[i]),
                )
            )
        results.append(EvaluationResult(tuple(episodes)))
    return results
