"""Replays for the comparison's HTML page: a typical episode and each kind of failure.

For an agent's finished jobs (:mod:`baselines.compare`'s run folders) :func:`agent_replays`
picks

- a **typical episode**: of the first run, the successful episode whose commands are
  nearest the run's median (the first episode if none succeeded);
- one episode of **each kind of failure** that :func:`baselines.failures.run_failures`
  finds in the first :data:`FAILURES_PER_RUN` failures of each run,

replays each with the run's own policy on the task's env with MuJoCo rendering
(``render_camera="side_by_side"``: the overview and the robot's eye) and returns a
:class:`~baselines.harness.html_page.Replay`: a GIF of :data:`FRAMES` frames (software
OpenGL renders about one frame a second here, so they are few), each captioned with the
command, ``theta`` and ``d``, and the table of every command. A replay that does not
reproduce the stored episode (length, success) says so. The random agent draws its
commands from one generator over the whole evaluation, so one of its episodes cannot be
replayed alone: it gets none.
"""

from __future__ import annotations

import io
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import envs
from aibo_common.spec import COMMAND_NAMES
from baselines.agents import AgentSpec, get_agent
from baselines.failures import ENDINGS, run_failures
from baselines.harness.html_page import Replay, ReplayStep
from baselines.harness.jobs import EPISODES_FILE, JOB_FILE, read_csv_rows
from envs.evaluation import start_episode

FRAMES = 6
"""Frames per replay GIF: the start, the end and evenly spaced commands between."""
FRAME_SIZE = (200, 150)
"""Width and height of the overview (the robot's eye is scaled to the same height)."""
FAILURES_PER_RUN = 10
"""Failed episodes of each run that are classified (each one replayed without rendering)."""
UNREPLAYABLE: tuple[str, ...] = ("random",)
"""Agents whose single episodes cannot be replayed alone (one generator per evaluation)."""


def _job_config(folder: Path) -> dict[str, Any]:
    data = json.loads((folder / JOB_FILE).read_text(encoding="utf-8"))
    config = data.get("config", {}) if isinstance(data, dict) else {}
    return config if isinstance(config, dict) else {}


def _frame_steps(length: int, frames: int = FRAMES) -> list[int]:
    """The commands after which a frame is taken (0: the reset), the last included."""
    return sorted({int(round(x)) for x in np.linspace(0, length, min(frames, length + 1))})


def _caption(image: Any, text: str) -> Any:
    from PIL import Image, ImageDraw

    band = 16
    out = Image.new("RGB", (image.width, image.height + band), (255, 255, 255))
    out.paste(image, (0, 0))
    ImageDraw.Draw(out).text((4, image.height + 2), text, fill=(0, 0, 0))
    return out


def render_replay(
    env_id: str,
    agent: AgentSpec,
    folder: Path,
    seed: int,
    title: str,
    stored: dict[str, str],
    frames: int = FRAMES,
) -> Replay:
    """Replay episode ``seed`` of the run in ``folder`` with rendering: the GIF and the steps.

    Args:
        env_id: The task's env id.
        agent: The agent.
        folder: The run folder (its policy).
        seed: The held-out reset seed.
        title: The replay's heading.
        stored: The episode's ``episodes.csv`` row (to check the replay against).
        frames: GIF frames.
    """
    from PIL import Image

    policy = agent.load_policy(folder, int(_job_config(folder).get("seed", 0)))
    length = int(stored["length"])
    wanted = set(_frame_steps(length, frames))
    width, height = FRAME_SIZE
    env = gym.make(env_id, render_mode="rgb_array", render_camera="side_by_side", width=width,
                   height=height, **dict(agent.eval_env_kwargs))  # fmt: skip
    images: list[Any] = []
    steps: list[ReplayStep] = []
    try:
        observation, info = env.reset(seed=seed)
        start_episode(policy)
        if 0 in wanted:
            images.append(_caption(Image.fromarray(np.asarray(env.render())), "start"))
        success = False
        while True:
            command = int(policy(observation))
            observation, _, terminated, truncated, info = env.step(command)
            step = ReplayStep(len(steps) + 1, COMMAND_NAMES[command],
                              float(info["head_pan_target"]), int(info["ball_pixels"]))  # fmt: skip
            steps.append(step)
            if step.command_index in wanted or terminated or truncated:
                text = f"{step.command_index}: {step.command}  theta {step.theta:+.2f}  d {step.d}"
                images.append(_caption(Image.fromarray(np.asarray(env.render())), text))
            if terminated or truncated:
                success = bool(info["is_success"])
                break
    finally:
        env.close()
    buffer = io.BytesIO()
    images[0].save(buffer, format="GIF", save_all=True, append_images=images[1:], duration=900,
                   loop=0)  # fmt: skip
    reproduced = len(steps) == length and success == (stored["success"] == "True")
    return Replay(title=title, gif=buffer.getvalue(), steps=tuple(steps), reproduced=reproduced,
                  outcome=("reached the ball" if success else "failed")
                  + f" after {len(steps)} commands")  # fmt: skip


def _typical(rows: Sequence[dict[str, str]]) -> dict[str, str]:
    successes = [r for r in rows if r["success"] == "True"]
    if not successes:
        return rows[0]
    median = float(np.median([float(r["commands_to_ball"]) for r in successes]))
    return min(
        successes, key=lambda r: (abs(float(r["commands_to_ball"]) - median), int(r["seed"]))
    )


def agent_replays(
    agent_name: str, folders: Sequence[Path], frames: int = FRAMES
) -> tuple[list[Replay], str]:
    """The replays of one agent's run folders (module docstring) and a note on what is left out.

    Args:
        agent_name: The registered agent.
        folders: Its finished run folders, first run first.
        frames: GIF frames per replay.

    Returns:
        The replays (typical first, then one per kind of failure, in :data:`ENDINGS` order)
        and a note ("" if nothing is left out).
    """
    if agent_name in UNREPLAYABLE or not folders:
        return [], (f"{agent_name}: no replay (its commands come from one generator over the "
                    "whole evaluation)" if folders else "")  # fmt: skip
    agent = get_agent(agent_name)
    first = folders[0]
    env_id = str(_job_config(first).get("env_id") or envs.ENV_ID)
    rows = read_csv_rows(first / EPISODES_FILE)
    typical = _typical(rows)
    replays = [render_replay(env_id, agent, first, int(typical["seed"]),
                             f"typical episode (seed {typical['seed']})", typical, frames)]  # fmt: skip
    found: dict[str, tuple[Path, dict[str, str]]] = {}
    for folder in folders:
        stored = {r["seed"]: r for r in read_csv_rows(folder / EPISODES_FILE)}
        for failure in run_failures(folder, limit=FAILURES_PER_RUN):
            found.setdefault(failure.ending, (folder, stored[str(failure.seed)]))
    for ending in ENDINGS:
        if ending in found:
            folder, row = found[ending]
            run_seed = _job_config(folder).get("seed", 0)
            replays.append(render_replay(env_id, agent, folder, int(row["seed"]),
                                         f"failure: {ending} (run seed {run_seed}, episode seed "
                                         f"{row['seed']})", row, frames))  # fmt: skip
    return replays, ""
