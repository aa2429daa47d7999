"""The checks of each assignment (``a1`` .. ``a4``), run by :mod:`course.grade`.

Each module defines ``ASSIGNMENT``, a :class:`course.grading.Assignment`. The helpers here
are shared by several assignments: they turn what a submission sent (data) back into
objects the grader checks, and evaluate those in the grader's own process.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from aibo_common.spec import COMMAND_NAMES
from course.evaluation import evaluate_locked
from course.grading import CheckFailed, Context
from envs.evaluation import EvaluationResult
from fuzzy_agent import FuzzyActor, FuzzyCritic, as_policy
from fuzzy_agent.io import ACTOR_FORMAT, CRITIC_FORMAT, from_dict

MAX_SETS = 32
"""Most fuzzy sets per input the grader accepts in a submitted controller."""


def evaluate(
    context: Context,
    policy: Callable[[NDArray[np.float32]], Any],
    name: str,
    env_kwargs: dict[str, Any] | None = None,
) -> EvaluationResult:
    """Evaluate ``policy`` (the grader's own) in the locked env on the grader's seeds.

    The evaluation is noted for its results file (and a replay).
    """
    result = evaluate_locked(policy, context.seeds, env_kwargs, verbose=False)
    context.record(result, name, env_kwargs, policy)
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


def controller_from(data: Any, what: str, expected_format: str) -> FuzzyActor | FuzzyCritic:
    """Rebuild a controller a submission sent as ``fuzzy_agent.io`` JSON, validating it.

    Raises:
        CheckFailed: If it is not a valid controller of the expected kind (the message
            says what is wrong), or has more than :data:`MAX_SETS` sets per input.
    """
    inputs = data.get("inputs") if isinstance(data, dict) else None
    if isinstance(inputs, list):
        for variable in inputs:
            sets = variable.get("sets") if isinstance(variable, dict) else None
            if isinstance(sets, list) and len(sets) > MAX_SETS:
                raise CheckFailed(f"{what} has {len(sets)} sets on an input, at most {MAX_SETS}")
    try:
        return from_dict(data, expected_format)
    except (ValueError, TypeError, OverflowError, IndexError) as error:
        raise CheckFailed(f"{what} is not a valid controller: {error}") from None


def actor_from(data: Any, what: str) -> FuzzyActor:
    """Check that ``data`` is a fuzzy actor for the env: its inputs, the five commands.

    Raises:
        CheckFailed: Saying what is wrong.
    """
    actor = controller_from(data, what, ACTOR_FORMAT)
    assert isinstance(actor, FuzzyActor)
    if tuple(actor.output.names) != COMMAND_NAMES:
        raise CheckFailed(
            f"{what}'s command singletons must be the env's commands in order "
            f"{list(COMMAND_NAMES)}, got {list(actor.output.names)}"
        )
    try:
        command = as_policy(actor)(np.zeros(2, dtype=np.float32))
    except (ValueError, IndexError) as error:
        raise CheckFailed(f"{what} cannot read the observation: {error}") from None
    if not isinstance(command, int):
        raise CheckFailed(f"{what} does not give an integer command")
    return actor


def critic_from(data: Any, what: str) -> FuzzyCritic:
    """Check that ``data`` is a fuzzy critic with finite consequents.

    Raises:
        CheckFailed: Saying what is wrong.
    """
    critic = controller_from(data, what, CRITIC_FORMAT)
    assert isinstance(critic, FuzzyCritic)
    if not np.all(np.isfinite(critic.consequents)):
        raise CheckFailed(f"{what} has non-finite consequents")
    return critic


def json_file(context: Context, name: str, limit: int = 2**20) -> Any:
    """A JSON file of the submission, parsed (no NaN, no infinities).

    Raises:
        CheckFailed: If it is missing, too large, or not such JSON.
    """
    from course.sandbox import parse_answer

    data = context.read(name, limit)
    try:
        return parse_answer(data)
    except ValueError as error:
        raise CheckFailed(f"{name}: {error}") from None


def as_json(value: Any) -> Any:
    """``value`` (NumPy arrays and scalars inside) as plain JSON data for a request."""
    return json.loads(json.dumps(value, default=lambda v: np.asarray(v).tolist()))
