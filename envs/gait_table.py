"""Measure what each walking command really does, and re-fit the gait's calibration.

Runs random command sequences in ``AiboApproachBall-v0`` (ball parked in a corner) and
prints, per command, the mean and spread of the torso's displacement in its own start
frame: forward (m), lateral (m), yaw (deg); plus falls and the worst torso tilt::

    python -m envs.gait_table --commands 2000 --seed 0
    python -m envs.gait_table --fit        # print re-fitted COMMANDED_STEPS
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from aibo_common.spec import COMMAND_NAMES, N_COMMANDS
from envs import constants as C
from envs.aibo_approach_ball_v0 import AiboApproachBallEnv

COMMANDS_PER_EPISODE = 100
"""Random commands between resets (keeps the robot well inside the walls)."""
PARKED_BALL_XY = (3.7, 3.7)


@dataclass(frozen=True)
class GaitTable:
    """Measured effect of each command.

    Attributes:
        mean: ``(5, 3)`` mean forward (m), lateral (m), yaw (deg) per command.
        std: ``(5, 3)`` standard deviations of the same.
        counts: ``(5,)`` how many times each command ran.
        falls: Falls over the whole run.
        max_tilt_deg: Worst torso tilt seen after any command.
    """

    mean: NDArray[np.float64]
    std: NDArray[np.float64]
    counts: NDArray[np.int64]
    falls: int
    max_tilt_deg: float

    def markdown(self) -> str:
        """The table in Markdown, as published in the README."""
        lines = [
            "| command | forward m | lateral m | yaw deg | n |",
            "|---|---|---|---|---|",
        ]
        for name, mean, std, count in zip(COMMAND_NAMES, self.mean, self.std, self.counts):
            lines.append(
                f"| {name} | {mean[0]:.3f} +- {std[0]:.3f} | {mean[1]:.3f} +- {std[1]:.3f} "
                f"| {mean[2]:+.1f} +- {std[2]:.1f} | {count} |"
            )
        return "\n".join(lines)


def measure_gait(n_commands: int = 2000, seed: int = 0, **env_kwargs: object) -> GaitTable:
    """Run ``n_commands`` uniformly random commands and tabulate their effect.

    Args:
        n_commands: Number of random commands.
        seed: Seeds the command sequence and the env.
        **env_kwargs: Passed to ``AiboApproachBallEnv`` (e.g. ``randomize_dynamics=True``).
    """
    if n_commands < 1:
        raise ValueError(f"n_commands must be >= 1, got {n_commands}")
    env = AiboApproachBallEnv(episode_ending="continue", **env_kwargs)  # type: ignore[arg-type]
    rng = np.random.default_rng(seed)
    moves: list[list[list[float]]] = [[] for _ in COMMAND_NAMES]
    falls, max_tilt = 0, 0.0
    _, info = env.reset(seed=seed, options={"ball_xy": PARKED_BALL_XY})
    for index in range(n_commands):
        if index and index % COMMANDS_PER_EPISODE == 0:
            _, info = env.reset(options={"ball_xy": PARKED_BALL_XY})
        command = int(rng.integers(N_COMMANDS))
        start = info
        _, _, terminated, _, info = env.step(command)
        cos, sin = math.cos(start["yaw"]), math.sin(start["yaw"])
        dx, dy = info["x"] - start["x"], info["y"] - start["y"]
        dyaw = math.degrees(math.remainder(info["yaw"] - start["yaw"], math.tau))
        moves[command].append([cos * dx + sin * dy, -sin * dx + cos * dy, dyaw])
        max_tilt = max(max_tilt, math.degrees(info["torso_tilt"]))
        if info["fell"]:
            falls += 1
        if terminated:
            _, info = env.reset(options={"ball_xy": PARKED_BALL_XY})
    env.close()
    arrays = [np.array(m).reshape(-1, 3) for m in moves]
    return GaitTable(
        mean=np.array([a.mean(axis=0) if len(a) else np.full(3, np.nan) for a in arrays]),
        std=np.array([a.std(axis=0) if len(a) else np.full(3, np.nan) for a in arrays]),
        counts=np.array([len(a) for a in arrays]),
        falls=falls,
        max_tilt_deg=max_tilt,
    )


def fit_commanded_steps(table: GaitTable, commanded: NDArray[np.float64]) -> NDArray[np.float64]:
    """One proportional correction of ``COMMANDED_STEPS`` toward ``NOMINAL_DISPLACEMENT``.

    Arc lengths scale by nominal/measured forward motion; yaw scales likewise, except for
    straight commands, whose measured yaw drift is subtracted.
    """
    fitted = commanded.copy()
    nominal = C.NOMINAL_DISPLACEMENT
    for index in range(N_COMMANDS):
        if nominal[index, 0] > 0:
            fitted[index, 0] *= nominal[index, 0] / table.mean[index, 0]
        if nominal[index, 2] != 0:
            fitted[index, 1] *= nominal[index, 2] / table.mean[index, 2]
        else:
            fitted[index, 1] -= table.mean[index, 2]
    return fitted


def main(argv: list[str] | None = None) -> None:
    """Print the gait table (and optionally a re-fitted calibration)."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--commands", type=int, default=2000, help="random commands to run")
    parser.add_argument("--seed", type=int, default=0, help="seed of the command sequence")
    parser.add_argument("--randomize-dynamics", action="store_true", help="domain randomisation")
    parser.add_argument("--timestep", type=float, default=C.PHYSICS_TIMESTEP, help="physics dt")
    parser.add_argument("--fit", action="store_true", help="print re-fitted COMMANDED_STEPS")
    args = parser.parse_args(argv)
    table = measure_gait(
        args.commands, args.seed,
        randomize_dynamics=args.randomize_dynamics, physics_timestep=args.timestep,
    )  # fmt: skip
    print(table.markdown())
    print(
        f"falls: {table.falls} in {args.commands} commands; worst tilt {table.max_tilt_deg:.1f} deg"
    )
    if args.fit:
        fitted = fit_commanded_steps(table, C.COMMANDED_STEPS)
        rows = ", ".join(f"[{arc:.4f}, {yaw:.2f}]" for arc, yaw in fitted)
        print(f"COMMANDED_STEPS = np.array([{rows}])")


if __name__ == "__main__":
    main()
