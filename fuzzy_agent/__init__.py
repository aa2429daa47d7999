"""Fuzzy logic controllers of Gu & Hu (IFAC 2002) for the AIBO approach-the-ball task.

The inference core: trapezoidal sets (:mod:`~fuzzy_agent.terms`) forming
partitions of unity (:mod:`~fuzzy_agent.variables`), a rule table
(:mod:`~fuzzy_agent.rules`), the Mamdani actor with singleton outputs
(:mod:`~fuzzy_agent.actor`, equation 2), the Takagi-Sugeno critic
(:mod:`~fuzzy_agent.critic`, equation 6), the handcrafted controller
(:mod:`~fuzzy_agent.handcrafted`), JSON/FLL files (:mod:`~fuzzy_agent.io`) and
figure-6 style plots (:mod:`~fuzzy_agent.plots`, imported on demand because it
needs matplotlib). The learner: TD(lambda) critic learning (:mod:`~fuzzy_agent.td`,
equations 5-9), the genetic algorithm (:mod:`~fuzzy_agent.genetic`), the optimisers
behind one ask/tell interface (:mod:`~fuzzy_agent.optimizers`: the GA and CMA-ES), the
AHC procedure with its config, checkpoints and logs (:mod:`~fuzzy_agent.learner`;
command line ``python -m fuzzy_agent``, see docs/learner.md) and actors as policies
(:mod:`~fuzzy_agent.policy`).
"""

from fuzzy_agent.actor import FuzzyActor
from fuzzy_agent.critic import FuzzyCritic
from fuzzy_agent.handcrafted import (
    Command,
    handcrafted_actor,
    handcrafted_critic,
    handcrafted_inputs,
)
from fuzzy_agent.io import load, load_actor, load_critic, save, save_fll, to_fll
from fuzzy_agent.learner import LearnerConfig, TrainResult, train
from fuzzy_agent.optimizers import CMAESOptimizer, GeneticOptimizer, Optimizer
from fuzzy_agent.outputs import SingletonOutput
from fuzzy_agent.policy import as_policy, load_policy
from fuzzy_agent.rules import RuleTable
from fuzzy_agent.td import TDLearner
from fuzzy_agent.terms import Trapezoid, trapezoid
from fuzzy_agent.variables import (
    MIN_OVERLAP_FRACTION,
    InputVariable,
    inputs_from_vector,
    inputs_to_vector,
    parameter_bounds,
    partition_from_breakpoints,
    partition_problem,
    repair_partition,
)

__all__ = [
    "MIN_OVERLAP_FRACTION",
    "CMAESOptimizer",
    "Command",
    "FuzzyActor",
    "FuzzyCritic",
    "GeneticOptimizer",
    "InputVariable",
    "LearnerConfig",
    "Optimizer",
    "RuleTable",
    "SingletonOutput",
    "TDLearner",
    "TrainResult",
    "Trapezoid",
    "as_policy",
    "handcrafted_actor",
    "handcrafted_critic",
    "handcrafted_inputs",
    "inputs_from_vector",
    "inputs_to_vector",
    "load",
    "load_actor",
    "load_critic",
    "load_policy",
    "parameter_bounds",
    "partition_from_breakpoints",
    "partition_problem",
    "repair_partition",
    "save",
    "save_fll",
    "to_fll",
    "train",
    "trapezoid",
]
