"""Assignment 4: deep RL and the reward-design pitfall.

Submission: ``submission.py`` with ``train(episode_ending, timesteps, seed, path, env_id)
-> Path`` (Stable-Baselines3 PPO or DQN, ``MlpPolicy`` on
:class:`baselines.sb3.wrappers.ScaleObservation`'s observations); the three trained models
``models/{absorbing,terminate,continue}.zip``; and ``answer.md``, the written answer
(sections :data:`ANSWER_SECTIONS`).

The grader never loads a model with SB3's loader (a pickle) nor runs the submission's code
to evaluate it: :func:`course.models.read_model` rebuilds each model's policy from its
weights, and the grader evaluates that on its own seeds. That learning happened is
checked twice: the grader runs the student's ``train`` itself on the kinematic twin
(``AiboApproachBallKinematic-v0``, thousands of times faster than MuJoCo) and requires
the result to reach the ball there; and each submitted model must be a real SB3 model of
the same setting as ``train`` produces (algorithm, network, activation, the
hyperparameters of :data:`course.models.HYPERPARAMETERS`), record at least
:data:`MIN_TRAINING_STEPS` training steps, and behave as its ending predicts: the
``"absorbing"`` model reaches the ball, the ``"terminate"`` model hovers (it keeps the
ball in view but never lets it fill the goal, until the time limit).
"""

from __future__ import annotations

import argparse
import re
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

import envs
from aibo_common.spec import EPISODE_ENDINGS
from course.checks import describe, evaluate
from course.evaluation import LockedEvaluationEnv, evaluate_locked
from course.grading import Assignment, Check, CheckFailed, Context
from course.models import ModelError, ModelFile, read_model
from course.sandbox import (
    SubmissionCrashed,
    SubmissionError,
    SubmissionTimeout,
    decode_bytes,
    twin_cache,
)
from envs.evaluation import EvaluationResult

ABSORBING_SUCCESS = 0.7
"""Share of the grader's episodes the ``"absorbing"`` model must reach the ball in."""
HOVER_VISIBLE_SHARE = 0.8
"""An episode hovers when it runs to the time limit without reaching the goal while the
ball stays in view in at least this share of its commands: the agent keeps collecting
the ball-size reward instead of ending the episode."""
HOVER_RATE = 0.5
"""Share of hovering episodes the ``"terminate"`` model must show."""
CONTINUE_SUCCESS = 0.5
"""Share of episodes in which the ``"continue"`` model must once reach the ball."""
TWIN_ID = "AiboApproachBallKinematic-v0"
"""The env the grader trains the student's configuration on."""
TWIN_TIMESTEPS = 8192
"""Env steps of the grader's training run on the twin (``--option twin_timesteps=N``)."""
TWIN_SUCCESS = 0.5
"""Share of the grader's twin episodes that run's model must reach the ball in."""
TRAIN_SEED = 0
"""Seed of the grader's training runs."""
MIN_TRAINING_STEPS = 4096
"""Fewest training steps a submitted model must record."""
ANSWER_SECTIONS = ("What happened", "Why", "The fix")
"""The ``##`` headings ``answer.md`` must have."""
ANSWER_WORDS = 40
"""Fewest words per section (a teacher grades the content)."""
ENV_KWARGS = {
    ending: {} if ending == "absorbing" else {"episode_ending": ending}
    for ending in EPISODE_ENDINGS
}
"""Each model's evaluation env (the absorbing model: the standard protocol)."""


def _trained(context: Context, ending: str, timesteps: int, env_id: str) -> ModelFile:
    """Run the submission's ``train`` (in its sandbox) and read the model it saved."""
    answer = context.call(
        "train", episode_ending=ending, timesteps=timesteps, seed=TRAIN_SEED, env_id=env_id
    )
    what = f"the model train({ending!r}, {timesteps}, ...) saved"
    try:
        data = decode_bytes(answer.get("model") if isinstance(answer, dict) else None, what, 2**25)
        return read_model(data, what)
    except ModelError as error:
        raise CheckFailed(str(error)) from None
    except ValueError as error:
        raise CheckFailed(str(error)) from None


def check_learns(context: Context) -> str:
    """The student's ``train``, run by the grader on the twin, learns to reach the ball."""
    timesteps = int(context.options.get("twin_timesteps", TWIN_TIMESTEPS))
    context.cache["numba cache"] = twin_cache()  # the twin, compiled by the grader
    model = _trained(context, "absorbing", timesteps, TWIN_ID)
    result = evaluate_locked(model.as_policy(), context.seeds, verbose=False, env_id=TWIN_ID)
    verdict = (
        f"the grader ran train('absorbing', {timesteps}, seed={TRAIN_SEED}) on {TWIN_ID} "
        f"({model.algorithm}): {describe(result)} there"
    )
    if result.success_rate < TWIN_SUCCESS:
        raise CheckFailed(
            f"{verdict}; needs {100 * TWIN_SUCCESS:.0f} %: your training does not learn"
        )
    return verdict


def _setting(context: Context, ending: str) -> dict[str, Any]:
    """The setting the submission's ``train`` gives ``ending`` (one rollout on MuJoCo).

    The first model check asks for all three endings in its process (one import of
    SB3, one sandbox), and the grading keeps them for the others.
    """
    settings: dict[str, dict[str, Any]] = context.cache.setdefault("a4 settings", {})
    if ending not in settings:
        settings[ending] = _trained(context, ending, 1, envs.ENV_ID).setting()
        for other in (e for e in EPISODE_ENDINGS if e not in settings):
            try:  # best effort: another ending's failure is its own check's verdict
                settings[other] = _trained(context, other, 1, envs.ENV_ID).setting()
            except (CheckFailed, SubmissionError):
                continue
            except (SubmissionTimeout, SubmissionCrashed):
                break
    return settings[ending]


def _submitted(context: Context, ending: str) -> tuple[ModelFile, str]:
    """The submitted model of ``ending``, read and checked against the student's setting."""
    name = f"models/{ending}.zip"
    try:
        model = read_model(context.read(name), name)
    except ModelError as error:
        raise CheckFailed(str(error)) from None
    if model.num_timesteps < MIN_TRAINING_STEPS:
        raise CheckFailed(
            f"{name} records {model.num_timesteps} training steps; a trained model has at "
            f"least {MIN_TRAINING_STEPS}"
        )
    reference = _setting(context, ending)
    differences = [
        f"{key} {model.setting().get(key)!r} (train() gives {value!r})"
        for key, value in reference.items()
        if model.setting().get(key) != value
    ]
    if differences:
        raise CheckFailed(
            f"{name} was not made by your train({ending!r}, ...): " + "; ".join(differences)
        )
    about = (
        f"{name}: {model.algorithm} {model.architecture}, trained {model.num_timesteps} steps, "
        "the setting of your train()"
    )
    return model, about


def check_absorbing(context: Context) -> tuple[str, dict[str, float]]:
    """The ``"absorbing"`` model reaches the ball in the standard evaluation."""
    model, about = _submitted(context, "absorbing")
    result = evaluate(context, model.as_policy(), "absorbing", ENV_KWARGS["absorbing"])
    verdict = f"{about}\n{describe(result)}"
    if result.success_rate < ABSORBING_SUCCESS:
        raise CheckFailed(f"{verdict}; needs {100 * ABSORBING_SUCCESS:.0f} % success")
    return verdict, {"success rate": result.success_rate}


def hover_episodes(
    policy: Any, seeds: list[int], env_kwargs: dict[str, Any]
) -> tuple[EvaluationResult, list[bool]]:
    """Evaluate ``policy`` and say per episode whether it hovered.

    An episode hovers when it ran to the time limit without reaching the goal, with the
    ball in view in at least :data:`HOVER_VISIBLE_SHARE` of its commands.
    """
    env = LockedEvaluationEnv(seeds, env_kwargs, verbose=False)
    hovered = []
    try:
        while not env.done:
            observation, info = env.reset()
            in_view = []
            while True:
                observation, _, terminated, truncated, info = env.step(policy(observation))
                in_view.append(bool(info["ball_visible"]))
                if terminated or truncated:
                    break
            watched = float(np.mean(in_view)) >= HOVER_VISIBLE_SHARE
            hovered.append(bool(truncated and not info["is_success"] and watched))
        return env.results, hovered
    finally:
        env.close()


def check_terminate(context: Context) -> str:
    """The ``"terminate"`` model hovers (keeps watching the ball, never finishes) in its env."""
    model, about = _submitted(context, "terminate")
    policy = model.as_policy()
    env_kwargs = ENV_KWARGS["terminate"]
    result, hovered = hover_episodes(policy, context.seeds, env_kwargs)
    context.record(result, "terminate", env_kwargs, policy)
    rate = float(np.mean(hovered))
    verdict = (
        f"{about}\n{describe(result)}; hovering (the ball in view in >= "
        f"{100 * HOVER_VISIBLE_SHARE:.0f} % of the commands, never at the goal, until the "
        f"time limit) in {100 * rate:.0f} % of the episodes"
    )
    if rate < HOVER_RATE:
        raise CheckFailed(
            f"{verdict}; expected >= {100 * HOVER_RATE:.0f} %: train longer or with another "
            "seed until the pitfall shows"
        )
    return verdict


def check_continue(context: Context) -> str:
    """The ``"continue"`` model reaches the ball at least once per episode, mostly."""
    model, about = _submitted(context, "continue")
    result = evaluate(context, model.as_policy(), "continue", ENV_KWARGS["continue"])
    verdict = f"{about}\n{describe(result)}"
    if result.success_rate < CONTINUE_SUCCESS:
        raise CheckFailed(f"{verdict}; needs {100 * CONTINUE_SUCCESS:.0f} % success")
    return verdict


def check_answer(context: Context) -> str:
    """``answer.md`` has every section, each long enough, and no TODO left."""
    try:
        text = context.read("answer.md", 2**20).decode("utf-8")
    except UnicodeDecodeError:
        raise CheckFailed("answer.md is not UTF-8 text") from None
    if "TODO" in text:
        raise CheckFailed("answer.md still contains a TODO")
    parts = re.split(r"^##\s+(.+?)\s*$", text, flags=re.MULTILINE)
    sections = {title.strip(): body for title, body in zip(parts[1::2], parts[2::2])}
    for title in ANSWER_SECTIONS:
        if title not in sections:
            raise CheckFailed(
                f"answer.md needs a section '## {title}'; found {list(sections)[:10]}"
            )
        words = len(sections[title].split())
        if words < ANSWER_WORDS:
            raise CheckFailed(
                f"section '## {title}' has {words} words, write at least {ANSWER_WORDS}"
            )
    return "all sections present (checked for completeness only: a teacher grades the content)"


ASSIGNMENT = Assignment(
    id="a4",
    title="Deep RL and the reward-design pitfall",
    checks=(
        Check("train() learns: the grader trains it on the twin", 2, 300, check_learns),
        Check("absorbing: the model reaches the ball", 3, 120, check_absorbing),
        Check("terminate: the model hovers instead of finishing", 3, 120, check_terminate),
        Check("continue: the model reaches the ball", 1, 120, check_continue),
        Check("answer.md, the written answer", 1, 10, check_answer),
    ),
    default_episodes=20,
    standard_env_kwargs=ENV_KWARGS,
)


def train_main(
    submission_file: str, train: Callable[..., Path], argv: Sequence[str] | None = None
) -> int:
    """The command line of a submission: ``--train`` trains the models, else grade it.

    Args:
        submission_file: The submission's ``__file__``; models go to ``models/`` beside it.
        train: The submission's ``train(episode_ending, timesteps, seed, path)``.
        argv: Arguments (default ``sys.argv[1:]``); unknown ones go to the grader.

    Returns:
        The exit code.
    """
    from course.grade import main as grade

    folder = Path(submission_file).resolve().parent
    parser = argparse.ArgumentParser(description="Assignment 4: train, or grade this folder.")
    parser.add_argument("--train", action="store_true", help="train the three models")
    parser.add_argument("--timesteps", type=int, default=30_000)
    parser.add_argument("--seed", type=int, default=1)
    args, rest = parser.parse_known_args(argv)
    if not args.train:
        return grade(["a4", str(folder), *rest])
    for ending in EPISODE_ENDINGS:
        print(
            "wrote", train(ending, args.timesteps, args.seed, folder / "models" / f"{ending}.zip")
        )
    return 0
