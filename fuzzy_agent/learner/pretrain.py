r"""Pre-train on one env (the kinematic twin), then continue on the run's env (MuJoCo).

The paper trained in simulation first "to save time" and continued on the robots; here
the kinematic twin ``AiboApproachBallKinematic-v0`` (docs/twin.md) plays the simulation
and ``AiboApproachBall-v0`` the robot. :func:`train_with_pretraining` runs two ordinary
:func:`~fuzzy_agent.learner.procedure.train` runs:

1. **Pre-training** in ``run_dir/pretrain``: the config with ``env_id = pretrain_env``
   and ``budget_steps = pretrain_steps`` (its own final validation runs on that env too).
2. **The run** in ``run_dir``: the config with ``init`` = phase 1's best actor
   (``run_dir/pretrain/actor.json``), so generation 0 is that actor plus mutated copies
   (the GA; CMA-ES centres its distribution on it), and the critic is phase 1's final
   critic, on ``config.env_id`` with ``config.budget_steps``. The optimiser's other
   state (the GA population, CMA-ES's covariance) and the archive start afresh.

The steps of the two envs are reported apart and never summed
(:class:`PretrainedOutcome`, ``run_dir/result.json``'s ``env_steps_by_env``). Held-out
evaluations (``eval_every``) are on ``AiboApproachBall-v0`` in both phases and count in
neither. Both phases derive their seeds from ``config.seed``, so same seeds give the same
run, and a resumed run ends like an uninterrupted one.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from aibo_common.files import write_text_atomic
from aibo_common.locks import DirectoryLock
from aibo_common.reading import read_json_object, with_checksum
from fuzzy_agent.learner.checkpoint import CheckpointError
from fuzzy_agent.learner.config import LearnerConfig, check_env_id
from fuzzy_agent.learner.procedure import Callback, TrainResult, load_result, train

PRETRAIN_DIR = "pretrain"
"""Sub-directory of the run directory that holds the pre-training run."""


@dataclass(frozen=True)
class PretrainedOutcome:
    """Outcome of :func:`train_with_pretraining`: the two phases' results.

    Attributes:
        pretrain: Phase 1, on ``pretrain_env`` (``run_dir/pretrain``).
        outcome: Phase 2, on ``config.env_id`` (``run_dir``); its ``best_actor`` is the
            run's controller.
    """

    pretrain: TrainResult
    outcome: TrainResult

    @property
    def pretrain_env_steps(self) -> int:
        """Steps on the pre-training env: phase 1's training and final validation."""
        return self.pretrain.env_steps_with_validation

    @property
    def env_steps(self) -> int:
        """Steps on ``config.env_id``: phase 2's training and final validation."""
        return self.outcome.env_steps_with_validation

    @property
    def env_steps_by_env(self) -> dict[str, int]:
        """``{pretrain env id: pretrain_env_steps, env id: env_steps}`` (never summed)."""
        return {self.pretrain.env_id: self.pretrain_env_steps, self.outcome.env_id: self.env_steps}


def pretrain_config(config: LearnerConfig, pretrain_env: str, pretrain_steps: int) -> LearnerConfig:
    """Phase 1's config: ``config`` on ``pretrain_env`` with the budget ``pretrain_steps``.

    Raises:
        ValueError: If ``pretrain_env`` is not a training env or is ``config.env_id``, or
            ``pretrain_steps`` is not an integer that fits one generation.
    """
    check_env_id("pretrain_env", pretrain_env)
    if pretrain_env == config.env_id:
        raise ValueError(
            f"pretrain_env must differ from the run's env_id, got {pretrain_env!r} for both: "
            "pre-train on the twin and continue on MuJoCo (or the other way round), or "
            "train without pre-training"
        )
    if isinstance(pretrain_steps, bool) or not isinstance(pretrain_steps, int):
        raise ValueError(f"pretrain_steps must be an integer >= 1, got {pretrain_steps!r}")
    if pretrain_steps < 1:
        raise ValueError(f"pretrain_steps must be >= 1, got {pretrain_steps}")
    config.check_budget("pretrain_steps", pretrain_steps)
    return replace(config, env_id=pretrain_env, budget_steps=pretrain_steps)


def train_with_pretraining(
    config: LearnerConfig,
    run_dir: str | os.PathLike[str],
    *,
    pretrain_env: str,
    pretrain_steps: int,
    resume: bool = False,
    callback: Callback | None = None,
    pretrain_callback: Callback | None = None,
    **train_kwargs: Any,
) -> PretrainedOutcome:
    """Train on ``pretrain_env`` for ``pretrain_steps`` env steps, then on ``config.env_id``.

    See the module docstring for the two phases. ``config.init`` (and a ``critic`` in
    ``train_kwargs``) is phase 1's start; phase 2 starts from phase 1's best actor and
    final critic.

    Args:
        config: The run's settings; ``env_id`` and ``budget_steps`` are phase 2's.
        run_dir: Output directory: phase 2's run, with phase 1's in ``pretrain/``. Locked
            (:class:`~aibo_common.locks.DirectoryLock`) for the whole run, both phases.
        pretrain_env: Phase 1's env (one of
            :data:`~fuzzy_agent.learner.config.TRAINING_ENV_IDS`, not ``config.env_id``),
            e.g. ``"AiboApproachBallKinematic-v0"``.
        pretrain_steps: Phase 1's env-step budget (its ``budget_steps``).
        resume: Continue an interrupted run: a finished phase 1 is reused as it is (read
            from its files, no env step), an unfinished one resumed; then phase 2 resumes
            from its checkpoint (also to a larger ``budget_steps`` or ``generations``:
            phase 1 then stays as it was), or starts if it had not.
        callback: Phase 2's ``train`` callback (after each generation).
        pretrain_callback: Phase 1's ``train`` callback.
        **train_kwargs: Further :func:`~fuzzy_agent.learner.procedure.train` arguments for
            both phases (``progress``, ``template``, ``critic``, ``pool_factory``).

    Returns:
        Both phases' results.

    Raises:
        ValueError: For a bad ``pretrain_env`` or ``pretrain_steps``
            (:func:`pretrain_config`).
        CheckpointError: As ``train``; also without ``resume`` when ``run_dir`` already
            holds a run, and on resume with another ``pretrain_steps`` than phase 1 ran
            with once phase 2 has started from its actor.
        aibo_common.locks.DirectoryLockedError: If another process is training in ``run_dir``.
    """
    first = pretrain_config(config, pretrain_env, pretrain_steps)
    directory = Path(run_dir)
    phase_dir = directory / PRETRAIN_DIR
    # One lock over both phases; phase 2's train() re-enters it, phase 1 locks its own folder.
    with DirectoryLock(directory, "run directory"):
        started = (directory / "checkpoint.json").exists()
        if started and not resume:
            raise CheckpointError(
                f"{directory} already holds a run (checkpoint.json); pass resume=True "
                "(--resume) to continue it or choose another run directory"
            )
        pretrain = _phase_one(first, phase_dir, resume, started, pretrain_callback, train_kwargs)
        second = replace(config, init=str(pretrain.best_actor_path))
        options = {**train_kwargs, "critic": pretrain.critic}  # the critic learns on
        outcome = train(second, directory, resume=started, callback=callback, **options)
        result = PretrainedOutcome(pretrain, outcome)
        _record(directory, result)
    return result


def _phase_one(
    config: LearnerConfig,
    directory: Path,
    resume: bool,
    second_started: bool,
    callback: Callback | None,
    train_kwargs: dict[str, Any],
) -> TrainResult:
    """Phase 1's result: reused when finished, else trained (resumed with ``resume``).

    Once phase 2 has started from its actor, phase 1 is kept as it stopped (a larger
    ``generations`` or ``patience`` is phase 2's), and a different ``pretrain_steps``
    is refused.
    """
    if resume and (directory / "checkpoint.json").exists():
        if second_started:
            _check_pretrain_steps(directory, config.budget_steps)
        kept = load_result(
            config,
            directory,
            template=train_kwargs.get("template"),
            critic=train_kwargs.get("critic"),
            as_stopped=second_started,
        )
        if kept is not None:
            return kept
        if second_started:
            raise CheckpointError(
                f"the run in {directory.parent} started from the pre-trained actor of "
                f"{directory}, which has no complete result: the pre-training cannot "
                "continue under a run that started from it; start a new run directory"
            )
    return train(config, directory, resume=resume, callback=callback, **train_kwargs)


def _check_pretrain_steps(directory: Path, steps: int | None) -> None:
    """Refuse a ``pretrain_steps`` other than the one phase 1 in ``directory`` ran with."""
    try:
        saved = read_json_object(directory / "checkpoint.json")
        before = saved["config"]["budget_steps"]
    except (OSError, ValueError, KeyError, TypeError):
        return  # load_result names what is wrong with the checkpoint
    if before != steps:
        raise CheckpointError(
            f"pretrain_steps={steps} differs from the {before} that {directory} was "
            f"pre-trained with, and the run in {directory.parent} started from that "
            f"pre-training: resume with pretrain_steps={before} (--pretrain-steps {before})"
        )


def _record(directory: Path, result: PretrainedOutcome) -> None:
    """Add both envs' step counts and the pre-training folder to ``run_dir/result.json``."""
    path = directory / "result.json"
    summary = read_json_object(path)
    summary["env_steps_by_env"] = result.env_steps_by_env
    summary["pretrain_run_dir"] = PRETRAIN_DIR
    write_text_atomic(path, json.dumps(with_checksum(summary), indent=2) + "\n")
