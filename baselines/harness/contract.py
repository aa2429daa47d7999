"""The trainer contract: what every agent's trainer is asked, may use and writes.

A trainer receives a :class:`TrainRequest` and returns a :class:`TrainOutcome`. It must:

- write everything under ``request.run_dir`` (it may be deleted and rerun);
- train only on reset seeds below :data:`aibo_common.spec.EVAL_SEED_BASE`;
- train on ``request.training_env`` (the task ``request.env_id``, ``AiboApproachBall-v0``
  or a variant of the suite, or that task's kinematic twin) and use at most
  ``request.budget`` env steps (commands) of it, rounding up only to whole
  batches/rollouts, and report the number used (steps on a pre-training env are
  reported apart: ``pretrain_env_steps``);
- at the steps of :func:`eval_points` (every ``request.eval_freq`` env steps, or
  doubling), evaluate with
  ``evaluate_policy(policy, n_episodes=request.eval_episodes, env_id=request.env_id)``
  (always on the task's MuJoCo env, whatever the training env) and write a
  learning-curve CSV (:data:`CURVE_FILE`) with at least the columns ``env_steps``,
  ``success_rate``, ``mean_return`` (see :data:`CURVE_FIELDS`), with a row at step 0 and
  one at the end;
- be deterministic for a given seed, single-threaded (``torch.set_num_threads(1)``);
- if ``request.resume`` and it can, continue the interrupted run in ``run_dir``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from aibo_common.spec import ENV_ID, EVAL_SEED_BASE
from baselines.harness.jobs import read_csv_rows
from envs.evaluation import Policy

CURVE_FIELDS: tuple[str, ...] = (
    "env_steps", "wall_time_s", "episodes", "success_rate", "mean_commands_to_ball",
    "std_commands_to_ball", "mean_return", "falls",
)  # fmt: skip
"""Columns of a trainer's ``learning_curve.csv`` (one row per held-out evaluation)."""

CURVE_FILE = "learning_curve.csv"
"""The learning-curve file name in a run folder."""

TRAINING_SEED_LIMIT = EVAL_SEED_BASE - 1000
"""Run seeds are below this, so seeds ``seed + i`` of its training envs stay below
:data:`aibo_common.spec.EVAL_SEED_BASE` (up to 1000 envs per run)."""


EvalSchedule = Literal["linear", "doubling"]
"""Where the learning curve's points fall: every ``eval_freq`` env steps (``"linear"``),
or at ``eval_freq`` times 1, 2, 4, 8, ... (``"doubling"``: dense where learners learn,
sparse later, about ``log2(budget / eval_freq)`` points instead of ``budget / eval_freq``)."""

EVAL_SCHEDULES: tuple[str, ...] = ("linear", "doubling")
"""The values of :data:`EvalSchedule`."""


def next_eval_point(steps: int, eval_freq: int, schedule: EvalSchedule = "linear") -> int:
    """The first scheduled evaluation point after ``steps`` env steps (``eval_freq >= 1``).

    ``"linear"``: the next multiple of ``eval_freq``; ``"doubling"``: the next of
    ``eval_freq x 2^k``, ``k >= 0``.

    Raises:
        ValueError: For an unknown schedule.
    """
    if schedule == "linear":
        return (steps // eval_freq + 1) * eval_freq
    if schedule != "doubling":
        raise ValueError(f"eval schedule must be one of {EVAL_SCHEDULES}, got {schedule!r}")
    point = eval_freq
    while point <= steps:
        point *= 2
    return point


def eval_points(budget: int, eval_freq: int, schedule: EvalSchedule = "linear") -> list[int]:
    """The learning curve's scheduled points of a run of ``budget`` env steps: 0, ..., budget.

    ``eval_freq <= 0``: only 0 and the end. A trainer evaluates at the first chance at or
    after each point (PPO: a rollout boundary; the fuzzy learner: a generation's end).
    """
    points = [0]
    if eval_freq > 0:
        while (point := next_eval_point(points[-1], eval_freq, schedule)) < budget:
            points.append(point)
    return [*points, budget] if budget > 0 else points


def check_training_seed(seed: int) -> None:
    """Raise ``ValueError`` unless ``0 <= seed <`` :data:`TRAINING_SEED_LIMIT`."""
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < TRAINING_SEED_LIMIT:
        raise ValueError(
            f"seed must be an integer in [0, {TRAINING_SEED_LIMIT}) so training envs never use "
            f"the held-out evaluation seeds (>= {EVAL_SEED_BASE}), got {seed!r}"
        )


@dataclass(frozen=True)
class TrainRequest:
    """What a trainer is asked to do.

    Attributes:
        seed: The run's seed (training env seeds derive from it, all < EVAL_SEED_BASE).
        budget: Training budget in env steps (commands).
        run_dir: Folder the trainer owns for this run.
        eval_freq: Env steps between periodic held-out evaluations.
        eval_episodes: Held-out episodes per periodic evaluation.
        verbose: 0 silent, 1 progress lines.
        resume: ``run_dir`` holds an interrupted run of this request: continue it if the
            trainer can (else it starts over).
        hyperparams: Overrides of the agent's hyperparameters (a sweep's configuration):
            SB3 constructor arguments over ``baselines/sb3/<algo>.yml``, or
            :class:`~fuzzy_agent.learner.LearnerConfig` fields of the fuzzy learner.
        pretrain_budget: Env steps on the agent's pre-training env (the kinematic twin)
            before ``budget`` (0: no pre-training).
        env_id: The task to evaluate on: ``AiboApproachBall-v0`` or a variant of the suite
            (:mod:`envs.tasks`); pre-training then uses that task's twin.
        train_env: The env the learner trains on (and spends ``budget`` on), if not
            ``env_id``: that task's kinematic twin (e.g. ``AiboApproachBallKinematic-v0``);
            held-out evaluations are on ``env_id`` either way (:attr:`training_env`).
        eval_schedule: Where the learning curve's points fall (:data:`EvalSchedule`).
    """

    seed: int
    budget: int
    run_dir: Path
    eval_freq: int
    eval_episodes: int
    verbose: int = 1
    resume: bool = False
    hyperparams: Mapping[str, Any] = field(default_factory=dict)
    pretrain_budget: int = 0
    env_id: str = ENV_ID
    train_env: str | None = None
    eval_schedule: EvalSchedule = "linear"

    @property
    def training_env(self) -> str:
        """The env the budget is spent on: ``train_env``, else ``env_id``."""
        return self.train_env or self.env_id


@dataclass(frozen=True)
class TrainOutcome:
    """What a trainer produced.

    Attributes:
        env_steps: Env steps actually used for training on the request's ``train_env``,
            validation episodes included (a best-snapshot selection's, the fuzzy GA's
            final validation).
        learning_curve: The learning-curve CSV (None if the trainer writes none).
        pretrain_env_steps: Env steps on a pre-training env first (the kinematic twin;
            0: none), reported apart from ``env_steps``.
    """

    env_steps: int
    learning_curve: Path | None
    pretrain_env_steps: int = 0


Trainer = Callable[[TrainRequest], TrainOutcome]
"""Train one agent as described by a :class:`TrainRequest`."""

PolicyLoader = Callable[[Path, int], Policy]
"""``(run_dir, seed) -> policy``: the agent's evaluation policy."""


def read_curve(run_dir: Path) -> list[dict[str, str]]:
    """The rows of a run folder's learning curve so far (none before the first is written).

    The trainers write the curve atomically, so a file is never half written; a missing
    or unreadable one gives no rows.
    """
    try:
        return read_csv_rows(run_dir / CURVE_FILE)
    except (OSError, ValueError):
        return []
