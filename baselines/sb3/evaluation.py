"""The held-out learning curve of an SB3 run: evaluations during training.

:class:`HeldOutEvalCallback` evaluates the model on the project's held-out protocol
(:mod:`envs.evaluation`) every ``eval_freq`` env steps (or doubling), on rollout
boundaries, and writes the learning-curve CSV of the trainer contract
(:mod:`baselines.harness.contract`).
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from aibo_common.files import write_csv_atomic
from aibo_common.spec import ENV_ID
from baselines.harness.contract import CURVE_FIELDS, EvalSchedule
from baselines.sb3.periodic import RolloutBoundaryCallback
from baselines.sb3.policy import make_policy
from envs.evaluation import EvaluationResult, evaluate_policy


class HeldOutEvalCallback(RolloutBoundaryCallback):
    """Evaluate the model on the held-out protocol every ``eval_freq`` env steps.

    Writes one row of :data:`CURVE_FIELDS` per evaluation to a CSV (rewritten atomically
    each time), logs ``eval/*`` to the SB3 logger (TensorBoard) and optionally prints a
    progress line. Evaluates at the start (step 0), at the first rollout boundary (after
    the gradient updates) once every ``eval_freq`` env steps, counted over all training
    envs, and at the end of training; so PPO's evaluations fall on whole rollouts.
    """

    def __init__(
        self,
        curve_path: Path,
        eval_freq: int,
        n_episodes: int,
        total_timesteps: int,
        label: str,
        print_progress: bool = True,
        env_kwargs: Mapping[str, Any] | None = None,
        step_offset: int = 0,
        env_id: str = ENV_ID,
        schedule: EvalSchedule = "linear",
    ) -> None:
        """Set up the callback.

        Args:
            curve_path: Where to write the learning-curve CSV.
            eval_freq: Env steps between evaluations (<= 0: start and end only).
            n_episodes: Held-out episodes per evaluation.
            total_timesteps: The training budget (for progress lines).
            label: Prefix of the progress lines.
            print_progress: Print one line per evaluation.
            env_kwargs: The training env kwargs (the evaluation env shows the model the
                same observation; the episodes are the held-out ones in every mode).
            step_offset: The model's env steps before this phase (pre-training): the
                curve counts only this phase's steps.
            env_id: The task evaluated on (default: ``AiboApproachBall-v0``).
            schedule: Every ``eval_freq`` steps (``"linear"``) or at ``eval_freq`` times
                1, 2, 4, ... (``"doubling"``).
        """
        super().__init__(period=eval_freq, spacing=schedule)
        self.curve_path = curve_path
        self.n_episodes = n_episodes
        self.total_timesteps = total_timesteps
        self.label = label
        self.print_progress = print_progress
        self.env_kwargs = dict(env_kwargs or {})
        self.step_offset = step_offset
        self.env_id = env_id
        self.rows: list[dict[str, Any]] = []
        self._start = time.perf_counter()

    def act(self) -> None:
        """Evaluate (the schedule of :class:`~baselines.sb3.periodic.RolloutBoundaryCallback`)."""
        self.evaluate()

    def evaluate(self) -> EvaluationResult:
        """Run one held-out evaluation now and record it."""
        result = evaluate_policy(
            make_policy(self.model, self.env_kwargs),
            n_episodes=self.n_episodes,
            env_kwargs=self.env_kwargs,
            env_id=self.env_id,
        )
        summary = result.summary()
        row: dict[str, Any] = {
            "env_steps": self.steps,
            "wall_time_s": round(time.perf_counter() - self._start, 3),
            "episodes": len(result.episodes),
            "success_rate": summary["success_rate"],
            "mean_commands_to_ball": summary["mean_commands_to_ball"],
            "std_commands_to_ball": summary["std_commands_to_ball"],
            "mean_return": summary["mean_return"],
            "falls": int(summary["falls"]),
        }
        self.rows.append(row)
        write_csv_atomic(self.curve_path, self.rows, CURVE_FIELDS)
        for key in ("success_rate", "mean_commands_to_ball", "mean_return", "falls"):
            self.logger.record(f"eval/{key}", float(summary[key]))
        self.logger.dump(self.num_timesteps)  # TensorBoard's x axis: both phases
        if self.print_progress:
            print(
                f"[{self.label}] steps {self.steps:>7d}/{self.total_timesteps}"
                f"  success {result.success_rate:6.1%}"
                f"  commands {result.mean_commands_to_ball:5.1f}"
                f"  return {result.mean_return:6.2f}"
                f"  ({row['wall_time_s']:.0f} s)",
                flush=True,
            )
        return result

    def _on_training_start(self) -> None:
        self._start = time.perf_counter()
        self.schedule(0)  # the model before this phase's first step
