"""The checks of each assignment (``a1`` .. ``a4``), run by :mod:`course.grade`.

Each module defines ``ASSIGNMENT``, a :class:`course.grade.Assignment`. The helpers here
are shared by several assignments.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from course.evaluation import evaluate_locked
from course.grading import CheckFailed, Context
from envs.evaluation import EvaluationResult
from fuzzy_agent import FuzzyActor, as_policy


def evaluate(
    context: Context,
    policy: Callable[[NDArray[np.float32]], Any],
    name: str,
    env_kwargs: dict[str, Any] | None = None,
) -> EvaluationResult:
    """Evaluate ``policy`` in the locked env on the grader's seeds and write its results file."""
    result = evaluate_locked(policy, context.seeds, env_kwargs)
    context.record(result, name, env_kwargs)
    return result


def describe(result: EvaluationResult) -> str:
    """``"success 96.0 % (48/50), 25.3 commands to the ball, 0 falls"``."""
    n = len(result.episodes)
    wins = sum(e.success for e in result.episodes)
    commands = result.mean_commands_to_ball
    speed = "never reached" if math.isnan(commands) else f"{commands:.1f} commands to the ball"
    return f"success {100 * result.success_rate:.1f} % ({wins}/{n}), {speed}, {result.falls} falls"


def board(result: EvaluationResult) -> dict[str, float]:
    """The figures a passed evaluation puts on Gradescope's leaderboard."""
    return {"success rate": result.success_rate, "commands to ball": result.mean_commands_to_ball}


def actor_from(value: object, what: str) -> FuzzyActor:
    """Check that ``value`` is a :class:`FuzzyActor` that gives a command for an observation."""
    if not isinstance(value, FuzzyActor):
        raise CheckFailed(f"{what} must be a fuzzy_agent.FuzzyActor, got {type(value).__name__}")
    command = as_policy(value)(np.zeros(2, dtype=np.float32))
    if not isinstance(command, int):
        raise CheckFailed(f"{what} does not give an integer command")
    return value
