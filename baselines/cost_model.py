"""What a comparison job costs: seconds of one CPU core per unit of work, and a job's estimate.

The constants are measured by ``python benchmarks/compare_cost.py`` (CPU time, so a
loaded machine inflates them less than wall time); the values below are its output on
the project's 2-core VM (docs/benchmarks.md, "The comparison's cost model"). A job's
estimate (:func:`job_estimate`) orders the jobs (longest first, for packing on few
workers) and weights the env steps a running job reports, so the progress bar's
remaining time follows the jobs' own budgets (:class:`baselines.harness.run._Progress`).
Only times depend on them, never a result.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

from aibo_common.progress import step_key
from aibo_common.spec import ENV_ID
from envs import KINEMATIC_ENV_ID

JOB_START_S = 1.0
"""A job's process and set-up: forked from the preloaded server, its env made, its
policy or model loaded, its files written (spawned instead: about 5 s more, the imports)."""

EVAL_STEP_S: Mapping[str, float] = MappingProxyType({ENV_ID: 0.0030, KINEMATIC_ENV_ID: 0.00012})
"""One command of an evaluation or validation episode, the policy's choice included, by env."""

TRAIN_STEP_S: Mapping[str, Mapping[str, float]] = MappingProxyType(
    {
        "ppo": MappingProxyType({ENV_ID: 0.0045, KINEMATIC_ENV_ID: 0.0016}),
        "a2c": MappingProxyType({ENV_ID: 0.0035, KINEMATIC_ENV_ID: 0.0006}),
        "dqn": MappingProxyType({ENV_ID: 0.0040, KINEMATIC_ENV_ID: 0.0011}),
        "qrdqn": MappingProxyType({ENV_ID: 0.0045, KINEMATIC_ENV_ID: 0.0015}),
        "fuzzy": MappingProxyType({ENV_ID: 0.0031, KINEMATIC_ENV_ID: 0.00012}),
    }
)
"""One training env step by learner (an SB3 algorithm's name, or ``"fuzzy"``) and env:
the env, the policy's choice and the learner's updates (SB3's gradient steps; the fuzzy
critic's TD step)."""

DEFAULT_TRAIN_STEP_S: Mapping[str, float] = TRAIN_STEP_S["ppo"]
"""A learner not in :data:`TRAIN_STEP_S` (e.g. the CNN agent) is costed as PPO."""

EPISODE_COMMANDS: Mapping[str, float] = MappingProxyType(
    {"random": 180.0, "fuzzy_ahc_paper": 140.0}
)
"""Mean commands of a held-out episode of agents that mostly fail (an episode that
fails lasts up to 200 commands); others: :data:`GOOD_EPISODE_COMMANDS`, and
:data:`UNTRAINED_EPISODE_COMMANDS` for a learner's first curve point."""

GOOD_EPISODE_COMMANDS = 30.0
"""Mean commands of a held-out episode of an agent that reaches the ball (25-35)."""

UNTRAINED_EPISODE_COMMANDS = 170.0
"""Mean commands of a held-out episode of an untrained network (the curve's step 0)."""

SB3_VALIDATION_SHARE = 0.15
"""Validation env steps of an SB3 best-snapshot selection per training step (25 episodes
every 2500 steps over the second half: about 0.15 at 30 commands an episode)."""


@dataclass(frozen=True)
class JobEstimate:
    """A job's estimated cost.

    Attributes:
        seconds: CPU seconds the whole job takes.
        step_costs: Seconds per reported env step, by :func:`aibo_common.progress.step_key`.
    """

    seconds: float
    step_costs: Mapping[str, float]


def job_estimate(
    agent: str,
    kind: str,
    *,
    budget: int = 0,
    train_env: str = ENV_ID,
    pretrain_budget: int = 0,
    pretrain_env: str = KINEMATIC_ENV_ID,
    curve_points: int = 0,
    curve_episodes: int = 0,
    final_episodes: int = 0,
) -> JobEstimate:
    """The estimated cost of one comparison job.

    Args:
        agent: The agent's name (an SB3 algorithm's for SB3 agents).
        kind: ``"fixed"``, ``"fuzzy"`` or ``"sb3"``.
        budget: Training env steps.
        train_env: The env it trains on.
        pretrain_budget: Env steps on ``pretrain_env`` first.
        pretrain_env: The pre-training env.
        curve_points: Learning-curve evaluations.
        curve_episodes: Held-out episodes per learning-curve evaluation.
        final_episodes: Held-out episodes of the final evaluation.

    Returns:
        Its seconds and the seconds per reported step.
    """
    learner = "fuzzy" if kind == "fuzzy" else agent
    per_step = TRAIN_STEP_S.get(learner, DEFAULT_TRAIN_STEP_S)
    failing = EPISODE_COMMANDS.get(agent)
    final_commands = failing or GOOD_EPISODE_COMMANDS
    step_costs = {step_key("eval", env): seconds for env, seconds in EVAL_STEP_S.items()}
    steps = {step_key("eval", ENV_ID): final_episodes * final_commands}
    if kind != "fixed":
        first = failing or (
            GOOD_EPISODE_COMMANDS if pretrain_budget else UNTRAINED_EPISODE_COMMANDS
        )
        later = failing or GOOD_EPISODE_COMMANDS
        steps[step_key("eval", ENV_ID)] += curve_episodes * (
            first + max(0, curve_points - 1) * later
        )
        for env, count in ((train_env, budget), (pretrain_env, pretrain_budget)):
            key = step_key("train", env)
            step_costs[key] = per_step[env]
            steps[key] = steps.get(key, 0.0) + count
        if kind == "sb3":
            key = step_key("eval", train_env)
            steps[key] = steps.get(key, 0.0) + SB3_VALIDATION_SHARE * budget
    seconds = JOB_START_S + math.fsum(n * step_costs[key] for key, n in steps.items())
    return JobEstimate(seconds=seconds, step_costs=step_costs)
