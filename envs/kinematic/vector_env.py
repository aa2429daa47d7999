"""``AiboApproachBallKinematic-v0`` (and ``-v1``) as a native, batched ``gymnasium.vector.VectorEnv``.

::

    import gymnasium as gym
    import envs  # noqa: F401

    vec = gym.make_vec("AiboApproachBallKinematic-v0", num_envs=4096,
                       vectorization_mode="vector_entry_point")
    obs, info = vec.reset(seed=0)   # env i is seeded with 0 + i

Autoreset follows Gymnasium 1.x's default, next-step mode: the step after an env's
episode ends ignores that env's action and returns its reset observation with reward 0
and ``terminated = truncated = False``. Env ``i`` seeded with ``s`` plays exactly the
episode the single env (:mod:`envs.kinematic.env`) plays after ``reset(seed=s)``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from aibo_common.spec import MAX_EPISODE_STEPS, N_COMMANDS, RESET_OPTIONS
from aibo_common.validation import check_choice, check_int, is_bool
from envs.kinematic import model as M
from envs.kinematic.options import observation_space, validate_actions
from envs.kinematic.simulator import TwinBatch
from envs.options import TaskOptions
from envs.validation import check_ball_xy, check_reset_options

VECTOR_RESET_OPTIONS: tuple[str, ...] = (*RESET_OPTIONS, "reset_mask")
"""The vector env's reset options: the single env's, and ``reset_mask`` (which envs reset)."""


class AiboApproachBallKinematicVectorEnv(
    VectorEnv[NDArray[np.float32], NDArray[np.int64], NDArray[Any]]
):
    """A batch of ``num_envs`` kinematic twins of ``AiboApproachBall-v0``.

    Same observation, action, reward (and its ``info`` terms), episode endings, success
    and time limit as the MuJoCo env; see :class:`envs.kinematic.env.AiboApproachBallKinematicEnv`
    for the model and the kwargs.

    Args:
        num_envs: Batch size.
        max_episode_steps: Commands after which an episode is truncated.
        render_mode: ``"rgb_array"`` (a top-down frame of env 0) or None.
        calibration: A fitted model (default: the shipped calibration file).
        **kwargs: Task options, as :class:`envs.options.TaskOptions`.
    """

    metadata = {
        "render_modes": ["rgb_array"],
        "render_fps": 2,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }
    goal_fall_succeeds: ClassVar[bool] = True
    """Whether a goal step that falls is a success (v0: true; v1 and the MuJoCo env: false)."""

    def __init__(
        self,
        num_envs: int = 1,
        max_episode_steps: int = MAX_EPISODE_STEPS,
        render_mode: str | None = None,
        calibration: M.Calibration | None = None,
        **kwargs: Any,
    ) -> None:
        options = TaskOptions(**kwargs)
        num_envs = check_int("num_envs", num_envs, 1)
        max_episode_steps = check_int("max_episode_steps", max_episode_steps, 1)
        if render_mode is not None:
            check_choice("render_mode", render_mode, tuple(self.metadata["render_modes"]))
        self.num_envs = num_envs
        self.max_episode_steps = max_episode_steps
        self.render_mode = render_mode
        self.options = options
        self.batch = TwinBatch(self.num_envs, options, calibration, self.goal_fall_succeeds)
        self.single_observation_space = observation_space(self.batch.task.camera_pixels)
        self.single_action_space = spaces.Discrete(N_COMMANDS)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._seeded = False

    def reset(
        self,
        *,
        seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Reset all envs (or those in ``options["reset_mask"]``).

        Args:
            seed: An int seeds env ``i`` with ``seed + i``; a list seeds each env; None
                keeps the generators (seeding them from entropy the first time).
            options: ``{"reset_mask": bool array}`` resets only some envs;
                ``{"ball_xy": (x, y) or (n, 2)}`` places the ball.

        Raises:
            TypeError: If ``seed`` is not an int, None or a sequence of ints and Nones.
            ValueError: For a sequence of another length, or a bad option.
        """
        seeds = self._seeds(seed)
        checked = check_reset_options(options, VECTOR_RESET_OPTIONS)
        mask = checked.get("reset_mask")
        ball = checked.get("ball_xy")
        if mask is None:
            mask = np.ones(self.num_envs, dtype=bool)
        mask = np.asarray(mask)
        if mask.shape != (self.num_envs,) or mask.dtype != np.bool_:
            raise ValueError(
                f"options['reset_mask'] must be a bool array of shape ({self.num_envs},), got {mask!r}"
            )
        indices = np.flatnonzero(mask)
        ball_xy = None
        if ball is not None:  # checked before anything changes
            geometry = self.batch.geometry
            checked_xy = check_ball_xy(
                ball,
                geometry.ball_limit,
                self.num_envs,
                footprint=geometry.footprint,
            )
            ball_xy = np.broadcast_to(checked_xy, (self.num_envs, 2))[indices]
        for i, s in enumerate(seeds):
            self.batch.seed(i, seeding.np_random(s)[0])
        self._seeded = True
        self.batch.reset(indices, ball_xy)
        self._autoreset[indices] = False
        return self.batch.observations(), self._infos()

    def step(
        self, actions: Any
    ) -> tuple[
        NDArray[np.float32],
        NDArray[np.float64],
        NDArray[np.bool_],
        NDArray[np.bool_],
        dict[str, Any],
    ]:
        """Execute one command in every env (the envs whose episode ended last step reset)."""
        acts = validate_actions(actions, self.num_envs)
        restart = self._autoreset
        batch = self.batch
        if restart.any():
            batch.reset(np.flatnonzero(restart))
        stepped = ~restart
        batch.step(acts, stepped if restart.any() else None)
        terminated = batch.terminated() & stepped
        truncated = (batch.commands >= self.max_episode_steps) & stepped & ~terminated
        reward = np.where(stepped, batch.reward_ball_size + batch.reward_terminal_bonus, 0.0)
        self._autoreset = terminated | truncated
        return batch.observations(), reward, terminated, truncated, self._infos()

    def _seeds(self, seed: object) -> Sequence[int | None]:
        """The seed of each env to seed now (none: keep the generators)."""
        allowed = f"an int, None or a sequence of {self.num_envs} ints or Nones"
        if seed is None:
            return [None] * self.num_envs if not self._seeded else []
        if isinstance(seed, (int, np.integer)) and not is_bool(seed):
            return [int(seed) + i for i in range(self.num_envs)]
        if not isinstance(seed, (list, tuple, np.ndarray)):
            raise TypeError(f"seed must be {allowed}, got {seed!r} ({type(seed).__name__})")
        seeds = list(seed)
        bad = [
            s
            for s in seeds
            if s is not None and (is_bool(s) or not isinstance(s, (int, np.integer)))
        ]
        if bad:
            raise TypeError(
                f"seed must be {allowed}, got {bad[0]!r} ({type(bad[0]).__name__}) in it"
            )
        if len(seeds) != self.num_envs:
            raise ValueError(
                f"seed must be an int, None or {self.num_envs} seeds, got {len(seeds)}"
            )
        return [None if s is None else int(s) for s in seeds]

    def render(self) -> NDArray[np.uint8] | None:  # type: ignore[override]
        """A top-down frame of env 0 (``rgb_array``)."""
        if self.render_mode is None:
            return None
        from envs.kinematic.render import top_down

        return top_down(self.batch, 0)

    def _infos(self) -> dict[str, Any]:
        infos = self.batch.infos()
        every = np.ones(self.num_envs, dtype=bool)
        for key in list(infos):
            infos[f"_{key}"] = every
        return infos


class AiboApproachBallKinematicV1VectorEnv(AiboApproachBallKinematicVectorEnv):
    """``AiboApproachBallKinematic-v1`` as a vector env: a goal step that falls is no success.

    See :class:`envs.kinematic.env.AiboApproachBallKinematicV1Env`.
    """

    goal_fall_succeeds = False
