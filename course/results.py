"""The grader's machine-readable outputs: a results file per evaluation and Gradescope's JSON.

**Results file** (Hugging Face Deep RL course style, ``results.json`` beside a model), one
JSON object, format :data:`RESULTS_FORMAT` version :data:`RESULTS_VERSION`:

=========================  ==========================================================
key                        meaning
=========================  ==========================================================
``format``, ``version``    :data:`RESULTS_FORMAT`, :data:`RESULTS_VERSION`
``name``                   who or what was evaluated (a student, an agent)
``assignment``             ``"a1"`` .. ``"a4"``, or ``null`` outside the course
``env_id``                 ``"AiboApproachBall-v0"``
``env_version``            the registered version (``0``)
``env_kwargs``             ``gym.make`` keyword arguments of the evaluation (``{}``)
``package``                ``"aibo-approach-ball"``
``package_version``        its installed version
``seeds_sha256``           :func:`course.evaluation.seeds_hash` of the seeds used
``n_evaluation_episodes``  episodes
``deterministic``          whether the policy was deterministic (always ``true`` here)
``mean_reward``            mean undiscounted return
``std_reward``             its standard deviation
``success_rate``           share of episodes that reached the ball, in [0, 1]
``mean_commands``          mean commands to the ball over successful episodes (``null``
                           if none)
``std_commands``           their standard deviation (``null`` if none)
``falls``                  episodes in which the robot fell
``eval_datetime``          ISO 8601 time of the evaluation (UTC)
=========================  ==========================================================

**Gradescope** ``results.json``: ``{"score", "execution_time", "output", "tests": [{"name",
"score", "max_score", "status", "output"}], "leaderboard": [{"name", "value", "order"}]}``,
the autograder specification's keys.
"""

from __future__ import annotations

import datetime
import json
import math
import os
from importlib import metadata
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import envs
from aibo_common.files import write_text_atomic
from envs.evaluation import EvaluationResult

__all__ = [
    "PACKAGE",
    "RESULTS_FORMAT",
    "RESULTS_VERSION",
    "env_version",
    "load_results",
    "make_results",
    "package_version",
    "results_problems",
    "write_results",
]

RESULTS_FORMAT = "aibo-approach-ball.results"
"""The ``format`` value of a results file."""
RESULTS_VERSION = 1
"""The ``version`` of the results-file layout."""
PACKAGE = "aibo-approach-ball"
"""The distribution whose version results files record."""

_REQUIRED: dict[str, type | tuple[type, ...]] = {
    "format": str,
    "version": int,
    "name": str,
    "env_id": str,
    "env_version": int,
    "env_kwargs": dict,
    "package": str,
    "package_version": str,
    "seeds_sha256": str,
    "n_evaluation_episodes": int,
    "deterministic": bool,
    "mean_reward": (int, float),
    "std_reward": (int, float),
    "success_rate": (int, float),
    "falls": int,
    "eval_datetime": str,
}
_NULLABLE: dict[str, type | tuple[type, ...]] = {
    "assignment": str,
    "mean_commands": (int, float),
    "std_commands": (int, float),
}


def package_version() -> str:
    """The installed version of :data:`PACKAGE` (``"0+unknown"`` when run from a bare checkout)."""
    try:
        return metadata.version(PACKAGE)
    except metadata.PackageNotFoundError:
        return "0+unknown"


def env_version() -> int:
    """The registered version of ``AiboApproachBall-v0`` (the ``v0``)."""
    version = gym.spec(envs.ENV_ID).version
    return int(version) if version is not None else 0


def _finite_or_none(value: float) -> float | None:
    return None if math.isnan(value) else float(value)


def make_results(
    result: EvaluationResult,
    *,
    name: str,
    seeds_sha256: str,
    assignment: str | None = None,
    env_kwargs: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Build a results record (see the module docstring) from an evaluation.

    Args:
        result: The evaluation's episodes.
        name: Who or what was evaluated.
        seeds_sha256: :func:`course.evaluation.seeds_hash` of the seeds used.
        assignment: The assignment (``"a1"`` ..), if any.
        env_kwargs: The evaluation's ``gym.make`` keyword arguments.

    Returns:
        A JSON-ready dict that passes :func:`results_problems`.
    """
    returns = np.array([e.episode_return for e in result.episodes], dtype=float)
    return {
        "format": RESULTS_FORMAT,
        "version": RESULTS_VERSION,
        "name": name,
        "assignment": assignment,
        "env_id": envs.ENV_ID,
        "env_version": env_version(),
        "env_kwargs": dict(env_kwargs or {}),
        "package": PACKAGE,
        "package_version": package_version(),
        "seeds_sha256": seeds_sha256,
        "n_evaluation_episodes": len(result.episodes),
        "deterministic": True,
        "mean_reward": float(returns.mean()),
        "std_reward": float(returns.std()),
        "success_rate": result.success_rate,
        "mean_commands": _finite_or_none(result.mean_commands_to_ball),
        "std_commands": _finite_or_none(result.std_commands_to_ball),
        "falls": result.falls,
        "eval_datetime": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
    }


def results_problems(record: Any) -> list[str]:
    """Say what is wrong with a results record (an empty list when it is valid).

    Args:
        record: A parsed results file.

    Returns:
        One sentence per problem: a missing key, a wrong type, a value out of range.
    """
    if not isinstance(record, dict):
        return [f"a results file holds one JSON object, got {type(record).__name__}"]
    if record.get("format") != RESULTS_FORMAT:
        return [f"'format' must be {RESULTS_FORMAT!r}, got {record.get('format')!r}"]
    problems = []
    for key, kind in {**_REQUIRED, **_NULLABLE}.items():
        if key not in record:
            problems.append(f"missing key {key!r}")
            continue
        value = record[key]
        if key in _NULLABLE and value is None:
            continue
        # bool is an int in Python: keep it out of the numeric fields.
        if not isinstance(value, kind) or (isinstance(value, bool) and kind is not bool):
            problems.append(f"{key!r} must be {_type_name(kind)}, got {value!r}")
    if problems:
        return problems
    if record["version"] != RESULTS_VERSION:
        problems.append(f"'version' {record['version']} is not supported (only {RESULTS_VERSION})")
    if not 0.0 <= record["success_rate"] <= 1.0:
        problems.append(f"'success_rate' must be in [0, 1], got {record['success_rate']}")
    if record["n_evaluation_episodes"] < 1:
        problems.append(
            f"'n_evaluation_episodes' must be >= 1, got {record['n_evaluation_episodes']}"
        )
    if len(record["seeds_sha256"]) != 64:
        problems.append(f"'seeds_sha256' must be 64 hex digits, got {record['seeds_sha256']!r}")
    return problems


def _type_name(kind: type | tuple[type, ...]) -> str:
    kinds = kind if isinstance(kind, tuple) else (kind,)
    return " or ".join(k.__name__ for k in kinds) + (
        " or null" if kind in _NULLABLE.values() else ""
    )


def write_results(record: dict[str, Any], path: str | os.PathLike[str]) -> Path:
    """Validate ``record`` and write it atomically as indented JSON.

    Raises:
        ValueError: If the record is not valid (the message lists every problem).
    """
    problems = results_problems(record)
    if problems:
        raise ValueError("not a valid results record: " + "; ".join(problems))
    return write_text_atomic(path, json.dumps(record, indent=2) + "\n")


def load_results(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read and validate a results file.

    Raises:
        ValueError: If it is not JSON or not a valid record (naming the file and the problems).
    """
    try:
        record = json.loads(Path(path).read_text())
    except json.JSONDecodeError as error:
        raise ValueError(f"{path}: not JSON ({error})") from None
    problems = results_problems(record)
    if problems:
        raise ValueError(f"{path}: not a valid results file: " + "; ".join(problems))
    return dict(record)
