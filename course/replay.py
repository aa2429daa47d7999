"""A replay of a graded policy: one episode rendered into a GIF, one frame per command.

The grader renders the policy it evaluated (its own, rebuilt from the submission's data)
on :data:`REPLAY_SEED`, the first public seed, not on one of its private seeds: a frame
shows where the ball starts, and a private seed's ball placement is not for students to
see. The leaderboard shows the GIF beside the row when its SHA-256 matches the one the
signed results file records.

Rendering needs OpenGL (``MUJOCO_GL=egl`` on a headless machine) and ``imageio``
(the ``course`` extra).
"""

from __future__ import annotations

import hashlib
import io
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import envs
from aibo_common.files import write_bytes_atomic
from course.evaluation import public_seeds

__all__ = ["MAX_FRAMES", "REPLAY_SEED", "REPLAY_SIZE", "write_replay"]

REPLAY_SEED = public_seeds(1)[0]
"""Reset seed of the replayed episode (public)."""
REPLAY_SIZE = (160, 120)
"""Overview frame size."""
MAX_FRAMES = 40
"""Most frames of a replay: a longer episode is shown every k-th command (software
OpenGL renders a frame in about half a second on the project's 2-core VM)."""


def write_replay(
    policy: Callable[[Any], int],
    path: str | os.PathLike[str],
    env_kwargs: dict[str, Any] | None = None,
) -> tuple[Path, str]:
    """Render one episode of ``policy`` on :data:`REPLAY_SEED` into a GIF (the overview camera).

    The episode is played first and replayed for the frames (same seed, same commands),
    so that at most :data:`MAX_FRAMES` frames are rendered, evenly spaced, the last one
    included.

    Args:
        policy: Observation -> command (the grader's).
        path: The GIF to write (atomically).
        env_kwargs: The evaluation's ``gym.make`` keyword arguments.

    Returns:
        The path and the SHA-256 (hex) of the GIF's bytes.
    """
    import imageio.v2 as imageio

    commands = []
    env = gym.make(envs.ENV_ID, **(env_kwargs or {}))
    try:
        observation, _ = env.reset(seed=REPLAY_SEED)
        while True:
            commands.append(policy(observation))
            observation, _, terminated, truncated, _ = env.step(commands[-1])
            if terminated or truncated:
                break
    finally:
        env.close()
    shown = set(
        np.linspace(0, len(commands), min(MAX_FRAMES, len(commands) + 1)).round().astype(int)
    )
    env = gym.make(
        envs.ENV_ID, render_mode="rgb_array", render_camera="overview", width=REPLAY_SIZE[0],
        height=REPLAY_SIZE[1], **(env_kwargs or {}),
    )  # fmt: skip
    try:
        env.reset(seed=REPLAY_SEED)
        frames: list[Any] = [env.render()] if 0 in shown else []
        for step, command in enumerate(commands, 1):
            env.step(command)
            if step in shown:
                frames.append(env.render())
    finally:
        env.close()
    buffer = io.BytesIO()
    imageio.mimwrite(buffer, frames, format="gif", duration=250, loop=0)
    data = buffer.getvalue()
    return write_bytes_atomic(path, data), hashlib.sha256(data).hexdigest()
