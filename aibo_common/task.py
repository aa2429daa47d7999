r"""The ball-approach task: reward, termination and the absorbing value, in one object.

As in dm_control's locomotion tasks (``tasks/go_to_target.py``), the episode logic lives
on a small task object, apart from the physics: the env measures (ball pixels, a fall)
and asks the task what the step pays and whether it ends the episode. The three episode
endings are rows of one table, :data:`ENDING_RULES`, not branches of the code.

Pure Python: neither MuJoCo nor Gymnasium is imported, so a learner can use the same
object to score returns (for instance :meth:`BallApproachTask.absorbing_value`).

With $d$ the ball's pixel count, $N$ the camera's pixel count, $d^\ast$ the goal size
and $\gamma$ the discount, a step pays

.. math::

    r = \frac{d}{N} + b, \qquad
    b = \begin{cases}
        V^\ast - \frac{d}{N} & \text{if } d \ge d^\ast \text{, the ending pays the
        absorbing value and the robot did not fall,} \\
        0 & \text{otherwise,}
    \end{cases}
    \qquad V^\ast = \frac{d^\ast / N}{1-\gamma},

so the goal step pays $V^\ast$ in all, whatever its ball size: the discounted value of
the goal size's reward at every step for ever, what staying at the ball pays counted
from the goal size. Reaching the ball one step sooner is then always worth more (every
step before the goal pays $d/N < d^\ast/N$), and hovering below the goal size for ever
is worth less than reaching it. (Until 2026-12-16 it was counted
from the goal step's own ball size, $\frac{d/N}{1-\gamma} - \frac{d}{N}$, which paid
for a big last frame rather than for reaching the ball sooner: within one controller
the return correlated 0.91 with the final ball size and only -0.45 with the commands.)
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from aibo_common.spec import (
    CAMERA_PIXELS,
    DEFAULT_GAMMA,
    DEFAULT_GOAL_BALL_PIXELS,
    EPISODE_ENDINGS,
    EpisodeEnding,
    default_goal_ball_pixels,
)
from aibo_common.validation import check_choice, check_float, check_int

__all__ = [
    "ENDING_RULES",
    "REWARD_TERMS",
    "DEFAULT_GOAL_BALL_PIXELS",
    "BallApproachTask",
    "EndingRule",
    "StepOutcome",
]

REWARD_TERMS = ("reward_ball_size", "reward_terminal_bonus")
"""Names of the reward's terms, as they appear in the env's ``info`` (the reward is their sum)."""


@dataclass(frozen=True)
class EndingRule:
    """What reaching the goal size does under one episode ending.

    Attributes:
        terminates_on_goal: Whether the step that reaches the goal ends the episode.
        pays_absorbing_value: Whether that step also pays the terminal bonus $b$, making
            its reward the value of staying at the ball for ever (only if the episode
            ends there, and never after a fall).
        description: One line for documentation.
    """

    terminates_on_goal: bool
    pays_absorbing_value: bool
    description: str

    def __post_init__(self) -> None:
        if self.pays_absorbing_value and not self.terminates_on_goal:
            raise ValueError("an ending that pays the absorbing value must terminate at the goal")


ENDING_RULES: Mapping[EpisodeEnding, EndingRule] = MappingProxyType(
    {
        "absorbing": EndingRule(
            terminates_on_goal=True,
            pays_absorbing_value=True,
            description="ends at the ball; that step pays what staying at the goal size would",
        ),
        "terminate": EndingRule(
            terminates_on_goal=True,
            pays_absorbing_value=False,
            description="ends at the ball (the paper's trial)",
        ),
        "continue": EndingRule(
            terminates_on_goal=False,
            pays_absorbing_value=False,
            description="never ends at the ball; the time limit ends the episode",
        ),
    }
)
"""The episode endings, one rule each (keys in the order of ``spec.EPISODE_ENDINGS``)."""

if tuple(ENDING_RULES) != EPISODE_ENDINGS:  # pragma: no cover - a contract check
    raise ImportError(
        f"aibo_common.task.ENDING_RULES {tuple(ENDING_RULES)} != aibo_common.spec."
        f"EPISODE_ENDINGS {EPISODE_ENDINGS}: give every ending one rule, in the same order"
    )


@dataclass(frozen=True)
class StepOutcome:
    """What one step pays and whether it ends the episode.

    Attributes:
        reward: The step's reward, the sum of ``terms``.
        terms: The reward's terms by name (:data:`REWARD_TERMS`).
        terminated: Whether the episode ends (a fall, or the goal under a terminating
            ending).
        success: Whether the step reaches the ball: the goal size without a fall (a step
            that reaches the ball and falls is a fall, under every ending).
    """

    reward: float
    terms: dict[str, float] = field(default_factory=dict)
    terminated: bool = False
    success: bool = False


@dataclass(frozen=True, init=False)
class BallApproachTask:
    r"""Reward, termination and absorbing value of the ball-approach task.

    Args:
        goal_ball_pixels: Ball size $d^\ast$ (px) that counts as reaching the ball,
            in ``1..camera_pixels``; None (the default): the share
            :data:`aibo_common.spec.GOAL_IMAGE_SHARE` of the image
            (:func:`aibo_common.spec.default_goal_ball_pixels`, 1500 for 88 x 60).
        episode_ending: One of :data:`ENDING_RULES`' keys.
        gamma: Discount $\gamma \in [0, 1)$ of the absorbing value.
        camera_pixels: Pixels $N$ of the camera image (the reward's scale); the env
            passes its camera's, read from the model.

    Raises:
        TypeError, ValueError: If an argument is of the wrong type or out of range.
    """

    goal_ball_pixels: int
    episode_ending: EpisodeEnding
    gamma: float
    camera_pixels: int

    def __init__(
        self,
        goal_ball_pixels: int | None = None,
        episode_ending: EpisodeEnding = "absorbing",
        gamma: float = DEFAULT_GAMMA,
        camera_pixels: int = CAMERA_PIXELS,
    ) -> None:
        # Frozen: store the checked values in their plain types.
        pixels = check_int("camera_pixels", camera_pixels, 1)
        goal = (
            default_goal_ball_pixels(pixels)
            if goal_ball_pixels is None
            else check_int("goal_ball_pixels", goal_ball_pixels, 1, pixels)
        )
        check_choice("episode_ending", episode_ending, EPISODE_ENDINGS)
        checked_gamma = check_float("gamma", gamma, 0.0, 1.0, high_open=True)
        for name, value in (
            ("goal_ball_pixels", goal),
            ("episode_ending", episode_ending),
            ("gamma", checked_gamma),
            ("camera_pixels", pixels),
        ):
            object.__setattr__(self, name, value)

    @property
    def rule(self) -> EndingRule:
        """The rule of this task's episode ending."""
        return ENDING_RULES[self.episode_ending]

    def ball_size_reward(self, ball_pixels: int) -> float:
        r"""The paper's reward $d / N$: the ball's share of the image (0 when not seen)."""
        return ball_pixels / self.camera_pixels

    def goal_reached(self, ball_pixels: int) -> bool:
        r"""Whether the ball fills the goal size, $d \ge d^\ast$."""
        return ball_pixels >= self.goal_ball_pixels

    def absorbing_value(self, reward: float) -> float:
        r"""Discounted value $\frac{r}{1-\gamma}$ of receiving ``reward`` at every step for ever."""
        return reward / (1.0 - self.gamma)

    @property
    def goal_value(self) -> float:
        r"""What a goal step pays in all, $V^\ast = \frac{d^\ast/N}{1-\gamma}$.

        The same for every goal step (it does not depend on the step's own ball size).
        Paid by endings whose rule has ``pays_absorbing_value`` (see
        :meth:`step_reward`): the step's terminal bonus is ``goal_value - d / N``.
        """
        return self.absorbing_value(self.ball_size_reward(self.goal_ball_pixels))

    def step_reward(self, ball_pixels: int, reached: bool, fell: bool) -> StepOutcome:
        """What a step pays, and whether the episode ends.

        Args:
            ball_pixels: The ball's pixel count $d$ after the step.
            reached: Whether the ball fills the goal size (:meth:`goal_reached`).
            fell: Whether the robot fell (always ends the episode, never pays a bonus).
        """
        rule = self.rule
        ball_term = self.ball_size_reward(ball_pixels)
        at_goal = reached and rule.terminates_on_goal
        pays = at_goal and rule.pays_absorbing_value and not fell
        bonus = self.goal_value - ball_term if pays else 0.0
        terms = dict(zip(REWARD_TERMS, (ball_term, bonus), strict=True))
        return StepOutcome(
            reward=ball_term + bonus,
            terms=terms,
            terminated=fell or at_goal,
            success=reached and not fell,
        )

    def no_reward(self) -> dict[str, float]:
        """The reward terms of a reset (all zero)."""
        return dict.fromkeys(REWARD_TERMS, 0.0)
