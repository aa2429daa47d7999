r"""The fitness functions of the learner: one table, :data:`FITNESSES`.

An individual's fitness is computed from what its trials produced
(:class:`~fuzzy_agent.learner.trials.IndividualResult`); ``LearnerConfig.fitness`` names
the function. The table is the one list of them: the config's choices
(``FitnessKind``, ``--fitness``) are checked against it at import, and
:meth:`~fuzzy_agent.learner.trials.IndividualResult.fitness` looks the name up in it.
Adding a fitness is one entry here and its name in ``FitnessKind``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Protocol

import numpy as np

TD_FITNESS_EPSILON = 1e-3
r"""The small constant in the ``"td"`` fitness :math:`1 / (\overline{|\varepsilon|} + 10^{-3})`."""


class TrialFigures(Protocol):
    """What a fitness function reads of an individual's trials."""

    @property
    def steps(self) -> int:
        """Env steps (commands) used."""

    @property
    def abs_td_sum(self) -> float:
        r"""Sum of :math:`|\varepsilon|` over all steps."""

    @property
    def fitness_returns(self) -> tuple[float, ...]:
        """Discounted return of each trial under the absorbing env reward."""

    @property
    def mean_commands(self) -> float:
        """Mean commands to the ball, a failure counted as the episode limit."""


@dataclass(frozen=True)
class Fitness:
    """One fitness function.

    Attributes:
        name: Its ``LearnerConfig.fitness`` name.
        of: The fitness of an individual's trials (higher is better).
        non_negative: Whether it is never below 0 (roulette selection needs that).
        description: One line for documentation.
    """

    name: str
    of: Callable[[TrialFigures], float]
    non_negative: bool
    description: str


def td_fitness(trials: TrialFigures) -> float:
    r"""The paper's :math:`f = 1 / (\overline{|\varepsilon|} + 10^{-3})`, over all steps."""
    return 1.0 / (trials.abs_td_sum / max(trials.steps, 1) + TD_FITNESS_EPSILON)


def return_fitness(trials: TrialFigures) -> float:
    """The mean discounted return of the trials under the absorbing env reward."""
    return float(np.mean(trials.fitness_returns))


def commands_fitness(trials: TrialFigures) -> float:
    r""":math:`f = -\bar C`: minus the mean commands to the ball (a failure counts 200)."""
    return -trials.mean_commands


FITNESSES: Mapping[str, Fitness] = MappingProxyType(
    {
        fitness.name: fitness
        for fitness in (
            Fitness("td", td_fitness, True, "the paper's 1 / mean |TD error|"),
            Fitness("return", return_fitness, True, "discounted absorbing return"),
            Fitness("commands", commands_fitness, False, "minus the mean commands to the ball"),
        )
    }
)
"""The fitness functions by name (``LearnerConfig.fitness``)."""
