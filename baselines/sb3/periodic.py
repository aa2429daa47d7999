"""One schedule for the SB3 callbacks that act every so many env steps, on rollout boundaries.

Used by the held-out learning curve (:class:`baselines.sb3.evaluation.HeldOutEvalCallback`) and the
best-snapshot selection (:class:`baselines.sb3.selection.KeepBestOnValidation`).
"""

from __future__ import annotations

import sys

from stable_baselines3.common.callbacks import BaseCallback

from baselines.harness.contract import EvalSchedule, next_eval_point


class RolloutBoundaryCallback(BaseCallback):
    """Call :meth:`act` at the first rollout boundary at or after each scheduled step, and at the end.

    A rollout boundary comes after the previous rollout's gradient updates (PPO and A2C;
    every ``train_freq`` env steps for DQN), so the policy acted on is the one trained on
    every step so far, and PPO's points fall on whole rollouts. Steps are this phase's env
    steps over all training envs (:attr:`steps`: the model's minus :attr:`step_offset`).
    The first scheduled step is set with :meth:`schedule`, then one every ``period`` env
    steps (or, with ``spacing="doubling"``, at ``period`` times 1, 2, 4, ...:
    :func:`baselines.harness.contract.next_eval_point`); when training ends, :meth:`act`
    runs once more unless it just ran at the last step.
    """

    def __init__(self, period: int, verbose: int = 0, spacing: EvalSchedule = "linear") -> None:
        """Set up the schedule.

        Args:
            period: Env steps between acts (<= 0: only the first scheduled step and the end).
            verbose: SB3's verbosity of the callback.
            spacing: ``"linear"`` (every ``period``) or ``"doubling"``.
        """
        super().__init__(verbose=verbose)
        self.period = period
        self.spacing = spacing
        self.step_offset = 0
        self._next = 0
        self._last_acted: int | None = None

    @property
    def eval_freq(self) -> int:
        """Env steps between acts, as SB3's evaluation callbacks name it (``period``)."""
        return self.period

    @property
    def steps(self) -> int:
        """Env steps of this phase so far (the model's minus ``step_offset``)."""
        return self.num_timesteps - self.step_offset

    def schedule(self, first: int) -> None:
        """Act first at the first rollout boundary at or after ``first`` steps of this phase."""
        self._next = first

    def act(self) -> None:
        """What to do at a scheduled step (subclasses)."""
        raise NotImplementedError

    def _act_now(self) -> None:
        self.act()
        self._last_acted = self.steps

    def _on_step(self) -> bool:
        return True

    def _on_rollout_start(self) -> None:
        if self.steps >= self._next:
            self._act_now()
            if self.period <= 0:
                self._next = sys.maxsize
            while self._next <= self.steps:
                if self.spacing == "doubling":
                    self._next = next_eval_point(self._next, self.period, "doubling")
                else:
                    self._next += self.period

    def _on_training_end(self) -> None:
        if self._last_acted != self.steps:
            self._act_now()
