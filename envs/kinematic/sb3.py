"""The twin's batch as a Stable-Baselines3 ``VecEnv`` (SB3's same-step autoreset).

SB3 resets a finished env inside the step that ended it and passes the last observation
as ``info["terminal_observation"]`` (and ``info["TimeLimit.truncated"]``); this adapter
does that directly on :class:`envs.kinematic.simulator.TwinBatch`, so PPO or DQN train
on ``n`` twins without ``n`` Python env objects::

    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor
    from envs.kinematic.sb3 import TwinVecEnv

    model = PPO("MlpPolicy", VecMonitor(TwinVecEnv(16, seed=0)), gamma=0.99)

Observations are the raw ``[theta, d]``; scale them as the baselines do (e.g. SB3's
``VecNormalize``, or :func:`baselines.sb3.wrappers.scale_observation` in a ``VecEnvWrapper``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvStepReturn

from aibo_common.spec import MAX_EPISODE_STEPS
from envs.kinematic.options import validate_actions
from envs.kinematic.vector_env import AiboApproachBallKinematicVectorEnv


class TwinVecEnv(VecEnv):
    """``num_envs`` kinematic twins as one SB3 ``VecEnv``.

    Args:
        num_envs: Batch size.
        seed: Seeds env ``i`` with ``seed + i`` at the first reset (None: entropy).
        max_episode_steps: The time limit (``TimeLimit.truncated`` in ``info``).
        **kwargs: Twin kwargs (as ``AiboApproachBallKinematic-v0``).
    """

    def __init__(
        self,
        num_envs: int,
        seed: int | None = None,
        max_episode_steps: int = MAX_EPISODE_STEPS,
        **kwargs: Any,
    ) -> None:
        self.vector_env = AiboApproachBallKinematicVectorEnv(
            num_envs=num_envs, max_episode_steps=max_episode_steps, **kwargs
        )
        """The Gymnasium vector env underneath (its ``batch`` is stepped directly)."""
        super().__init__(
            num_envs,
            self.vector_env.single_observation_space,
            self.vector_env.single_action_space,
        )
        self._seed = seed
        self._actions = np.zeros(num_envs, dtype=np.int64)

    def reset(self) -> NDArray[np.float32]:
        """Reset every env (seeding them if :meth:`seed` or ``seed=`` asked for it)."""
        observation, _ = self.vector_env.reset(seed=self._seed)
        self._seed = None
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return observation

    def step_async(self, actions: NDArray[Any]) -> None:
        """Store the commands of the next step."""
        self._actions = validate_actions(np.asarray(actions).reshape(-1), self.num_envs)

    def step_wait(self) -> VecEnvStepReturn:
        """Step every env; finished ones are reset at once (SB3 semantics)."""
        batch = self.vector_env.batch
        batch.step(self._actions)
        terminated = batch.terminated()
        truncated = (batch.commands >= self.vector_env.max_episode_steps) & ~terminated
        rewards = (batch.reward_ball_size + batch.reward_terminal_bonus).astype(np.float32)
        observation = batch.observations()
        columns = batch.infos()
        infos: list[dict[str, Any]] = [
            {key: value[i].item() for key, value in columns.items()} for i in range(self.num_envs)
        ]
        dones = terminated | truncated
        finished = np.flatnonzero(dones)
        if finished.size:
            for i in finished:
                infos[i]["terminal_observation"] = observation[i].copy()
                infos[i]["TimeLimit.truncated"] = bool(truncated[i])
            batch.reset(finished)
            observation[finished] = batch.observations()[finished]
        return observation, rewards, dones, infos

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        """Seed the next reset: env ``i`` gets ``seed + i``."""
        self._seed = seed
        return [None if seed is None else seed + i for i in range(self.num_envs)]

    def close(self) -> None:
        """Nothing to free."""

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """The vector env's attribute, once per env asked for."""
        return [getattr(self.vector_env, attr_name)] * len(list(self._get_indices(indices)))

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        """Set an attribute of the vector env (shared by all envs)."""
        setattr(self.vector_env, attr_name, value)

    def env_method(
        self,
        method_name: str,
        *method_args: Any,
        indices: VecEnvIndices = None,
        **method_kwargs: Any,
    ) -> list[Any]:
        """Call a method of the vector env, once per env asked for."""
        method = getattr(self.vector_env, method_name)
        return [method(*method_args, **method_kwargs) for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        """The twins are never wrapped."""
        return [False] * len(list(self._get_indices(indices)))
