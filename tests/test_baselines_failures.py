"""``baselines.failures``: the failure labels by hand, and a replay of a real failed episode."""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import pytest

import envs
from aibo_common.files import write_csv_atomic
from baselines.agents import load_random_policy
from baselines.failures import (
    CLOSE_M,
    KICKED_M,
    Failure,
    StepView,
    classify,
    describe,
    main,
    run_failures,
    same_episode,
    summary_text,
)
from baselines.harness.jobs import EPISODE_FIELDS
from envs.evaluation import run_episodes


def view(visible: bool = False, *, distance: float = 1.0, ball_x: float = 0.0,
         fell: bool = False, pixels: int = 0, tilt: float = 0.5) -> StepView:  # fmt: skip
    return StepView(visible, pixels, -0.4, tilt, distance, ball_x, 0.0, fell)


def test_every_ending_by_hand() -> None:
    near = CLOSE_M - 0.01
    kicked = KICKED_M + 0.01
    assert classify([view(), view()]) == ("never_seen", 0)
    assert classify([view(True), view(fell=True)]) == ("fell", 1)
    assert classify([view(), view(True), view(True)]) == ("seen_at_timeout", 3)
    assert classify([view(True, distance=CLOSE_M), view()]) == ("lost_far", 1)
    assert classify([view(True, distance=near), view(ball_x=KICKED_M)]) == ("lost_close", 1)
    assert classify([view(), view(True, distance=near), view(ball_x=kicked)]) == (
        "lost_close_kicked", 2)  # fmt: skip
    assert classify([view(), view(fell=True), view(fell=True)]) == ("fell", 0)  # never seen
    # The roll counts both axes: 0.08 m along x and y is 0.113 m, more than KICKED_M.
    rolled = StepView(False, 0, 0.0, 0.5, 1.0, 0.08, 0.08, False)
    assert classify([view(True, distance=near), rolled]) == ("lost_close_kicked", 1)
    with pytest.raises(ValueError, match="^an episode has at least one command; got none$"):
        classify([])


def test_describe_reports_the_last_sighting_and_the_roll_by_hand() -> None:
    views = [
        view(True, distance=0.5, pixels=300, tilt=0.6),
        view(True, distance=0.2, pixels=1400, tilt=1.0),
        StepView(False, 0, -1.5, 1.1, 0.9, 0.6, 0.8, False),
    ]
    failure = describe(7, views)
    assert failure.ending == "lost_close_kicked"
    assert (failure.seed, failure.commands, failure.seen_commands) == (7, 3, 2)
    assert (failure.last_seen, failure.last_seen_pixels) == (2, 1400)
    assert (failure.last_seen_distance_m, failure.last_seen_tilt) == (0.2, 1.0)
    assert failure.last_seen_pan == -0.4
    assert failure.rolled_after_m == pytest.approx(1.0)  # (0, 0) to (0.6, 0.8)
    assert (failure.final_distance_m, failure.final_tilt) == (0.9, 1.1)
    assert failure.reproduced
    assert not describe(7, views, reproduced=False).reproduced
    # The replay check: a failed stored episode of the same length, fall and return.
    row = {"length": "3", "fell": "False", "episode_return": "1.25"}
    assert same_episode(row, views, False, 1.25)
    assert not same_episode({**row, "length": "4"}, views, False, 1.25)
    assert not same_episode(row, views, True, 1.25)  # the replay reached the ball
    assert not same_episode({**row, "fell": "True"}, views, False, 1.25)
    assert not same_episode(row, views, False, 1.26)
    never = describe(8, [view(), view()])
    assert never.last_seen_pixels == 0 and math.isnan(never.last_seen_distance_m)


def test_step_view_places_the_ball_from_the_pose_and_bearing() -> None:
    info = {"yaw": math.pi / 2, "ball_bearing": -math.pi / 2, "ball_distance": 2.0,
            "x": 1.0, "y": -1.0, "ball_visible": True, "ball_pixels": 12,
            "head_pan": -0.7, "head_tilt": 0.3, "fell": False}  # fmt: skip
    seen = StepView.from_info(info)
    assert (seen.ball_x, seen.ball_y) == pytest.approx((3.0, -1.0))  # heading 0: along +x
    assert seen.fell is False and StepView.from_info({**info, "fell": True}).fell is True
    assert (seen.visible, seen.pixels, seen.distance) == (True, 12, 2.0)
    assert (seen.head_pan, seen.head_tilt) == (-0.7, 0.3)


def _job_folder(folder: Path, seeds: list[int], successes: list[bool] | None = None) -> Path:
    """A finished random-agent job folder whose episodes.csv holds real episodes."""
    folder.mkdir(parents=True)
    (folder / "job.json").write_text(json.dumps({"config": {"agent": "random", "seed": 0}}))
    env = gym.make(envs.ENV_ID)
    try:
        # One fresh policy per episode, as the replay makes them.
        rows = [run_episodes(env, load_random_policy(folder, 0), [s]).to_records()[0]
                for s in seeds]  # fmt: skip
    finally:
        env.close()
    for row, success in zip(rows, successes or [], strict=False):
        row["success"] = success
    write_csv_atomic(folder / "episodes.csv", rows, EPISODE_FIELDS)
    return folder


def test_the_cli_replays_a_real_failed_episode(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:  # fmt: skip
    folder = _job_folder(tmp_path / "run", [1_000_001])
    with (folder / "episodes.csv").open() as stream:
        stored = next(csv.DictReader(stream))
    assert stored["success"] == "False"  # this random episode fails
    out = tmp_path / "failures.csv"
    assert main([str(folder), "--csv", str(out)]) == 0
    with out.open() as stream:
        (row,) = list(csv.DictReader(stream))
    assert row["seed"] == "1000001" and row["reproduced"] == "True"
    assert row["commands"] == stored["length"]
    expected = "fell" if stored["fell"] == "True" else None
    if expected:
        assert row["ending"] == expected
    else:
        assert row["ending"] in {"never_seen", "lost_far", "lost_close", "lost_close_kicked",
                                 "seen_at_timeout"}  # fmt: skip
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split() == ["seed", "ending", "cmds", "seen", "last", "px", "dist", "m",
                                "pan", "tilt", "rolled", "end", "m"]  # fmt: skip
    cells = lines[1].split()
    assert cells[:5] == ["1000001", row["ending"], row["commands"], row["seen_commands"],
                         row["last_seen"]]  # fmt: skip
    assert cells[5] == row["last_seen_pixels"]
    for cell, key in zip(cells[6:], ["last_seen_distance_m", "last_seen_pan", "last_seen_tilt",
                                     "rolled_after_m", "final_distance_m"], strict=True):  # fmt: skip
        assert cell == f"{float(row[key]):.2f}"
    assert lines[2] == f"1 failures of 1 episodes: {row['ending']} 1"
    assert lines[3] == f"written: {out}" and len(lines) == 4
    assert list(row) == list(Failure.__dataclass_fields__)


def test_a_replay_that_differs_from_the_stored_episode_is_flagged(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # The stored row says the episode failed after 3 commands; the replay runs it in full.
    folder = _job_folder(tmp_path / "run", [1_000_001])
    rows = [{**row, "length": "3"} for row in csv.DictReader((folder / "episodes.csv").open())]
    write_csv_atomic(folder / "episodes.csv", rows, EPISODE_FIELDS)
    out = tmp_path / "f.csv"
    assert main([str(folder), "--csv", str(out)]) == 0
    assert next(csv.DictReader(out.open()))["reproduced"] == "False"
    flagged = capsys.readouterr().out.splitlines()[1]
    assert flagged.endswith("  (replay differs from the stored episode)")
    # The same length but another return, or another fall: not the stored episode either.
    stored = list(csv.DictReader((_job_folder(tmp_path / "again", [1_000_001]) /
                                  "episodes.csv").open()))  # fmt: skip
    for change in ({"episode_return": str(float(stored[0]["episode_return"]) + 0.5)},
                   {"fell": str(stored[0]["fell"] != "True")}):  # fmt: skip
        write_csv_atomic(folder / "episodes.csv", [{**stored[0], **change}], EPISODE_FIELDS)
        assert [f.reproduced for f in run_failures(folder)] == [False]
    write_csv_atomic(folder / "episodes.csv", stored, EPISODE_FIELDS)
    assert [f.reproduced for f in run_failures(folder)] == [True]
    # A stored failure of a controller that reaches the ball: the replay succeeds.
    (folder / "job.json").write_text(json.dumps({"config": {"agent": "handcrafted", "seed": 0}}))
    (replayed,) = run_failures(folder)
    assert not replayed.reproduced and replayed.commands < 200
    # Even when the stored row has the replay's length, fall and return: it succeeded.
    from baselines.agents import load_handcrafted_policy

    env = gym.make(envs.ENV_ID)
    try:
        (success_row,) = run_episodes(
            env, load_handcrafted_policy(folder, 0), [1_000_001]
        ).to_records()
    finally:
        env.close()
    write_csv_atomic(folder / "episodes.csv", [{**success_row, "success": False}], EPISODE_FIELDS)
    (replayed,) = run_failures(folder)
    assert not replayed.reproduced


def test_summary_counts_every_ending_in_order_and_limit_replays_the_first(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    def failure(seed: int, ending: str) -> Failure:
        return Failure(seed, ending, 200, 0, 0, 0, math.nan, math.nan, math.nan, math.nan,  # type: ignore[arg-type]
                       1.0, 0.5, True)  # fmt: skip

    text = summary_text([failure(1, "lost_far"), failure(2, "fell"), failure(3, "lost_far")])
    assert text.splitlines()[-1] == "3 failures: fell 1, lost_far 2"
    assert summary_text([]) == "no failed episodes"
    folder = _job_folder(tmp_path / "run", [1_000_001, 1_000_002, 1_000_003])
    stored = list(csv.DictReader((folder / "episodes.csv").open()))
    assert [r["success"] for r in stored] == ["False"] * 3
    assert [f.seed for f in run_failures(folder, limit=2)] == [1_000_001, 1_000_002]
    assert main([str(folder), "--limit", "1"]) == 0
    assert "1 failures of 3 episodes" in capsys.readouterr().out


def test_a_folder_without_failures_says_so(tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:  # fmt: skip
    folder = _job_folder(tmp_path / "run", [1_000_001], successes=[True])
    assert main([str(folder)]) == 0
    assert "no failed episodes" in capsys.readouterr().out


def test_bad_folders_are_refused_with_the_reason(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:  # fmt: skip
    with pytest.raises(SystemExit) as exit_info:
        main([str(tmp_path)])
    assert exit_info.value.code == 2
    assert "not a finished job folder of baselines.compare: no job.json" in capsys.readouterr().err
    (tmp_path / "job.json").write_text(json.dumps({"config": {"agent": "nobody", "seed": 0}}))
    with pytest.raises(SystemExit):
        main([str(tmp_path)])  # job.json but no episodes.csv
    assert "not a finished job folder of baselines.compare: no episodes.csv" in (
        capsys.readouterr().err)  # fmt: skip
    (tmp_path / "episodes.csv").write_text("seed,success,length\n1,False,200\n")
    with pytest.raises(SystemExit):
        main([str(tmp_path)])
    assert capsys.readouterr().err.startswith(
        "python -m baselines.failures: error: unknown agent 'nobody'; registered: random, "
    )
    (tmp_path / "job.json").write_text(json.dumps({"config": {}}))
    with pytest.raises(SystemExit):
        main([str(tmp_path)])
    assert "names no agent and seed" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main([str(tmp_path), "--limit", "0"])
    assert (
        capsys.readouterr().err
        == "python -m baselines.failures: error: --limit must be >= 1, got 0\n"
    )


def test_the_help_names_the_command_and_says_what_it_does(
    capsys: pytest.CaptureFixture[str],
) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(["--help"])
    assert exit_info.value.code == 0
    text = capsys.readouterr().out
    assert "usage: python -m baselines.failures " in text
    first_line = (
        "Why a run's failed held-out episodes failed: replay each one and say how it ended."
    )
    assert f"\n\n{first_line}\n\n" in text  # the docstring's first line, only


def test_step_view_ball_position_is_the_simulated_one() -> None:
    env = gym.make(envs.ENV_ID)
    try:
        env.reset(seed=5)
        for command in (0, 0, 3, 1, 0, 4):
            info = env.step(command)[4]
            seen = StepView.from_info(info)
            true_xy = env.unwrapped.field.ball_position(env.unwrapped.data)[:2]  # type: ignore[attr-defined]
            assert (seen.ball_x, seen.ball_y) == pytest.approx(tuple(true_xy), abs=1e-9)
    finally:
        env.close()


def test_the_roll_and_the_checks_read_the_right_views_by_hand() -> None:
    a = StepView(True, 10, 0.0, 0.5, 1.0, 1.0, 2.0, False)
    b = StepView(False, 0, 0.0, 0.5, 1.0, 4.0, 6.0, False)
    assert a.distance_to(b) == b.distance_to(a) == pytest.approx(5.0)  # (3, 4) apart
    # Only the last view fell: the episode fell (not any earlier view's verdict).
    views = [view(True), view(), view(fell=True)]
    assert classify(views) == ("fell", 1)
    row = {"length": "3", "fell": "True", "episode_return": "0.0"}
    assert same_episode(row, views, False, 0.0)
    assert same_episode(row, views, False, 1e-12)  # a return of 0 summed in another order
    assert not same_episode(row, views, False, 1e-6)


def test_a_job_config_without_agent_or_seed_or_with_an_unknown_agent_is_refused(
    tmp_path: Path,
) -> None:
    (tmp_path / "episodes.csv").write_text("seed,success,length\n1,False,200\n")
    for config in ({"agent": "random"}, {"seed": 0}, 5, ["agent", "seed"]):
        (tmp_path / "job.json").write_text(json.dumps({"config": config}))
        with pytest.raises(ValueError) as caught:
            run_failures(tmp_path)
        assert (
            str(caught.value) == f"{tmp_path / 'job.json'} names no agent and seed in its 'config'"
        )
    (tmp_path / "job.json").write_text(json.dumps({"config": {"agent": "nobody", "seed": 0}}))
    with pytest.raises(ValueError) as caught:
        run_failures(tmp_path)
    assert str(caught.value).startswith("unknown agent 'nobody'; registered: random, ")


def _turning_policy_of(folder: Path, seed: int) -> Callable[[Any], int]:
    """Privileged: turn in place towards the ball's true bearing (``observation[2]``), with
    the commands stored in the run folder (left, right)."""
    left, right = (int(c) for c in (folder / "commands.txt").read_text().split())
    return lambda observation: left if observation[2] > 0 else right


def test_the_replay_loads_the_policy_from_the_folder_and_uses_the_agents_env(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from baselines import agents
    from baselines.agents import AgentSpec

    spec = AgentSpec("turner", "Turner", "turns in place: never reaches the ball",
                     _turning_policy_of, eval_env_kwargs={"observation_mode": "privileged"})  # fmt: skip
    monkeypatch.setitem(agents.AGENTS, "turner", spec)
    folder = tmp_path / "run"
    folder.mkdir()
    (folder / "commands.txt").write_text("3 4")
    (folder / "job.json").write_text(json.dumps({"config": {"agent": "turner", "seed": 0}}))
    env = gym.make(envs.ENV_ID, observation_mode="privileged")
    try:
        rows = run_episodes(env, _turning_policy_of(folder, 0), [1_000_002]).to_records()
    finally:
        env.close()
    write_csv_atomic(folder / "episodes.csv", rows, EPISODE_FIELDS)
    (failure,) = run_failures(folder)
    assert failure.reproduced and failure.commands == 200
    # The policy really comes from the folder:
    (folder / "commands.txt").write_text("0 0")  # now it walks forward: another episode
    (changed,) = run_failures(folder)
    assert not changed.reproduced


def test_replay_reports_a_success() -> None:
    from baselines.agents import load_handcrafted_policy
    from baselines.failures import replay

    env = gym.make(envs.ENV_ID)
    try:
        policy = load_handcrafted_policy(Path("."), 0)
        stored = run_episodes(env, policy, [1_000_001]).episodes[0]
        views, success, episode_return = replay(env, policy, 1_000_001)
    finally:
        env.close()
    assert stored.success and success
    assert len(views) == stored.length
    assert episode_return == pytest.approx(stored.episode_return, abs=1e-12)
