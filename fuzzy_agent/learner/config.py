r"""The learner's settings (:class:`LearnerConfig`) and the constants its procedure uses.

One dataclass drives both the Python API and the command line
(``python -m fuzzy_agent train``): the CLI flags are its field names
(``--budget-steps``, ``--p-m``, ...), their help texts the field docstrings below,
their defaults the field defaults.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from types import MappingProxyType
from typing import Any, Literal, get_args

import numpy as np

from aibo_common import spec
from envs import KINEMATIC_ENV_ID
from envs.tasks import TASKS
from fuzzy_agent.encodings import ENCODING_KINDS
from fuzzy_agent.genetic import SELECTION_KINDS, check_probability
from fuzzy_agent.learner.fitness import FITNESSES
from fuzzy_agent.learner.fitness import TD_FITNESS_EPSILON as TD_FITNESS_EPSILON
from fuzzy_agent.optimizers import OPTIMIZERS
from fuzzy_agent.td import TD_FORMS, TDForm, check_td_parameters

FitnessKind = Literal["td", "return", "commands"]
"""The ``fitness`` choices: the names of :data:`fuzzy_agent.learner.fitness.FITNESSES`."""
FITNESS_KINDS: tuple[str, ...] = tuple(FITNESSES)
"""The selectable fitness functions (see :mod:`fuzzy_agent.learner.fitness`)."""
SelectionKind = Literal["roulette", "rank", "tournament"]
EncodingKind = Literal["paper", "free"]
ControllerKind = Literal["handcrafted", "remembering"]
"""The ``controller`` choices: the rule bases a run can learn (:data:`CONTROLLER_KINDS`)."""
CONTROLLER_KINDS: tuple[str, ...] = get_args(ControllerKind)
"""The learnable rule bases: the paper's handcrafted one, and the remembering one
(:func:`fuzzy_agent.handcrafted.remembering_actor`)."""
OptimizerKind = Literal["ga", "cmaes"]
"""The ``optimizer`` choices: the names of :data:`fuzzy_agent.optimizers.OPTIMIZERS`."""
OPTIMIZER_KINDS: tuple[str, ...] = tuple(OPTIMIZERS)
"""The selectable optimisers (:data:`fuzzy_agent.optimizers.OPTIMIZERS`)."""


def _check_choices(kind: Any, table: Mapping[str, object], where: str) -> None:
    """Raise ImportError, naming the fix, unless the Literal ``kind`` lists ``table``'s names."""
    listed = get_args(kind)
    if listed != tuple(table):
        raise ImportError(
            f"fuzzy_agent.learner.config: the choices {listed} are not the names of {where} "
            f"{tuple(table)}: list each in both, in the same order (the Literal is the "
            "CLI's choices, the table what runs)"
        )


_check_choices(FitnessKind, FITNESSES, "fuzzy_agent.learner.fitness.FITNESSES")
_check_choices(OptimizerKind, OPTIMIZERS, "fuzzy_agent.optimizers.OPTIMIZERS")
INIT_KINDS: tuple[str, ...] = ("random", "handcrafted")
"""Named initial populations; any other ``init`` value is a path to an actor JSON file."""
RETURN_FITNESS_GAMMA = spec.DEFAULT_GAMMA
"""Discount of the ``"return"`` fitness: the trial env's absorbing discount."""
MAX_TRIAL_COMMANDS = spec.MAX_EPISODE_STEPS
"""Commands per trial before the env's time limit truncates it; the ``"commands"``
fitness counts a failed trial (time limit or fall) as this many commands."""
BALL_SIZE_INPUT = spec.OBSERVATION_NAMES.index("d")
"""Index of the ball-size input (the one ``log_ball_size`` puts on a log axis)."""
TRAINING_SEED_LIMIT = spec.EVAL_SEED_BASE
"""Training env seeds are below this (the held-out evaluation uses the seeds from it on)."""
TRAINING_ENV_IDS: tuple[str, ...] = (
    spec.ENV_ID, KINEMATIC_ENV_ID,
    *(i for t in TASKS.values() for i in (t.env_id, t.twin_id) if t.env_id != spec.ENV_ID),
)  # fmt: skip
"""The envs a run can train on (``env_id``): the MuJoCo env and its kinematic twin
(docs/twin.md), then the task suite's variants and their twins (:mod:`envs.tasks`). All
give the trials the same spaces, reward terms, endings and ``info`` keys; the learner's
own held-out evaluation (``eval_every``) is on the MuJoCo env."""


def fitness_bounds(kind: str) -> tuple[float, float]:
    r"""The range a fitness of ``kind`` can take (what a checkpoint's values are checked against).

    - ``"td"``: :math:`(0, 1 / 10^{-3}]` (:data:`TD_FITNESS_EPSILON`);
    - ``"return"``: :math:`[0, 2 / (1 - \gamma_f)]`: each step before the goal pays at
      most 1, the goal step at most the absorbing value :math:`1 / (1 - \gamma_f)`;
    - ``"commands"``: :math:`[-200, -1]` (:data:`MAX_TRIAL_COMMANDS`).

    Raises:
        ValueError: On an unknown kind.
    """
    if kind == "td":
        return 0.0, 1.0 / TD_FITNESS_EPSILON
    if kind == "return":
        return 0.0, 2.0 / (1.0 - RETURN_FITNESS_GAMMA)
    if kind == "commands":
        return -float(MAX_TRIAL_COMMANDS), -1.0
    raise ValueError(f"fitness kind must be one of {FITNESS_KINDS}, got {kind!r}")


PAPER_SETTINGS: Mapping[str, Any] = MappingProxyType(
    {
        "fitness": "td",
        "td_form": "paper",
        "trials": 2,
        "selection": "roulette",
        "encoding": "paper",
        "log_ball_size": False,
        "final_candidates": 0,
    }
)
"""The paper's learner (Gu & Hu 2002): fitness 1 / TD error, roulette selection, every
membership-function breakpoint a gene, two trials, no final validation."""


@dataclass(frozen=True)
class LearnerConfig:
    """Settings of one AHC training run (immutable; every field validated on creation).

    The defaults are the speed-fitness GA ("Fuzzy GA, speed fitness" in docs/learner.md):
    fitness "commands", rank selection, the free-breakpoint encoding with the ball size on
    a log axis, 4 trials, and a final validation of the top 5. :meth:`paper` gives the
    paper's settings (:data:`PAPER_SETTINGS`) instead.

    Invalid values raise ``ValueError`` naming the field, the value and what is allowed.
    """

    generations: int = 40
    """Maximum number of generations (>= 1)."""
    population: int = 10
    """Individuals per generation, p (>= 2; >= 3 with CMA-ES)."""
    seed: int = 0
    """Run seed (>= 0); every random draw of the run derives from it."""
    budget_steps: int | None = 50_000
    """Env-step (command) budget: a generation starts only if its worst case fits (None: no budget)."""
    patience: int | None = None
    """Stop after this many generations without a new best generation fitness (None: never)."""
    fitness: FitnessKind = "commands"
    """"td" (the paper's 1 / mean |TD error|), "return" (discounted absorbing return) or "commands" (minus the mean commands to the ball, a failure counted as 200)."""
    td_form: TDForm = "paper"
    """Critic update: "paper" (equations 8, 9 as printed) or "textbook" TD(lambda)."""
    init: str = "random"
    """Generation 0: "random", "handcrafted", or an actor JSON path (that actor plus mutated copies)."""
    trials: int = 4
    """Trials (episodes) per individual and generation (>= 1)."""
    shared_trials: bool = True
    """All individuals of a generation meet the same trial seeds (common random numbers)."""
    beta: float = 0.1
    """Critic learning rate."""
    gamma: float = 0.9
    """Critic discount."""
    lam: float = 0.7
    """Trace decay lambda (0: TD(0))."""
    p_c: float = 0.7
    """GA: crossover probability per parent pair."""
    p_m: float = 0.15
    """GA (and the mutated copies of an init actor): mutation probability per gene."""
    sigma_fraction: float = 0.05
    """GA: mutation standard deviation as a fraction of each gene's input range, in (0, 1]."""
    elite: int = 2
    """GA: fittest individuals copied unchanged into the next generation (< population)."""
    min_evaluations: int = 3
    """Evaluations an archived individual needs to be the best controller."""
    eval_every: int = 0
    """Held-out evaluation of the best actor every this many generations and after the last (0: never); logging only."""
    eval_episodes: int = 20
    """Episodes of that held-out evaluation."""
    workers: int = 1
    """Processes evaluating the population (the result does not depend on it)."""
    optimizer: OptimizerKind = "ga"
    """Search over the actor's genes: "ga" (the paper's genetic algorithm) or "cmaes" (CMA-ES)."""
    cmaes_sigma0: float = 0.2
    """CMA-ES: initial step size as a fraction of each gene's input range, in (0, 1]."""
    selection: SelectionKind = "rank"
    """GA reproduction: "roulette" (the paper's; needs a positive fitness), "rank" (linear ranking) or "tournament"."""
    tournament_size: int = 2
    """GA: entrants per tournament with selection "tournament" (>= 1)."""
    encoding: EncodingKind = "free"
    """Genes: "paper" (every quadruple, 24 genes, repaired) or "free" (only the free breakpoints, 8 genes)."""
    log_ball_size: bool = True
    """With encoding "free": the ball-size genes are log(1 + d) instead of pixels."""
    final_candidates: int = 5
    """After training, re-evaluate this many top archived individuals on validation seeds and keep the best (0: off)."""
    validation_episodes: int = 40
    """Episodes of that validation (training seeds, disjoint from the run's trial seeds)."""
    env_id: str = spec.ENV_ID
    """Gymnasium id the trials and the final validation run on: "AiboApproachBall-v0" (MuJoCo) or "AiboApproachBallKinematic-v0" (its twin); held-out evaluations (eval_every) stay on AiboApproachBall-v0."""
    controller: ControllerKind = "handcrafted"
    """The rule base learned: "handcrafted" (the paper's 3 x 3 rules on [theta, d]) or "remembering" (fuzzy_agent.memory: 3 x 4 rules on theta and d_or_lost, a memory of the last sighting); "init handcrafted" starts from its handcrafted actor."""

    def __post_init__(self) -> None:
        _check_int("generations", self.generations, 1)
        _check_int("population", self.population, 2)
        _check_int("seed", self.seed, 0)
        if self.budget_steps is not None:
            _check_int("budget_steps", self.budget_steps, 1)
        if self.patience is not None:
            _check_int("patience", self.patience, 1)
        _check_choice("fitness", self.fitness, FITNESS_KINDS)
        _check_choice("td_form", self.td_form, TD_FORMS)
        _check_choice("optimizer", self.optimizer, OPTIMIZER_KINDS)
        OPTIMIZERS[self.optimizer].check_config(self)
        if not isinstance(self.init, str) or not self.init:
            raise ValueError(
                f"init must be one of {INIT_KINDS} or an actor JSON path, got {self.init!r}"
            )
        if self.init not in INIT_KINDS and not Path(self.init).is_file():
            raise ValueError(
                f"init must be one of {INIT_KINDS} or the path of an existing actor JSON "
                f"file, got {self.init!r}"
            )
        _check_int("trials", self.trials, 1)
        if not isinstance(self.shared_trials, bool):
            raise ValueError(f"shared_trials must be a bool, got {self.shared_trials!r}")
        check_td_parameters(self.beta, self.gamma, self.lam, self.td_form)
        check_probability("p_c", self.p_c)
        check_probability("p_m", self.p_m)
        _check_fraction("sigma_fraction", self.sigma_fraction)
        _check_fraction("cmaes_sigma0", self.cmaes_sigma0)
        _check_int("elite", self.elite, 0)
        if self.elite >= self.population:
            raise ValueError(f"elite must be < population ({self.population}), got {self.elite}")
        _check_int("min_evaluations", self.min_evaluations, 1)
        _check_int("eval_every", self.eval_every, 0)
        _check_int("eval_episodes", self.eval_episodes, 1)
        _check_int("workers", self.workers, 1)
        _check_choice("selection", self.selection, SELECTION_KINDS)
        _check_int("tournament_size", self.tournament_size, 1)
        _check_choice("encoding", self.encoding, ENCODING_KINDS)
        if not isinstance(self.log_ball_size, bool):
            raise ValueError(f"log_ball_size must be a bool, got {self.log_ball_size!r}")
        if self.log_ball_size and self.encoding != "free":
            raise ValueError(
                f"log_ball_size needs encoding 'free', got encoding {self.encoding!r}: "
                "set log_ball_size=False (--no-log-ball-size) with encoding 'paper'"
            )
        if (
            self.optimizer == "ga"
            and self.selection == "roulette"
            and not FITNESSES[self.fitness].non_negative
        ):
            non_negative = " or ".join(repr(k) for k, f in FITNESSES.items() if f.non_negative)
            raise ValueError(
                f"selection 'roulette' needs a positive fitness; fitness {self.fitness!r} is "
                f"negative: use selection 'rank' or 'tournament', or fitness {non_negative}"
            )
        _check_int("final_candidates", self.final_candidates, 0)
        _check_int("validation_episodes", self.validation_episodes, 1)
        check_env_id("env_id", self.env_id)
        _check_choice("controller", self.controller, CONTROLLER_KINDS)
        if self.budget_steps is not None:
            self.check_budget("budget_steps", self.budget_steps)

    @property
    def generation_worst_case(self) -> int:
        """Most env steps one generation can take."""
        return self.population * self.trials * MAX_TRIAL_COMMANDS

    def check_budget(self, name: str, steps: int) -> None:
        """Raise ValueError, naming ``name``, if a budget of ``steps`` cannot fit one generation."""
        if steps < self.generation_worst_case:
            raise ValueError(
                f"{name}={steps} cannot fit one generation: its worst case is population x "
                f"trials x {MAX_TRIAL_COMMANDS} = {self.generation_worst_case}"
            )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict of every field."""
        return asdict(self)

    @classmethod
    def paper(cls, **overrides: Any) -> LearnerConfig:
        """The paper's variant (:data:`PAPER_SETTINGS`), with ``overrides`` on top.

        Args:
            overrides: Any other fields, e.g. ``seed=3`` or ``fitness="return"``.
        """
        return cls(**{**PAPER_SETTINGS, **overrides})

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> LearnerConfig:
        """Rebuild from :meth:`to_dict` output; unknown keys raise ValueError."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"unknown config fields {unknown}; allowed: {sorted(known)}")
        return cls(**data)


def _check_int(name: str, value: object, minimum: int) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value!r}")


def check_env_id(name: str, value: object) -> None:
    """Raise ValueError, naming ``name`` and the value, unless it is one of :data:`TRAINING_ENV_IDS`."""
    if value not in TRAINING_ENV_IDS:
        raise ValueError(
            f"{name} must be one of {TRAINING_ENV_IDS} (the MuJoCo env and its kinematic "
            f"twin), got {value!r}"
        )


def _check_choice(name: str, value: object, allowed: tuple[str, ...]) -> None:
    if value not in allowed:
        raise ValueError(f"{name} must be one of {allowed}, got {value!r}")


def _check_fraction(name: str, value: object) -> None:
    if not (isinstance(value, (int, float)) and not isinstance(value, bool) and 0 < value <= 1):
        raise ValueError(f"{name} must be in (0, 1], got {value!r}")
