"""Record an episode as a video: the overview camera and the robot's own 88 x 60 view.

Frames are taken every few 10 ms control ticks (``env.tick_callback``), so the trot,
the turns and the head tracking the ball are visible. Needs an OpenGL context (on a
machine without a display the env picks ``MUJOCO_GL=egl`` itself) and imageio
(``pip install .[video]``). Software rendering takes about a second a command; a
progress bar counts the commands and frames (in a log: a line every 30 s), then a line
says when the video is being encoded.

    python examples/record_video.py --output runs/episode.mp4 --seed 3
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
import imageio.v2 as imageio
import numpy as np

from aibo_common import spec
from aibo_common.files import atomic_path
from aibo_common.progress import ProgressBar
from envs import AiboApproachBallEnv
from envs.constants import CONTROL_PERIOD
from envs.scripted import greedy_policy


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument(
        "--output", type=Path, default=Path("runs/episode.mp4"), help=".mp4 or .gif"
    )
    parser.add_argument("--seed", type=int, default=3, help="episode seed")
    parser.add_argument("--fps", type=int, default=20, help="frames per simulated second")
    parser.add_argument("--max-commands", type=int, default=60, help="stop after this many")
    parser.add_argument("--width", type=int, default=480, help="overview width (px)")
    parser.add_argument("--height", type=int, default=360, help="overview height (px)")
    args = parser.parse_args()
    if args.output.suffix not in (".mp4", ".gif"):
        parser.error(f"--output must end in .mp4 or .gif, got {args.output.name!r}")
    if not 1 <= args.fps <= 100:
        parser.error(f"--fps must be in 1..100, got {args.fps}")

    env = gym.make(spec.ENV_ID, render_mode="rgb_array", render_camera="side_by_side",
                   width=args.width, height=args.height)  # fmt: skip
    base: AiboApproachBallEnv = env.unwrapped  # type: ignore[assignment]
    every = max(1, round(1.0 / (args.fps * CONTROL_PERIOD)))
    frames: list[np.ndarray] = []
    base.tick_callback = lambda e, tick: frames.append(e.render()) if tick % every == 0 else None
    observation, info = env.reset(seed=args.seed)
    frames.append(base.render())
    with ProgressBar(args.max_commands, "recording", note="0 commands") as bar:
        for command in range(1, args.max_commands + 1):
            observation, _, terminated, truncated, info = env.step(greedy_policy(observation))
            bar.set(command)
            bar.set_note(f"{command} commands, {len(frames)} frames")
            if terminated or truncated:
                bar.set_total(command)  # the episode ended: that was all of it
                break
    for _ in range(args.fps):  # hold the last frame for a second
        frames.append(frames[-1])
    env.close()

    print(f"encoding {len(frames)} frames into {args.output}", flush=True)
    with atomic_path(args.output) as partial:  # a killed run leaves no half-written video
        if args.output.suffix == ".gif":
            imageio.mimsave(partial, frames, duration=1000 / args.fps, loop=0)
        else:
            imageio.mimsave(partial, frames, fps=args.fps, macro_block_size=8)
    print(f"wrote {args.output} ({len(frames)} frames, {info['commands']} commands, "
          f"success={info['is_success']})")  # fmt: skip


if __name__ == "__main__":
    main()
