"""Fuzzy logic controllers of Gu & Hu (IFAC 2002) for the AIBO approach-the-ball task.

The inference core: trapezoidal sets (:mod:`~fuzzy_agent.terms`) forming
partitions of unity (:mod:`~fuzzy_agent.variables`), a rule table
(:mod:`~fuzzy_agent.rules`), the Mamdani actor with singleton outputs
(:mod:`~fuzzy_agent.actor`, equation 2), the Takagi-Sugeno critic
(:mod:`~fuzzy_agent.critic`, equation 6), the handcrafted controller
(:mod:`~fuzzy_agent.handcrafted`), JSON/FLL files (:mod:`~fuzzy_agent.io`) and
figure-6 style plots (:mod:`~fuzzy_agent.plots`, imported on demand because it
needs matplotlib). The actor-critic/GA learner builds on this API.
"""

from fuzzy_agent.actor import FuzzyActor
from fuzzy_agent.critic import FuzzyCritic
from fuzzy_agent.handcrafted import Command, handcrafted_actor, handcrafted_inputs
from fuzzy_agent.io import load, load_actor, load_critic, save, save_fll, to_fll
from fuzzy_agent.outputs import SingletonOutput
from fuzzy_agent.rules import RuleTable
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
    "Command",
    "FuzzyActor",
    "FuzzyCritic",
    "InputVariable",
    "RuleTable",
    "SingletonOutput",
    "Trapezoid",
    "handcrafted_actor",
    "handcrafted_inputs",
    "inputs_from_vector",
    "inputs_to_vector",
    "load",
    "load_actor",
    "load_critic",
    "parameter_bounds",
    "partition_from_breakpoints",
    "partition_problem",
    "repair_partition",
    "save",
    "save_fll",
    "to_fll",
    "trapezoid",
]
