"""The grader's machine-readable outputs: a results file per evaluation and Gradescope's JSON.

**Results file** (Hugging Face Deep RL course style, ``results.json`` beside a model), one
JSON object, format :data:`RESULTS_FORMAT` version :data:`RESULTS_VERSION`:

=========================  ==========================================================
key                        meaning
=========================  ==========================================================
``format``, ``version``    :data:`RESULTS_FORMAT`, :data:`RESULTS_VERSION`
``name``                   who or what was evaluated (a student, an agent)
``assignment``             ``"a1"`` .. ``"a4"``, or ``null`` outside the course
``evaluation``             which evaluation of the assignment (``"policy"``,
                           ``"absorbing"``, ``"terminate"``, ``"continue"``)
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
``sandbox``                where the submission ran (``"bubblewrap"`` or ``"none"``)
``replay_sha256``          SHA-256 of the replay GIF beside the file, or ``null``
``signature``              HMAC-SHA256 under the teacher's key (:mod:`course.signing`),
                           or ``null`` when graded without one
=========================  ==========================================================

:func:`load_results` reads a file back fully validated: JSON without NaN, infinities or
repeated keys, every key of the right type, every figure finite and possible (a success
rate that is a whole number of episodes, commands to the ball within an episode, falls
no more than episodes, commands present exactly when an episode succeeded); a problem is
one line naming the file and the field.

**Gradescope** ``results.json``: ``{"score", "execution_time", "output",
"stdout_visibility", "tests": [{"name", "score", "max_score", "status", "output"}],
"leaderboard": [{"name", "value", "order"}]}``, the autograder specification's keys.
"""

from __future__ import annotations

import datetime
import json
import math
import os
import re
import stat
from importlib import metadata
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import envs
from aibo_common.files import write_text_atomic
from aibo_common.spec import MAX_EPISODE_STEPS
from envs.evaluation import EvaluationResult

__all__ = [
    "MAX_RESULTS_BYTES",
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
RESULTS_VERSION = 2
"""The ``version`` of the results-file layout."""
PACKAGE = "aibo-approach-ball"
"""The distribution whose version results files record."""
MAX_RESULTS_BYTES = 2**16
"""Largest results file :func:`load_results` reads."""
MAX_EPISODES = 100_000
"""Most evaluation episodes a results file may claim."""

_REQUIRED: dict[str, type | tuple[type, ...]] = {
    "format": str,
    "version": int,
    "name": str,
    "evaluation": str,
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
    "sandbox": str,
}
_NULLABLE: dict[str, type | tuple[type, ...]] = {
    "assignment": str,
    "mean_commands": (int, float),
    "std_commands": (int, float),
    "replay_sha256": str,
    "signature": str,
}
_HEX64 = re.compile(r"[0-9a-f]{64}")
_SANDBOXES = ("bubblewrap", "none")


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
    evaluation: str = "policy",
    env_kwargs: dict[str, Any] | None = None,
    sandbox: str = "bubblewrap",
    replay_sha256: str | None = None,
    key: bytes | None = None,
) -> dict[str, Any]:
    """Build a results record (see the module docstring) from an evaluation.

    Args:
        result: The evaluation's episodes.
        name: Who or what was evaluated.
        seeds_sha256: :func:`course.evaluation.seeds_hash` of the seeds used.
        assignment: The assignment (``"a1"`` ..), if any.
        evaluation: Which of the assignment's evaluations.
        env_kwargs: The evaluation's ``gym.make`` keyword arguments.
        sandbox: Where the evaluated submission ran.
        replay_sha256: SHA-256 of its replay GIF, if one was made.
        key: The teacher's key: sign the record (:func:`course.signing.sign`).

    Returns:
        A JSON-ready dict that passes :func:`results_problems`.
    """
    from course.signing import sign

    returns = np.array([e.episode_return for e in result.episodes], dtype=float)
    record = {
        "format": RESULTS_FORMAT,
        "version": RESULTS_VERSION,
        "name": name,
        "assignment": assignment,
        "evaluation": evaluation,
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
        "sandbox": sandbox,
        "replay_sha256": replay_sha256,
        "signature": None,
    }
    return sign(record, key) if key is not None else record


def _type_problems(record: dict[str, Any]) -> list[str]:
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
            problems.append(f"{key!r} must be {_type_name(key, kind)}, got {value!r}"[:200])
    unknown = sorted(set(record) - set(_REQUIRED) - set(_NULLABLE))
    if unknown:
        problems.append(f"unknown keys {unknown[:5]}")
    return problems


def _range_problems(record: dict[str, Any]) -> list[str]:
    problems = []
    n = record["n_evaluation_episodes"]
    if record["version"] != RESULTS_VERSION:
        problems.append(f"'version' {record['version']} is not supported (only {RESULTS_VERSION})")
    if not 1 <= n <= MAX_EPISODES:
        problems.append(f"'n_evaluation_episodes' must be in [1, {MAX_EPISODES}], got {n}")
    for key in ("mean_reward", "std_reward", "success_rate", "mean_commands", "std_commands"):
        value = record[key]
        if value is not None and not math.isfinite(value):
            problems.append(f"{key!r} must be finite, got {value}")
    if problems:
        return problems
    rate = record["success_rate"]
    if not 0.0 <= rate <= 1.0:
        problems.append(f"'success_rate' must be in [0, 1], got {rate}")
    elif abs(rate * n - round(rate * n)) > 1e-6:
        problems.append(f"'success_rate' {rate} is not a whole number of {n} episodes")
    if record["std_reward"] < 0:
        problems.append(f"'std_reward' must be >= 0, got {record['std_reward']}")
    if not 0 <= record["falls"] <= n:
        problems.append(f"'falls' must be in [0, {n}], got {record['falls']}")
    commands, spread = record["mean_commands"], record["std_commands"]
    if (commands is None) != (rate == 0) or (commands is None) != (spread is None):
        problems.append(
            "'mean_commands' and 'std_commands' must be null exactly when no episode succeeded"
        )
    elif commands is not None and not 1 <= commands <= MAX_EPISODE_STEPS:
        problems.append(f"'mean_commands' must be in [1, {MAX_EPISODE_STEPS}], got {commands}")
    elif spread is not None and not 0 <= spread <= MAX_EPISODE_STEPS:
        problems.append(f"'std_commands' must be in [0, {MAX_EPISODE_STEPS}], got {spread}")
    return problems


def _meaning_problems(record: dict[str, Any]) -> list[str]:
    problems = []
    for key in ("seeds_sha256", "replay_sha256", "signature"):
        value = record[key]
        if value is not None and not _HEX64.fullmatch(value):
            problems.append(f"{key!r} must be 64 hex digits, got {value!r}"[:200])
    if not 0 < len(record["name"]) <= 200:
        problems.append(f"'name' must have 1 to 200 characters, got {len(record['name'])}")
    if not record["evaluation"] or len(record["evaluation"]) > 64:
        problems.append(f"'evaluation' must have 1 to 64 characters, got {record['evaluation']!r}")
    if record["sandbox"] not in _SANDBOXES:
        problems.append(f"'sandbox' must be one of {_SANDBOXES}, got {record['sandbox']!r}")
    if record["env_version"] < 0:
        problems.append(f"'env_version' must be >= 0, got {record['env_version']}")
    for key, value in record["env_kwargs"].items():
        if not isinstance(value, (str, int, float, bool)) or value != value:
            problems.append(f"'env_kwargs' value of {key!r} must be a plain JSON scalar")
    try:
        moment = datetime.datetime.fromisoformat(record["eval_datetime"])
    except ValueError:
        problems.append(f"'eval_datetime' is not an ISO 8601 time: {record['eval_datetime']!r}")
    else:
        if moment.tzinfo is None:
            problems.append("'eval_datetime' must carry its time zone")
    return problems


def results_problems(record: Any) -> list[str]:
    """Say what is wrong with a results record (an empty list when it is valid).

    Args:
        record: A parsed results file.

    Returns:
        One sentence per problem: a missing or unknown key, a wrong type, a value that is
        out of range, not finite, or impossible given the others.
    """
    if not isinstance(record, dict):
        return [f"a results file holds one JSON object, got {type(record).__name__}"]
    if record.get("format") != RESULTS_FORMAT:
        return [f"'format' must be {RESULTS_FORMAT!r}, got {record.get('format')!r}"[:200]]
    problems = _type_problems(record)
    if problems:
        return problems
    return _range_problems(record) + _meaning_problems(record)


def _type_name(key: str, kind: type | tuple[type, ...]) -> str:
    kinds = kind if isinstance(kind, tuple) else (kind,)
    return " or ".join(k.__name__ for k in kinds) + (" or null" if key in _NULLABLE else "")


def write_results(record: dict[str, Any], path: str | os.PathLike[str]) -> Path:
    """Validate ``record`` and write it atomically as indented JSON.

    Raises:
        ValueError: If the record is not valid (the message lists every problem).
    """
    problems = results_problems(record)
    if problems:
        raise ValueError("not a valid results record: " + "; ".join(problems))
    return write_text_atomic(path, json.dumps(record, indent=2, allow_nan=False) + "\n")


def _no_constants(name: str) -> Any:
    raise ValueError(f"{name} is not a number results files may hold")


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    keys = [key for key, _ in pairs]
    repeated = sorted({key for key in keys if keys.count(key) > 1})
    if repeated:
        raise ValueError(f"repeated keys {repeated}")
    return dict(pairs)


def load_results(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read and validate a results file.

    Raises:
        ValueError: If it is not a regular file of at most :data:`MAX_RESULTS_BYTES`,
            not JSON (or with NaN, infinities, repeated keys, too deep), or not a valid
            record; the message names the file and the problems, on one line.
    """
    source = Path(path)
    try:
        info = source.stat()
    except OSError as error:
        raise ValueError(f"{source}: cannot be read ({error.strerror})") from None
    if not stat.S_ISREG(info.st_mode):
        raise ValueError(f"{source}: not a regular file")
    if info.st_size > MAX_RESULTS_BYTES:
        raise ValueError(
            f"{source}: {info.st_size} bytes, more than a results file's {MAX_RESULTS_BYTES}"
        )
    try:
        record = json.loads(
            source.read_bytes().decode("utf-8"),
            parse_constant=_no_constants,
            object_pairs_hook=_unique_keys,
        )
    except UnicodeDecodeError:
        raise ValueError(f"{source}: not UTF-8 text") from None
    except RecursionError:
        raise ValueError(f"{source}: JSON nested too deeply") from None
    except ValueError as error:  # JSONDecodeError is a ValueError
        raise ValueError(f"{source}: not JSON ({str(error).splitlines()[0]})") from None
    except OSError as error:
        raise ValueError(f"{source}: cannot be read ({error.strerror})") from None
    problems = results_problems(record)
    if problems:
        raise ValueError(f"{source}: not a valid results file: " + "; ".join(problems))
    return dict(record)
