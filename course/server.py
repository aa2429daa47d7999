"""The submission server: runs inside the sandbox and calls the submission's functions.

Started by :class:`course.sandbox.SubmissionProcess` as ``python -m course.server``
with the submission folder as its working directory. It reads one request per line
(``{"id", "op", "params"}``) on its standard input and writes one answer per line
(``{"id", "ok": true, "value"}`` or ``{"id", "ok": false, "error": {"kind",
"message"}}``) on the standard output it had at start; the submission's own printing
goes to the standard error, which the grader captures. Each operation of
:data:`OPERATIONS` turns data into the arguments of one submission function and its
result back into data (a controller as its ``fuzzy_agent.io`` JSON, a model file as
base64): nothing of the grader crosses the pipe but data, and the grader trusts
nothing that comes back.
"""

from __future__ import annotations

import base64
import importlib.util
import json
import os
import sys
import tempfile
import traceback
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any, BinaryIO

import numpy as np

__all__ = ["OPERATIONS", "main"]

SUBMISSION_DIR = Path(os.environ.get("AIBO_SUBMISSION_DIR", "/submission"))
"""The submission folder (``/submission`` in the sandbox)."""
MAX_MODEL_BYTES = 32 * 2**20
"""Largest model file an operation sends back."""

_modules: dict[str, ModuleType] = {}


class _Failure(Exception):
    """A submission's function misbehaved (the message says how, for the student)."""

    def __init__(self, kind: str, message: str) -> None:
        super().__init__(message)
        self.kind = kind


def _where(error: BaseException) -> str:
    """``" (at submission.py, line 2)"``: the deepest frame in the submission's files."""
    frames = traceback.extract_tb(error.__traceback__)
    own = [f for f in frames if Path(f.filename).resolve().parent == SUBMISSION_DIR.resolve()]
    if own:
        return f" (at {Path(own[-1].filename).name}, line {own[-1].lineno})"
    return f" (at {Path(frames[-1].filename).name}, line {frames[-1].lineno})" if frames else ""


def _module(file: str) -> ModuleType:
    """Import a Python file of the submission (once)."""
    if file not in _modules:
        path = SUBMISSION_DIR / file
        if not path.is_file():
            raise _Failure("missing", f"{file} is missing from the submission folder")
        spec = importlib.util.spec_from_file_location(Path(file).stem, path)
        if spec is None or spec.loader is None:
            raise _Failure("import", f"{file} cannot be imported as Python")
        module = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = module
        try:
            spec.loader.exec_module(module)
        except NotImplementedError as todo:
            raise _Failure("todo", f"importing {file}: {todo}") from None
        except SystemExit as exit_:
            raise _Failure("exit", f"importing {file} called sys.exit({exit_.code!r})") from None
        except BaseException as error:
            raise _Failure(
                "import", f"importing {file} failed: {type(error).__name__}: {error}{_where(error)}"
            ) from None
        _modules[file] = module
    return _modules[file]


def _function(name: str, file: str = "submission.py") -> Callable[..., Any]:
    value = getattr(_module(file), name, None)
    if not callable(value):
        raise _Failure("invalid", f"{file} must define a function {name}(...); it is missing")
    return value


def _actor_json(value: Any, what: str) -> dict[str, Any]:
    from fuzzy_agent import FuzzyActor
    from fuzzy_agent.io import to_dict

    if not isinstance(value, FuzzyActor):
        raise _Failure(
            "invalid", f"{what} must be a fuzzy_agent.FuzzyActor, got {type(value).__name__}"
        )
    return to_dict(value)


def op_rewards(observations: list[list[float]]) -> list[float]:
    """``reward_from_observation`` of each observation (a1)."""
    function = _function("reward_from_observation")
    rewards = []
    for observation in observations:
        value = function(np.array(observation, dtype=np.float32))
        try:
            rewards.append(float(value))
        except (TypeError, ValueError):
            raise _Failure(
                "invalid", f"reward_from_observation returned {value!r}, not a number"
            ) from None
    return rewards


def op_make_actor() -> dict[str, Any]:
    """``make_actor()`` as the actor's JSON (a1)."""
    return _actor_json(_function("make_actor")(), "make_actor()")


def op_td_steps(
    form: str,
    start_critic: dict[str, Any],
    episodes: list[list[dict[str, Any]]],
    beta: float,
    gamma: float,
    lam: float,
) -> list[dict[str, Any]]:
    """Run ``td_step`` over fixed episodes; every step's TD error, traces, consequents (a2)."""
    from fuzzy_agent import FuzzyCritic
    from fuzzy_agent.io import from_dict

    td_step = _function("td_step")
    critic = from_dict(start_critic)
    assert isinstance(critic, FuzzyCritic)
    traces = np.zeros(critic.n_rules)
    steps = []
    for episode in episodes:
        traces[:] = 0.0
        for t in episode:
            eps = td_step(
                critic, traces, np.array(t["state"]), float(t["reward"]),
                np.array(t["next_state"]), bool(t["terminal"]),
                beta=beta, gamma=gamma, lam=lam, form=form,
            )  # fmt: skip
            steps.append(
                {
                    "eps": None if eps is None else _float(eps, "td_step's TD error"),
                    "traces": _floats(traces, "the traces"),
                    "consequents": _floats(critic.consequents, "the consequents"),
                }
            )
    return steps


def _float(value: Any, what: str) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise _Failure("invalid", f"{what} is {value!r}, not a number") from None
    if not np.isfinite(number):
        raise _Failure("invalid", f"{what} is {number}")
    return number


def _floats(values: Any, what: str) -> list[float]:
    array = np.asarray(values, dtype=float).ravel()
    if not np.all(np.isfinite(array)):
        raise _Failure("invalid", f"{what} hold non-finite values")
    return array.tolist()


def op_train_critic(trajectories: list[dict[str, Any]], gamma: float) -> dict[str, Any]:
    """``train_critic`` on recorded episodes, as the critic's JSON (a2)."""
    from course.trajectories import Trajectory
    from fuzzy_agent import FuzzyCritic
    from fuzzy_agent.io import to_dict

    episodes = [
        Trajectory(
            np.array(t["states"], dtype=np.float64),
            np.array(t["rewards"], dtype=np.float64),
            bool(t["terminated"]),
        )
        for t in trajectories
    ]
    critic = _function("train_critic")(episodes, gamma=gamma)
    if not isinstance(critic, FuzzyCritic):
        raise _Failure(
            "invalid", f"train_critic must return a FuzzyCritic, got {type(critic).__name__}"
        )
    if not np.all(np.isfinite(critic.consequents)):
        raise _Failure("invalid", "train_critic's critic has non-finite consequents")
    return to_dict(critic)


def op_tune(
    template: dict[str, Any],
    target: list[float],
    generations: int,
    population: int,
    seed: int,
) -> dict[str, Any]:
    """``tune`` on the test fitness (minus the distance to ``target``), the actor's JSON (a3)."""
    from fuzzy_agent import FuzzyActor
    from fuzzy_agent.io import from_dict

    start = from_dict(template)
    assert isinstance(start, FuzzyActor)
    goal = np.array(target)
    low, high = start.parameter_bounds

    def fitness(actor: FuzzyActor) -> float:
        return -float(np.mean(np.abs(actor.parameters - goal) / (high - low)))

    result = _function("tune")(
        start, fitness, generations=generations, population=population,
        rng=np.random.default_rng(seed),
    )  # fmt: skip
    return _actor_json(result, "tune(...)")


def op_train(episode_ending: str, timesteps: int, seed: int, env_id: str) -> dict[str, Any]:
    """``train(...)`` into a scratch file; the model file's bytes as base64 (a4)."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "model.zip"
        saved = _function("train")(episode_ending, timesteps, seed, path, env_id=env_id)
        if saved is None or not Path(saved).is_file():
            raise _Failure(
                "invalid", f"train(...) must save the model and return its path, got {saved!r}"
            )
        size = Path(saved).stat().st_size
        if size > MAX_MODEL_BYTES:
            raise _Failure("invalid", f"train(...) saved {size} bytes, over {MAX_MODEL_BYTES}")
        return {"model": base64.b64encode(Path(saved).read_bytes()).decode()}


OPERATIONS: dict[str, Callable[..., Any]] = {
    "rewards": op_rewards,
    "make_actor": op_make_actor,
    "td_steps": op_td_steps,
    "train_critic": op_train_critic,
    "tune": op_tune,
    "train": op_train,
}
"""The operations the grader may ask for, by name."""


def _answer(request: Any) -> dict[str, Any]:
    if not isinstance(request, dict) or request.get("op") not in OPERATIONS:
        return {"id": None, "ok": False, "error": {"kind": "error", "message": "bad request"}}
    try:
        value = OPERATIONS[request["op"]](**request.get("params", {}))
        return {"id": request.get("id"), "ok": True, "value": value}
    except _Failure as failure:
        error = {"kind": failure.kind, "message": str(failure)}
    except NotImplementedError as todo:
        error = {"kind": "todo", "message": str(todo)}
    except SystemExit as exit_:
        error = {"kind": "exit", "message": f"the submission called sys.exit({exit_.code!r})"}
    except BaseException as error_:  # the student's bug: say what and where, briefly
        error = {"kind": "error", "message": f"{type(error_).__name__}: {error_}{_where(error_)}"}
    return {"id": request.get("id"), "ok": False, "error": error}


def main() -> None:
    """Serve requests until the grader closes the pipe."""
    # The answers go to the standard output the grader reads; everything the submission
    # prints (Python or C) goes to the standard error, so it cannot interleave with them.
    answers: BinaryIO = os.fdopen(os.dup(1), "wb")
    requests = os.fdopen(os.dup(0), "rb")
    os.dup2(2, 1)
    devnull = os.open(os.devnull, os.O_RDONLY)
    os.dup2(devnull, 0)
    sys.stdout = sys.stderr
    sys.path.append(str(SUBMISSION_DIR))  # its own modules, after the project's packages
    for line in requests:
        try:
            request = json.loads(line)
        except ValueError:
            request = None
        answer = _answer(request)
        try:
            data = json.dumps(answer, allow_nan=False)
        except (TypeError, ValueError) as error:
            data = json.dumps(
                {
                    "id": answer.get("id"),
                    "ok": False,
                    "error": {"kind": "error", "message": str(error)},
                }
            )
        answers.write(data.encode() + b"\n")
        answers.flush()


if __name__ == "__main__":
    main()
