"""Gymnasium environments of the Gu & Hu (2002) ball-approach task.

Importing this package registers ``AiboApproachBall-v0``::

    import gymnasium as gym
    import envs  # noqa: F401  (registers the env)

    env = gym.make("AiboApproachBall-v0")

Without the import, ``gym.make("envs:AiboApproachBall-v0")`` imports it first.
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

from envs.aibo_approach_ball_v0 import AiboApproachBallEnv

__all__ = ["AiboApproachBallEnv", "ENV_ID", "MAX_EPISODE_STEPS"]

ENV_ID = "AiboApproachBall-v0"
MAX_EPISODE_STEPS = 200
"""Commands per episode before the ``TimeLimit`` truncates it."""

if ENV_ID not in registry:
    register(
        id=ENV_ID,
        entry_point="envs.aibo_approach_ball_v0:AiboApproachBallEnv",
        max_episode_steps=MAX_EPISODE_STEPS,
    )
