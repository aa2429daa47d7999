"""Assignment 4: deep RL and the reward-design pitfall.

Submission: ``submission.py`` with ``train(episode_ending, timesteps, seed, path) ->
Path`` (Stable-Baselines3 PPO or DQN) and ``load_policy(path) -> policy``; the three
trained models ``models/{absorbing,terminate,continue}.zip``; and ``answer.md``, the
written answer (sections :data:`ANSWER_SECTIONS`). The grader re-evaluates every model
on its own seeds (so the results files it writes are its own measurements), checks that
the ``"absorbing"`` model reaches the ball and that the ``"terminate"`` model hovers:
it keeps the ball in view but never lets it fill the goal, until the time limit.
"""

from __future__ import annotations

import argparse
import re
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from aibo_common.spec import EPISODE_ENDINGS, N_COMMANDS, command_range_text
from course.checks import describe, evaluate
from course.evaluation import LockedEvaluationEnv
from course.grading import Assignment, Check, CheckFailed, Context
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
TRAIN_TIMESTEPS = 1024
"""Env steps of the training check (``--option timesteps=N`` changes it)."""
ANSWER_SECTIONS = ("What happened", "Why", "The fix")
"""The ``##`` headings ``answer.md`` must have."""
ANSWER_WORDS = 40
"""Fewest words per section (a teacher grades the content)."""


def _policy(context: Context, ending: str) -> Any:
    path = context.file(f"models/{ending}.zip")
    policy = context.function("load_policy")(path)
    if not callable(policy):
        raise CheckFailed(f"load_policy({path.name}) must return a function obs -> command")
    return policy


def check_train(context: Context) -> str:
    """``train`` writes a model that ``load_policy`` turns into a valid policy."""
    timesteps = int(context.options.get("timesteps", TRAIN_TIMESTEPS))
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "check.zip"
        saved = context.function("train")("absorbing", timesteps, 0, path)
        if saved is None or not Path(saved).is_file():
            raise CheckFailed(f"train(...) must save the model and return its path, got {saved!r}")
        policy = context.function("load_policy")(Path(saved))
        command = policy(np.array([0.3, 100.0], dtype=np.float32))
    if not (isinstance(command, (int, np.integer)) and 0 <= int(command) < N_COMMANDS):
        raise CheckFailed(
            f"the policy must return a command {command_range_text()}, got {command!r}"
        )
    return f"train('absorbing', {timesteps}, ...) saved a model; its policy gives command {int(command)}"


def check_absorbing(context: Context) -> tuple[str, dict[str, float]]:
    """The ``"absorbing"`` model reaches the ball in the standard evaluation."""
    result = evaluate(context, _policy(context, "absorbing"), "absorbing")
    verdict = describe(result)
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
    policy = _policy(context, "terminate")
    env_kwargs = {"episode_ending": "terminate"}
    result, hovered = hover_episodes(policy, context.seeds, env_kwargs)
    context.record(result, "terminate", env_kwargs)
    rate = float(np.mean(hovered))
    verdict = (
        f"{describe(result)}; hovering (the ball in view in >= "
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
    env_kwargs = {"episode_ending": "continue"}
    result = evaluate(context, _policy(context, "continue"), "continue", env_kwargs)
    verdict = describe(result)
    if result.success_rate < CONTINUE_SUCCESS:
        raise CheckFailed(f"{verdict}; needs {100 * CONTINUE_SUCCESS:.0f} % success")
    return verdict


def check_answer(context: Context) -> str:
    """``answer.md`` has every section, each long enough, and no TODO left."""
    text = context.file("answer.md").read_text()
    if "TODO" in text:
        raise CheckFailed("answer.md still contains a TODO")
    parts = re.split(r"^##\s+(.+?)\s*$", text, flags=re.MULTILINE)
    sections = {title.strip(): body for title, body in zip(parts[1::2], parts[2::2])}
    for title in ANSWER_SECTIONS:
        if title not in sections:
            raise CheckFailed(f"answer.md needs a section '## {title}'; found {list(sections)}")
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
        Check("train() and load_policy() work", 2, 600, check_train),
        Check("absorbing: the model reaches the ball", 3, 600, check_absorbing),
        Check("terminate: the model hovers instead of finishing", 3, 900, check_terminate),
        Check("continue: the model reaches the ball", 1, 900, check_continue),
        Check("answer.md, the written answer", 1, 10, check_answer),
    ),
    default_episodes=20,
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
