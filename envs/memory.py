r"""Memory from the robot's own senses: the last sighting and the commands since then.

``[theta, d]`` does not say where to search: a ball lost under the robot's nose and a
ball lost far away both read ``[theta, 0]``, and no agent of the comparison remembers.
This module adds what the robot itself knows, as the observation
:data:`aibo_common.spec.MEMORY_OBSERVATION_NAMES`::

    [theta, d, seen_theta, seen_d, since_forward, since_left_forward, since_right_forward,
     since_left_turn, since_right_turn]

``seen_theta`` and ``seen_d`` are ``theta`` and ``d`` of the last observation with
``d > 0`` (both 0 before the first sighting); ``since_<command>`` counts the commands of
each kind given since then (since the reset before the first sighting; all 0 while the
ball is in view), saturating at :data:`aibo_common.spec.MEMORY_COUNT_LIMIT`. Everything
is computed from the env's own ``[theta, d]`` and the commands the agent gave: nothing
privileged (no true bearing, no position).

Three ways to use it, one implementation (:class:`SightingMemory`):

- :class:`MemoryObservation`, a Gymnasium wrapper of any env with the ``[theta, d]``
  observation: ``AiboApproachBall-v0`` (``observation_mode="state"``), its kinematic twin
  and the suite's variants; the wrapped env itself is unchanged (v0 stays frozen)::

      import gymnasium as gym
      import envs
      from envs.memory import MemoryObservation

      env = MemoryObservation(gym.make("AiboApproachBall-v0"))
      observation, info = env.reset(seed=0)      # 9 numbers, see above

  The SB3 agents ``dqn_memory`` and ``ppo_memory`` train with it (their YAML's
  ``env_wrapper``).
- :class:`MemoryPolicy`, for evaluation on the plain env: a policy of the memory
  observation made a policy of ``[theta, d]`` that keeps the memory itself, from the
  observations it is shown and the commands it returns. Its :meth:`MemoryPolicy.reset`
  starts an episode; :func:`envs.evaluation.run_episode` calls it
  (:func:`envs.evaluation.start_episode`). So the comparison evaluates memory agents on
  the same env, episodes and observation as every other agent: the memory cannot see
  anything the others cannot.
- :class:`SightingMemory` itself, for a controller that keeps its own memory.

The wrapper and the policy give the same memory observation for the same episode
(``tests/test_memory.py`` checks it on the MuJoCo env and on the twin). The twin's
batched vector env (:mod:`envs.kinematic.vector_env`, :mod:`envs.kinematic.sb3`) has no
memory version: the SB3 trainers step single envs (``make_vec_env``), which this wrapper
wraps.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import ArrayLike, NDArray

from aibo_common.spec import (
    CAMERA_PIXELS,
    MEMORY_COUNT_LIMIT,
    MEMORY_OBSERVATION_NAMES,
    N_COMMANDS,
    OBSERVATION_NAMES,
    PAN_LIMIT,
    command_range_text,
)

MEMORY_SIZE = len(MEMORY_OBSERVATION_NAMES)
"""Components of the memory observation."""
_N_INPUTS = len(OBSERVATION_NAMES)


def memory_observation_space(
    pan_limit: float = PAN_LIMIT, camera_pixels: float = CAMERA_PIXELS
) -> spaces.Box[np.float32]:
    """The memory observation's ``Box`` for the raw bounds ``[pan_limit, camera_pixels]``."""
    counts = [0.0] * N_COMMANDS
    low = np.array([-pan_limit, 0.0, -pan_limit, 0.0, *counts], dtype=np.float32)
    high = np.array(
        [
            pan_limit,
            camera_pixels,
            pan_limit,
            camera_pixels,
            *[float(MEMORY_COUNT_LIMIT)] * N_COMMANDS,
        ],
        dtype=np.float32,
    )
    return spaces.Box(low=low, high=high, dtype=np.float32)


class SightingMemory:
    """What the robot remembers of an episode: the last sighting and the commands since.

    Call :meth:`reset` with an episode's first observation, then :meth:`step` with each
    command and the observation that followed it; both return the memory observation
    (float32, :data:`aibo_common.spec.MEMORY_OBSERVATION_NAMES`).
    """

    def __init__(self) -> None:
        self._seen = np.zeros(_N_INPUTS, dtype=np.float32)
        self._counts = np.zeros(N_COMMANDS, dtype=np.float32)
        self._started = False

    @property
    def seen(self) -> bool:
        """Whether the ball has been in view since the reset."""
        return bool(self._seen[1] > 0)

    @property
    def commands_since_seen(self) -> int:
        """Commands since the last sighting (since the reset before the first)."""
        return int(self._counts.sum())

    def reset(self, observation: ArrayLike) -> NDArray[np.float32]:
        """Forget everything; ``observation`` is the episode's first ``[theta, d]``."""
        self._seen[:] = 0.0
        self._counts[:] = 0.0
        self._started = True
        return self._observe(observation)

    def step(self, command: int, observation: ArrayLike) -> NDArray[np.float32]:
        """Record ``command`` and the observation ``[theta, d]`` that followed it.

        Raises:
            RuntimeError: Before the first :meth:`reset`.
            ValueError: If ``command`` is not a command index.
        """
        if not self._started:
            raise RuntimeError("SightingMemory.step before reset: reset it at the episode start")
        index = int(command)
        if not 0 <= index < N_COMMANDS:
            raise ValueError(
                f"command {command!r} is out of range; allowed: {command_range_text()}"
            )
        self._counts[index] = min(self._counts[index] + 1.0, float(MEMORY_COUNT_LIMIT))
        return self._observe(observation)

    def _observe(self, observation: ArrayLike) -> NDArray[np.float32]:
        raw = np.asarray(observation, dtype=np.float32).reshape(-1)
        if raw.shape != (_N_INPUTS,):
            raise ValueError(f"expected an observation [theta, d] of shape (2,), got {raw.shape}")
        if raw[1] > 0:  # in view: this is the last sighting, and no command came since
            self._seen[:] = raw
            self._counts[:] = 0.0
        return np.concatenate([raw, self._seen, self._counts])


class MemoryObservation(gym.Wrapper[NDArray[np.float32], Any, NDArray[np.float32], Any]):
    """Observe :data:`aibo_common.spec.MEMORY_OBSERVATION_NAMES` instead of ``[theta, d]``.

    Works on any env with the ``[theta, d]`` ``Box`` observation (the MuJoCo env in
    ``observation_mode="state"``, the kinematic twin, the suite's variants); the bounds of
    the new space come from the wrapped env's. Rewards, endings and ``info`` are the
    env's.
    """

    def __init__(self, env: gym.Env[Any, Any]) -> None:
        """Wrap ``env``.

        Raises:
            ValueError: If the observation space is not a ``(2,)`` box.
        """
        super().__init__(env)
        space = env.observation_space
        if not isinstance(space, spaces.Box) or space.shape != (_N_INPUTS,):
            raise ValueError(
                f"MemoryObservation needs the (2,) Box observation [theta, d] "
                f"(observation_mode='state'), got {space}"
            )
        self.observation_space = memory_observation_space(
            float(space.high[0]), float(space.high[1])
        )
        self.memory = SightingMemory()
        """The episode's memory (reset with the env)."""

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Reset the env and the memory."""
        observation, info = self.env.reset(seed=seed, options=options)
        return self.memory.reset(observation), info

    def step(
        self, action: Any
    ) -> tuple[NDArray[np.float32], SupportsFloat, bool, bool, dict[str, Any]]:
        """Step the env (which checks the action), then record the command and what followed."""
        observation, reward, terminated, truncated, info = self.env.step(action)
        command = int(np.asarray(action).reshape(-1)[0])
        return self.memory.step(command, observation), reward, terminated, truncated, info


class MemoryPolicy:
    """A policy of the memory observation as a policy of ``[theta, d]`` that remembers.

    Each call records the command it returned last and the observation it is shown (a
    :class:`SightingMemory`), and asks ``policy`` for a command on the memory observation.
    :meth:`reset` starts an episode (the runners of :mod:`envs.evaluation` call it); it
    also resets ``policy`` if that has a ``reset()`` (e.g. a recurrent network's state).

    Args:
        policy: Memory observation -> command index.
    """

    def __init__(self, policy: Callable[[NDArray[np.float32]], int]) -> None:
        self.policy = policy
        self.memory = SightingMemory()
        self._last: int | None = None

    def reset(self) -> None:
        """Start an episode: the next call is its first observation."""
        self._last = None
        inner = getattr(self.policy, "reset", None)
        if callable(inner):
            inner()

    def __call__(self, observation: NDArray[np.float32]) -> int:
        """The command for ``observation``, the env's ``[theta, d]``."""
        if self._last is None:
            remembered = self.memory.reset(observation)
        else:
            remembered = self.memory.step(self._last, observation)
        self._last = int(self.policy(remembered))
        return self._last
