"""Why a run's failed held-out episodes failed: replay each one and say how it ended.

Usage::

    python -m baselines.failures results/full/runs/AiboApproachBall-v0__dqn__3
    python -m baselines.failures RUN_DIR --csv failures.csv

``RUN_DIR`` is one job folder of :mod:`baselines.compare` (or :mod:`baselines.sweep`):
its ``job.json`` names the agent and seed, its ``episodes.csv`` the final evaluation's
episodes. Every episode that did not reach the ball is replayed with the run's own policy
(the agent's ``load_policy``, its evaluation env) from the same reset seed, and what the
robot saw is summarised: when it last saw the ball, how big and how far away the ball was
then, where the head was pointing (pan and tilt), and how far the ball had rolled by the
end. Each failure gets one :data:`ENDINGS` label:

- ``fell``: the robot fell;
- ``never_seen``: the ball never came into view;
- ``lost_close_kicked``: last seen within :data:`CLOSE_M` of the robot, and the ball then
  rolled more than :data:`KICKED_M` (the robot walked into it and pushed it away);
- ``lost_close``: last seen within :data:`CLOSE_M`, and the ball stayed put;
- ``lost_far``: last seen farther away;
- ``seen_at_timeout``: the ball was in view on the last command (the policy dithers in
  front of it).

The policies are deterministic, so the replay is the evaluated episode; a replay that
does not reproduce the stored episode (another length, outcome, fall or return) is
reported, not hidden. Nothing is written unless ``--csv`` is given. The ball's position
comes from the env's ``info`` (the robot's pose plus the ball's true bearing and
distance): no simulator internals.

An SB3 run's ``model.zip`` is loaded only if it matches its recorded SHA-256
(:mod:`baselines.sb3.model_files`); ``--trust-model`` loads one without (a zip runs its
pickled code when loaded: only one from a source you trust).
"""

from __future__ import annotations

import math
import os
import sys
from collections import Counter
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Annotated, Any, Final, Literal

import gymnasium as gym
import tyro

import envs
from aibo_common.files import write_csv_atomic
from aibo_common.reading import read_csv, read_json_object
from baselines.agents import get_agent
from baselines.harness.cli import fail, parse
from baselines.harness.jobs import EPISODE_FIELDS, EPISODES_FILE, JOB_FILE, read_episodes
from envs.evaluation import Policy, start_episode

CLOSE_M: Final = 0.3
"""A ball last seen nearer than this (m) was lost at close range (goal sizes are 0.15-0.3 m)."""
KICKED_M: Final = 0.1
"""A ball that rolled farther than this (m) after its last sighting was pushed away."""

Ending = Literal[
    "fell", "never_seen", "lost_close_kicked", "lost_close", "lost_far", "seen_at_timeout"
]
ENDINGS: Final[tuple[Ending, ...]] = (
    "fell", "never_seen", "lost_close_kicked", "lost_close", "lost_far", "seen_at_timeout",
)  # fmt: skip
"""The failure labels, in the order the summary lists them."""


@dataclass(frozen=True)
class StepView:
    """What one command's ``info`` says about the ball (the fields a failure needs).

    Attributes:
        visible: Whether the ball was in the camera image after the command.
        pixels: The ball's size in pixels.
        head_pan: Head pan (rad, positive left): the observation's ``theta``.
        head_tilt: Head tilt (rad, positive nose down).
        distance: The ball's true distance from the robot (m).
        ball_x: The ball's true field position, x (m).
        ball_y: The ball's true field position, y (m).
        fell: Whether the robot had fallen.
    """

    visible: bool
    pixels: int
    head_pan: float
    head_tilt: float
    distance: float
    ball_x: float
    ball_y: float
    fell: bool

    @classmethod
    def from_info(cls, info: dict[str, Any]) -> StepView:
        """The view of one ``env.step`` info dict of ``AiboApproachBall-v0``."""
        heading = info["yaw"] + info["ball_bearing"]
        distance = float(info["ball_distance"])
        return cls(
            visible=bool(info["ball_visible"]),
            pixels=int(info["ball_pixels"]),
            head_pan=float(info["head_pan"]),
            head_tilt=float(info["head_tilt"]),
            distance=distance,
            ball_x=float(info["x"]) + distance * math.cos(heading),
            ball_y=float(info["y"]) + distance * math.sin(heading),
            fell=bool(info["fell"]),
        )

    def distance_to(self, other: StepView) -> float:
        """How far the ball is from where it was in ``other`` (m)."""
        return math.hypot(self.ball_x - other.ball_x, self.ball_y - other.ball_y)


@dataclass(frozen=True)
class Failure:
    """One failed episode, replayed.

    Attributes:
        seed: The episode's reset seed.
        ending: Its :data:`ENDINGS` label.
        commands: Commands the replay ran.
        seen_commands: Commands after which the ball was in view.
        last_seen: The 1-based command of the last sighting (0: never seen).
        last_seen_pixels: The ball's size then (px; 0 if never seen).
        last_seen_distance_m: Its true distance then (m; NaN if never seen).
        last_seen_pan: The head pan then (rad, positive left; NaN if never seen).
        last_seen_tilt: The head tilt then (rad, positive nose down; NaN if never seen).
        rolled_after_m: How far the ball moved from the last sighting to the end (m).
        final_distance_m: The ball's distance at the end (m).
        final_tilt: The head tilt at the end (rad).
        reproduced: Whether the replay is the stored episode (same length, no success,
            the same fall and return).
    """

    seed: int
    ending: Ending
    commands: int
    seen_commands: int
    last_seen: int
    last_seen_pixels: int
    last_seen_distance_m: float
    last_seen_pan: float
    last_seen_tilt: float
    rolled_after_m: float
    final_distance_m: float
    final_tilt: float
    reproduced: bool


def classify(views: Sequence[StepView]) -> tuple[Ending, int]:
    """The :data:`ENDINGS` label of a failed episode and its last sighting (1-based; 0: none).

    Raises:
        ValueError: For an empty episode.
    """
    if not views:
        raise ValueError("an episode has at least one command; got none")
    seen = [index for index, view in enumerate(views) if view.visible]
    last_seen = seen[-1] + 1 if seen else 0
    if views[-1].fell:
        return "fell", last_seen
    if not seen:
        return "never_seen", 0
    if views[-1].visible:
        return "seen_at_timeout", last_seen
    sighting, end = views[seen[-1]], views[-1]
    if sighting.distance >= CLOSE_M:
        return "lost_far", last_seen
    kicked = end.distance_to(sighting) > KICKED_M
    return ("lost_close_kicked" if kicked else "lost_close"), last_seen


def describe(seed: int, views: Sequence[StepView], reproduced: bool = True) -> Failure:
    """The :class:`Failure` record of a replayed episode's views.

    Args:
        seed: Its reset seed.
        views: One :class:`StepView` per command.
        reproduced: Whether the replay is the stored episode (:func:`same_episode`).
    """
    ending, last_seen = classify(views)
    end = views[-1]
    sighting = views[last_seen - 1] if last_seen else None
    nan = float("nan")
    return Failure(
        seed=seed,
        ending=ending,
        commands=len(views),
        seen_commands=sum(view.visible for view in views),
        last_seen=last_seen,
        last_seen_pixels=sighting.pixels if sighting else 0,
        last_seen_distance_m=sighting.distance if sighting else nan,
        last_seen_pan=sighting.head_pan if sighting else nan,
        last_seen_tilt=sighting.head_tilt if sighting else nan,
        rolled_after_m=end.distance_to(sighting) if sighting else nan,
        final_distance_m=end.distance,
        final_tilt=end.head_tilt,
        reproduced=reproduced,
    )


def replay(env: gym.Env[Any, Any], policy: Policy, seed: int) -> tuple[list[StepView], bool, float]:
    """Run ``policy`` from ``env.reset(seed=seed)``: the views, success and return."""
    observation, info = env.reset(seed=seed)
    start_episode(policy)
    views: list[StepView] = []
    total = 0.0
    while True:
        observation, reward, terminated, truncated, info = env.step(policy(observation))
        views.append(StepView.from_info(info))
        total += float(reward)
        if terminated or truncated:
            return views, bool(info["is_success"]), total


def same_episode(row: dict[str, str], views: Sequence[StepView], success: bool,
                 episode_return: float) -> bool:  # fmt: skip
    """Whether a replay is the stored (failed) episode ``row`` of ``episodes.csv``.

    The same length, no success, the same fall and the same return.
    """
    return (
        not success
        and int(row["length"]) == len(views)
        and (row["fell"] == "True") == views[-1].fell
        and math.isclose(float(row["episode_return"]), episode_return, rel_tol=1e-9, abs_tol=1e-9)
    )


def read_job(run_dir: str | os.PathLike[str]) -> tuple[str, int]:
    """The agent and seed of a job folder (its ``job.json``; its task: :func:`read_job_task`).

    Raises:
        FileNotFoundError: If the folder has no ``job.json`` or ``episodes.csv``.
        ValueError: If ``job.json`` is not strict JSON (an
            :class:`~aibo_common.reading.InvalidFileError`) or names no agent and seed.
    """
    folder = Path(run_dir)
    for name in (JOB_FILE, EPISODES_FILE):
        if not (folder / name).is_file():
            raise FileNotFoundError(
                f"{folder} is not a finished job folder of baselines.compare: no {name}"
            )
    config = read_json_object(folder / JOB_FILE).get("config")
    seed = config.get("seed") if isinstance(config, dict) else None
    if (
        not isinstance(config, dict)
        or not isinstance(config.get("agent"), str)
        or isinstance(seed, bool)
        or not isinstance(seed, int)
        or seed < 0
    ):
        raise ValueError(f"{folder / JOB_FILE} names no agent and seed in its 'config'")
    return config["agent"], seed


def read_job_task(run_dir: str | os.PathLike[str]) -> str:
    """The task (env id) a job folder's episodes ran on: its config's ``env_id``.

    A suite's job names its task (a registered variant, :mod:`envs.tasks`); the default
    task's jobs name none.

    Raises:
        ValueError: If ``job.json`` names a task that is not one of :data:`envs.tasks.TASKS`.
    """
    from envs.tasks import TASKS

    config = read_json_object(Path(run_dir) / JOB_FILE).get("config")
    task = config.get("env_id") if isinstance(config, dict) else None
    if task is None:
        return envs.ENV_ID
    if task not in TASKS:
        raise ValueError(
            f"{Path(run_dir) / JOB_FILE} names the task {task!r}; tasks: {', '.join(TASKS)}"
        )
    return str(task)


def read_failed_episodes(run_dir: str | os.PathLike[str]) -> tuple[int, list[dict[str, str]]]:
    """The number of episodes of a job folder's ``episodes.csv`` and its failed ones.

    Every row is checked (:func:`baselines.harness.jobs.read_episodes`) first.

    Raises:
        FileNotFoundError: If there is no ``episodes.csv``.
        aibo_common.reading.InvalidFileError: Naming the file, the row and the column.
    """
    path = Path(run_dir) / EPISODES_FILE
    read_episodes(path)
    rows = read_csv(path, EPISODE_FIELDS)
    return len(rows), [row for row in rows if row["success"] != "True"]


def run_failures(
    run_dir: str | os.PathLike[str], limit: int | None = None, *, trust_model: bool = False
) -> list[Failure]:
    """Replay the failed final-evaluation episodes of one job folder (the first ``limit``).

    Args:
        run_dir: The job folder.
        limit: Replay only this many failures.
        trust_model: Load an SB3 model without a matching recorded SHA-256.

    Raises:
        FileNotFoundError: If the folder has no ``job.json`` or ``episodes.csv``.
        ValueError: If those are malformed (:func:`read_job`,
            :func:`read_failed_episodes`), the agent is unknown, or its run folder cannot
            be loaded (e.g. an SB3 ``run.json`` without ``args``,
            or a ``model.zip`` that does not match its recorded SHA-256).
    """
    folder = Path(run_dir)
    name, seed = read_job(folder)
    try:
        agent = get_agent(name)
    except KeyError as error:
        raise ValueError(str(error.args[0] if error.args else error)) from None
    _, failed = read_failed_episodes(folder)
    if limit is not None:
        failed = failed[:limit]
    if not failed:
        return []
    trust = {"trust_model": True} if trust_model else {}
    policy = agent.load_policy(folder, seed, **trust)
    # A suite's job names its task (a registered variant); the default task otherwise.
    env = gym.make(read_job_task(folder), **dict(agent.eval_env_kwargs))
    try:
        failures = []
        for row in failed:
            seed = int(row["seed"])
            views, success, episode_return = replay(env, policy, seed)
            reproduced = same_episode(row, views, success, episode_return)
            failures.append(describe(seed, views, reproduced))
        return failures
    finally:
        env.close()


def summary_text(failures: Sequence[Failure], episodes: int | None = None) -> str:
    """A table of the failures and the count of each ending."""
    if not failures:
        return "no failed episodes"
    header = (
        f"{'seed':>8} {'ending':<18} {'cmds':>4} {'seen':>4} {'last':>4} {'px':>5} "
        f"{'dist m':>6} {'pan':>5} {'tilt':>5} {'rolled':>6} {'end m':>5}"
    )
    lines = [header]
    for f in failures:
        lines.append(
            f"{f.seed:>8} {f.ending:<18} {f.commands:>4} {f.seen_commands:>4} "
            f"{f.last_seen:>4} {f.last_seen_pixels:>5} {f.last_seen_distance_m:>6.2f} "
            f"{f.last_seen_pan:>5.2f} {f.last_seen_tilt:>5.2f} {f.rolled_after_m:>6.2f} "
            f"{f.final_distance_m:>5.2f}"
            + ("" if f.reproduced else "  (replay differs from the stored episode)")
        )
    counts = Counter(f.ending for f in failures)
    of = f" of {episodes} episodes" if episodes is not None else ""
    lines.append(
        f"{len(failures)} failures{of}: "
        + ", ".join(f"{ending} {counts[ending]}" for ending in ENDINGS if counts[ending])
    )
    return "\n".join(lines)


@dataclass
class FailuresArgs:
    """Options of ``python -m baselines.failures``."""

    run_dir: Annotated[str, tyro.conf.Positional]
    """A job folder of baselines.compare (runs/ENV__AGENT__SEED, with job.json and episodes.csv)."""
    csv: str | None = None
    """Also write the failures to this CSV file (one row each)."""
    limit: int | None = None
    """Replay only the first LIMIT failures."""
    trust_model: bool = False
    """Load an SB3 model.zip without a matching recorded SHA-256 (it runs pickled code: only a file from a source you trust)."""


def main(argv: Sequence[str] | None = None) -> int:
    """Command-line entry point; returns 0 (2 for a bad folder or option)."""
    prog = "python -m baselines.failures"
    args = parse(FailuresArgs, argv, prog, __doc__.split("\n", 1)[0] if __doc__ else "")
    if args.limit is not None and args.limit < 1:
        fail(prog, f"--limit must be >= 1, got {args.limit}")
    try:
        failures = run_failures(args.run_dir, args.limit, trust_model=args.trust_model)
        episodes, _ = read_failed_episodes(args.run_dir)
    except (OSError, ValueError) as error:
        fail(prog, str(error))
    print(summary_text(failures, episodes))
    if args.csv:
        columns = list(Failure.__dataclass_fields__)
        write_csv_atomic(args.csv, [asdict(f) for f in failures], columns)
        print(f"written: {args.csv}")
    return 0


if __name__ == "__main__":
    os.environ.setdefault("MPLBACKEND", "Agg")
    sys.exit(main())
