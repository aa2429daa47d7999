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
from fuzzy_agent import FuzzyActor, as_policy, handcrafted_actor

PASS_SUCCESS = 0.9
"""Share of the grader's episodes the controller must reach the ball in."""
REWARD_SEED = 7
"""Reset seed of the episode on which the reward function is checked."""
REWARD_STEPS = 60
"""Commands of that episode (random commands, so the ball is seen at many sizes)."""


def check_reward(context: Context) -> str:
    """``reward_from_observation`` equals the env's ``info["reward_ball_size"]`` at every step.

    The grader plays the episode (random commands) in its own env, then sends the
    observations to the submission and compares its rewards with what the env paid.
    """
    env = gym.make(envs.ENV_ID)
    rng = np.random.default_rng(REWARD_SEED)
    observations, paid = [], []
    try:
        observation, _ = env.reset(seed=REWARD_SEED)
        for _ in range(REWARD_STEPS):
            observation, _, terminated, truncated, info = env.step(int(rng.integers(N_COMMANDS)))
            observations.append(observation.tolist())
            paid.append(float(info["reward_ball_size"]))
            if terminated or truncated:
                observation, _ = env.reset()
    finally:
        env.close()
    got = context.call("rewards", observations=observations)
    if not isinstance(got, list) or len(got) != len(paid):
        raise CheckFailed(f"expected {len(paid)} rewards back, got {str(got)[:80]}")
    for step, (value, expected, observation) in enumerate(zip(got, paid, observations), 1):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise CheckFailed(f"step {step}: reward_from_observation gave {value!r}")
        if not np.isclose(value, expected, rtol=1e-6, atol=1e-9):
            raise CheckFailed(
                f"step {step}: observation {observation} gives reward {value!r}, the env "
                f"paid {expected!r} (info['reward_ball_size'])"
            )
    return f"matches the env's ball-size reward on {REWARD_STEPS} steps"


def _student_actor(context: Context) -> FuzzyActor:
    return actor_from(context.call("make_actor"), "make_actor()")


def check_actor(context: Context) -> str:
    """``make_actor()`` returns a fuzzy actor of the student's own."""
    actor = _student_actor(context)
    if actor == handcrafted_actor():
        raise CheckFailed(
            "make_actor() returns the shipped handcrafted controller; write your own rules "
            "and membership functions"
        )
    return f"a fuzzy actor with {actor.n_rules} rules on inputs {[v.name for v in actor.inputs]}"


def check_success(context: Context) -> tuple[str, dict[str, float]]:
    """The controller reaches the ball in at least :data:`PASS_SUCCESS` of the episodes.

    The actor comes back as JSON; the grader rebuilds it and evaluates that, so no code
    of the submission runs during the evaluation.
    """
    actor = _student_actor(context)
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
        Check(f"success >= {100 * PASS_SUCCESS:.0f} % on the grader's seeds", 7, 60, check_success),
    ),
    default_episodes=50,
    standard_env_kwargs={"policy": {}},
)
