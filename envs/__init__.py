"""Gymnasium environments of the Gu & Hu (2002) ball-approach task.

Importing this package registers ``AiboApproachBall-v0`` (by string entry point: MuJoCo
is imported only when the env is made)::

    import gymnasium as gym
    import envs  # noqa: F401  (registers the env)

    env = gym.make("AiboApproachBall-v0")

Without the import, ``gym.make("envs:AiboApproachBall-v0")`` imports it first. The
task's shared facts (command names, image size, episode length, evaluation seeds) are
in :mod:`aibo_common.spec`, which imports neither MuJoCo nor Gymnasium.

On a Linux machine without a display, importing this package also sets ``MUJOCO_GL`` to
a headless OpenGL back-end (EGL, else OSMesa) unless the user set it, so ``rgb_array``
rendering works there (see :mod:`envs.rendering`). This must happen before MuJoCo is
imported, which is why it happens here.
"""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING, Any

from gymnasium.envs.registration import register, registry

from aibo_common.spec import ENV_ID, MAX_EPISODE_STEPS
from envs.rendering import choose_headless_gl
from envs.tasks import KINEMATIC_ENV_ID, TASKS

choose_headless_gl()

if TYPE_CHECKING:
    from envs.aibo_approach_ball_v0 import AiboApproachBallEnv

__all__ = [
    "TASKS",
    "AiboApproachBallEnv",
    "ENV_ID",
    "KINEMATIC_ENV_ID",
    "KINEMATIC_V1_ENV_ID",
    "MAX_EPISODE_STEPS",
]

if ENV_ID not in registry:
    register(
        id=ENV_ID,
        entry_point="envs.aibo_approach_ball_v0:AiboApproachBallEnv",
        max_episode_steps=MAX_EPISODE_STEPS,
    )


def __getattr__(name: str) -> Any:
    # The env class is imported on first use, so ``import envs`` stays MuJoCo-free.
    if name == "AiboApproachBallEnv":
        from envs.aibo_approach_ball_v0 import AiboApproachBallEnv

        return AiboApproachBallEnv
    raise AttributeError(f"module 'envs' has no attribute {name!r}")


KINEMATIC_V1_ENV_ID = "AiboApproachBallKinematic-v1"
"""The twin with the MuJoCo env's rule for a goal step that falls (no success); else v0."""

# v0 stays supported (frozen; the twin-pretrained agents use it): no "out of date" warning
# from Gymnasium each time it is made (the versions' difference: the twin's docstring).
warnings.filterwarnings(
    "ignore", message=f".*{KINEMATIC_ENV_ID} is out of date", category=DeprecationWarning
)
for _id, _suffix in ((KINEMATIC_ENV_ID, ""), (KINEMATIC_V1_ENV_ID, "V1")):
    if _id not in registry:
        register(
            id=_id,
            entry_point=f"envs.kinematic.env:AiboApproachBallKinematic{_suffix}Env",
            vector_entry_point=(
                f"envs.kinematic.vector_env:AiboApproachBallKinematic{_suffix}VectorEnv"
            ),
            max_episode_steps=MAX_EPISODE_STEPS,
        )

# The task suite's variants (envs.tasks): new ids with their kwargs, the v0 ids untouched.
# Their twins are new ids too, so they get the twin's current rule (v1's).
for _task in TASKS.values():
    if _task.env_id == ENV_ID:
        continue
    if _task.env_id not in registry:
        register(
            id=_task.env_id,
            entry_point="envs.aibo_approach_ball_v0:AiboApproachBallEnv",
            max_episode_steps=MAX_EPISODE_STEPS,
            kwargs=dict(_task.kwargs),
        )
    if _task.twin_id not in registry:
        register(
            id=_task.twin_id,
            entry_point="envs.kinematic.env:AiboApproachBallKinematicV1Env",
            vector_entry_point="envs.kinematic.vector_env:AiboApproachBallKinematicV1VectorEnv",
            max_episode_steps=MAX_EPISODE_STEPS,
            kwargs=dict(_task.kwargs),
        )
