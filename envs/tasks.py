"""The task suite: registered variants of the ball-approach task, of rising difficulty.

Each variant is a Gymnasium id of its own, with its own version, registered with the
keyword arguments below on the same entry point as ``AiboApproachBall-v0`` (and its
kinematic twin's id with the same kwargs), so ``gym.make("AiboApproachBallObstacles-v0")``
is ``gym.make("AiboApproachBall-v0", num_obstacles=2)`` under a name that will not change
meaning: a new variant is a new id, never a change of an existing one, and the v0 ids
are frozen (``tests/test_v0_frozen.py``).

| id | kwargs | what makes it harder | twin |
|---|---|---|---|
| `AiboApproachBall-v0` | none | the paper's task | faithful (greedy 100 % / 25.2 commands on both, 1,000 episodes) |
| `AiboApproachBallRandomDynamics-v0` | `randomize_dynamics=True` | foot friction, torso mass and servo gains drawn per episode | faithful within the transfer targets (+2.8 % commands) |
| `AiboApproachBallFar-v0` | `ball_distance_range=(2.5, 3.5)` | the ball starts 2.5-3.5 m away (the env's limit), so it is small and often out of sight | its camera model is fitted on 0.15-3.5 m; the transfer on this range is not measured |
| `AiboApproachBallObstacles-v0` | `num_obstacles=2` | two robot-sized cylinders, the first between robot and ball | **not faithful**: +11 points of greedy success (docs/twin.md): obstacle contacts topple MuJoCo's robot more often |

The twin of each is ``<name>Kinematic-v0`` (e.g. ``AiboApproachBallObstaclesKinematic-v0``),
for pre-training where it transfers. This module imports neither MuJoCo nor Gymnasium.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from aibo_common.spec import ENV_ID

KINEMATIC_ENV_ID = "AiboApproachBallKinematic-v0"
"""The kinematic twin of ``AiboApproachBall-v0`` (``envs.kinematic``)."""


@dataclass(frozen=True)
class TaskVariant:
    """One task of the suite.

    Attributes:
        env_id: Its MuJoCo id.
        twin_id: Its kinematic twin's id (the same kwargs).
        kwargs: The ``gym.make`` keyword arguments it is registered with.
        description: What makes it harder, in one line.
        twin_faithful: Whether results on the twin carry over (measured in docs/twin.md).
    """

    env_id: str
    twin_id: str
    kwargs: Mapping[str, Any] = field(default_factory=dict)
    description: str = ""
    twin_faithful: bool = True


TASKS: Mapping[str, TaskVariant] = MappingProxyType({
    task.env_id: task
    for task in (
        TaskVariant(ENV_ID, KINEMATIC_ENV_ID, MappingProxyType({}),
                    "the paper's task (ball 0.5-3 m away, any bearing, no obstacle)"),
        TaskVariant("AiboApproachBallRandomDynamics-v0", "AiboApproachBallRandomDynamicsKinematic-v0",
                    MappingProxyType({"randomize_dynamics": True}),
                    "foot friction, torso mass and servo gains drawn at each reset"),
        TaskVariant("AiboApproachBallFar-v0", "AiboApproachBallFarKinematic-v0",
                    MappingProxyType({"ball_distance_range": (2.5, 3.5)}),
                    "the ball starts 2.5-3.5 m away: small and often out of sight"),
        TaskVariant("AiboApproachBallObstacles-v0", "AiboApproachBallObstaclesKinematic-v0",
                    MappingProxyType({"num_obstacles": 2}),
                    "two robot-sized cylinders, the first between robot and ball",
                    twin_faithful=False),
    )
})  # fmt: skip
"""The suite's tasks by MuJoCo id, in order of rising difficulty (measured: docs/baselines.md)."""


def task_variant(env_id: str) -> TaskVariant:
    """The task registered as ``env_id``.

    Raises:
        KeyError: With the known ids if there is none.
    """
    if env_id not in TASKS:
        raise KeyError(f"unknown task {env_id!r}; tasks: {', '.join(TASKS)}")
    return TASKS[env_id]


TWIN_IDS: tuple[str, ...] = tuple(t.twin_id for t in TASKS.values())
"""Every twin id of the suite (the first is ``AiboApproachBallKinematic-v0``)."""
