"""Assignment 1: meet the env and write a fuzzy controller by hand.

Submission: ``submission.py`` with ``reward_from_observation(observation) -> float`` and
``make_actor() -> FuzzyActor``. Pass mark: success on at least :data:`PASS_SUCCESS` of
the grader's episodes.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

import envs
from aibo_common.spec import N_COMMANDS
from course.checks import actor_from, board, describe, evaluate
from course.grading import Assignment, Check, CheckFailed, Context
from fuzzy_agent import as_policy, handcrafted_actor

PASS_SUCCESS = 0.9
"""Share of the grader's episodes the controller must reach the ball in."""
REWARD_SEED = 7
"""Reset seed of the episode on which the reward function is checked."""
REWARD_STEPS = 60
"""Commands of that episode (random commands, so the ball is seen at many sizes)."""


def check_reward(context: Context) -> str:
    """``reward_from_observation`` equals the env's ``info["reward_ball_size"]`` at every step."""
    reward_from_observation = context.function("reward_from_observation")
    env = gym.make(envs.ENV_ID)
    rng = np.random.default_rng(REWARD_SEED)
    try:
        observation, _ = env.reset(seed=REWARD_SEED)
        for step in range(REWARD_STEPS):
            observation, _, terminated, truncated, info = env.step(int(rng.integers(N_COMMANDS)))
            got = float(reward_from_observation(observation.copy()))
            expected = float(info["reward_ball_size"])
            if not np.isclose(got, expected, rtol=1e-6, atol=1e-9):
                raise CheckFailed(
                    f"step {step + 1}: observation {observation.tolist()} gives reward "
                    f"{got!r}, the env paid {expected!r} (info['reward_ball_size'])"
                )
            if terminated or truncated:
                observation, _ = env.reset()
    finally:
        env.close()
    return f"matches the env's ball-size reward on {REWARD_STEPS} steps"


def check_actor(context: Context) -> str:
    """``make_actor()`` returns a fuzzy actor of the student's own."""
    actor = actor_from(context.function("make_actor")(), "make_actor()")
    if actor == handcrafted_actor():
        raise CheckFailed(
            "make_actor() returns the shipped handcrafted controller; write your own rules "
            "and membership functions"
        )
    return f"a fuzzy actor with {actor.n_rules} rules on inputs {[v.name for v in actor.inputs]}"


def check_success(context: Context) -> tuple[str, dict[str, float]]:
    """The controller reaches the ball in at least :data:`PASS_SUCCESS` of the episodes."""
    actor = actor_from(context.function("make_actor")(), "make_actor()")
    result = evaluate(context, as_policy(actor), "policy")
    verdict = describe(result)
    if result.success_rate < PASS_SUCCESS:
        raise CheckFailed(f"{verdict}; the pass mark is {100 * PASS_SUCCESS:.0f} % success")
    return verdict, board(result)


ASSIGNMENT = Assignment(
    id="a1",
    title="Meet the env and write a fuzzy controller by hand",
    checks=(
        Check("reward from the observation", 2, 60, check_reward),
        Check("make_actor() builds your own fuzzy controller", 1, 30, check_actor),
        Check(
            f"success >= {100 * PASS_SUCCESS:.0f} % on the grader's seeds", 7, 600, check_success
        ),
    ),
    default_episodes=50,
)
