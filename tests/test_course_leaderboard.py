"""The leaderboard: signed files only, one board per setting, refusals, and the page in a browser."""

from __future__ import annotations

import copy
import json
import random
import re
from pathlib import Path

import pytest
from _chromium import dump_dom

from course.evaluation import public_seeds, seeds_hash
from course.leaderboard import build, main
from course.results import make_results, write_results
from course.signing import new_key, sign
from envs.evaluation import EpisodeResult, EvaluationResult

SEEDS = {"a1": seeds_hash(public_seeds(4)), "a4": seeds_hash(public_seeds(4))}
EPISODES = {"a1": 4, "a4": 4}
KEY = bytes(range(32))


def _record(
    name: str, successes: int, commands: int, *, assignment: str = "a1",
    evaluation: str = "policy", env_kwargs: dict | None = None, key: bytes | None = KEY,
) -> dict:  # fmt: skip
    episodes = tuple(
        EpisodeResult(seed=i, success=i < successes, commands_to_ball=commands if i < successes else None,
                      length=commands if i < successes else 200, episode_return=float(commands), fell=False)
        for i in range(4)
    )  # fmt: skip
    return make_results(
        EvaluationResult(episodes), name=name, seeds_sha256=SEEDS["a1"], assignment=assignment,
        evaluation=evaluation, env_kwargs=env_kwargs, key=key,
    )  # fmt: skip


def _resigned(record: dict, **change: object) -> dict:
    return sign({**copy.deepcopy(record), **change}, KEY)


@pytest.fixture
def results_dir(tmp_path: Path) -> Path:
    folder = tmp_path / "results"
    write_results(_record("slow <b>", 4, 30), folder / "slow_a1_policy_results.json")
    write_results(_record("fast", 4, 22), folder / "fast_a1_policy_results.json")
    write_results(
        _record("unreliable", 3, 15), folder / "sub" / "unreliable_a1_policy_results.json"
    )
    write_results(
        _record("fast", 4, 40, assignment="a4", evaluation="continue",
                env_kwargs={"episode_ending": "continue"}),
        folder / "fast_a4_continue_results.json",
    )  # fmt: skip
    refused = {
        "old": _resigned(_record("old env", 4, 10), env_version=1),
        "private": _resigned(_record("private", 4, 10), seeds_sha256="f" * 64),
        "easy": _resigned(_record("easy", 4, 5), env_kwargs={"goal_ball_pixels": 100}),
        "one": _resigned(_record("one", 4, 5), n_evaluation_episodes=1, success_rate=1.0),
        "package": _resigned(_record("package", 4, 5), package_version="9.9"),
        "unsigned": _record("unsigned", 4, 5, key=None),
        "edited": {**_record("edited", 1, 50), "success_rate": 1.0, "mean_commands": 5.0},
        "unsandboxed": _resigned(_record("unsandboxed", 4, 5), sandbox="none"),
        "baseline": _resigned(_record("handcrafted", 4, 5), evaluation="handcrafted"),
    }
    for name, record in refused.items():
        (folder / f"{name}_results.json").write_text(json.dumps(record))
    (folder / "broken_results.json").write_text("{not json")
    (folder / "nan_results.json").write_text(
        json.dumps(_record("nan", 4, 5)).replace('"mean_commands": 5.0', '"mean_commands": NaN')
    )
    (folder / "deep_results.json").write_text("[" * 20_000 + "]" * 20_000)
    (folder / "folder_results.json").mkdir()
    return folder


def test_ranks_signed_standard_entries_and_refuses_the_rest(results_dir: Path) -> None:
    board = build(results_dir, key=KEY, seeds_sha256=SEEDS, episodes=EPISODES)
    a1 = next(b for b in board.boards if b.title == "a1: policy")
    assert [r["name"] for _, r in a1.rows] == ["fast", "slow <b>", "unreliable"]
    a4 = next(b for b in board.boards if b.title == "a4: continue")
    assert [r["name"] for _, r in a4.rows] == ["fast"]  # a4's endings on boards of their own
    reasons = dict(board.refused)
    assert reasons["old_results.json"] == "env AiboApproachBall-v0 v1, not AiboApproachBall-v0"
    assert reasons["private_results.json"].startswith("other seeds (sha256 ffffffffffff")
    assert reasons["easy_results.json"].startswith("env_kwargs {'goal_ball_pixels': 100}, not")
    assert reasons["one_results.json"] == "1 episodes, not 4"
    assert reasons["package_results.json"].startswith("package version 9.9, not")
    assert reasons["unsigned_results.json"].startswith("unsigned")
    assert reasons["edited_results.json"].startswith("bad signature")
    assert reasons["unsandboxed_results.json"] == "graded with --sandbox none, not in the sandbox"
    assert reasons["baseline_results.json"] == "evaluation 'handcrafted' is not one a1 ranks"
    assert reasons["broken_results.json"].startswith("not JSON")
    assert "NaN is not a number" in reasons["nan_results.json"]
    assert reasons["deep_results.json"] == "JSON nested too deeply"
    assert reasons["folder_results.json"] == "not a regular file"
    assert all("\n" not in reason for reason in reasons.values())


def test_the_ranking_does_not_depend_on_file_order(tmp_path: Path) -> None:
    records = [_record(f"s{i}", i % 5, 20 + (i * 7) % 11) for i in range(12)]
    orders = []
    for attempt in range(3):
        folder = tmp_path / f"r{attempt}"
        shuffled = records[:]
        random.Random(attempt).shuffle(shuffled)
        for index, record in enumerate(shuffled):
            write_results(record, folder / f"{index:02d}_results.json")
        (board,) = build(folder, key=KEY, seeds_sha256=SEEDS, episodes=EPISODES).boards
        orders.append([r["name"] for _, r in board.rows])
    assert orders[0] == orders[1] == orders[2] and len(orders[0]) == 12


def test_roster_lists_the_missing_and_a_newer_grading_supersedes(tmp_path: Path) -> None:
    folder = tmp_path / "results"
    first = _record("alice", 2, 30)
    newer = {**_record("alice", 4, 25), "eval_datetime": "2999-01-01T00:00:00+00:00"}
    write_results(first, folder / "alice_1_results.json")
    write_results(sign(newer, KEY), folder / "alice_2_results.json")
    board = build(
        folder, key=KEY, seeds_sha256={"a1": SEEDS["a1"]}, episodes={"a1": 4},
        roster=["alice", "bob"],
    )  # fmt: skip
    (a1,) = board.boards
    assert [r["success_rate"] for _, r in a1.rows] == [1.0] and a1.missing == ("bob",)
    assert dict(board.refused)["alice_1_results.json"].startswith("superseded by alice_2")


def test_command_writes_markdown_and_html_that_a_browser_shows(
    results_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "board"
    key_file = new_key(tmp_path / "key.hex")
    key_file.write_text(KEY.hex())
    roster = tmp_path / "students.txt"
    roster.write_text("fast\nslow <b>\nunreliable\ncarol\n")
    argv = [str(results_dir), "--output-dir", str(out), "--episodes", "4", "--key-file",
            str(key_file), "--assignment", "a1", "--roster", str(roster)]  # fmt: skip
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert "3 ranked on 1 boards, 14 refused" in captured.out
    assert "refused old_results.json" in captured.err
    markdown = (out / "leaderboard.md").read_text()
    assert "| 1 | fast | 100.0 % | 22.0 +- 0.0 |" in markdown
    assert "Missing (no results file): carol" in markdown
    dom, console = dump_dom(out / "leaderboard.html")
    assert console == []
    rows = re.findall(r'<tr class="entry" data-rank="(\d)"><td>\d</td><td>([^<]*)</td>', dom)
    assert rows == [("1", "fast"), ("2", "slow &lt;b&gt;"), ("3", "unreliable")]
    assert dom.count("<li><code>") == 14 and "old env" not in dom


def test_bad_folder_or_no_key_is_a_usage_error(tmp_path: Path) -> None:
    key_file = new_key(tmp_path / "key.hex")
    for argv in ([str(tmp_path / "nowhere"), "--key-file", str(key_file)],
                 [str(key_file), "--key-file", str(key_file)], [str(tmp_path)]):  # fmt: skip
        with pytest.raises(SystemExit) as exit_info:
            main(argv)
        assert exit_info.value.code == 2


@pytest.mark.render
def test_the_grader_output_feeds_the_leaderboard_with_its_replay(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import course.replay
    from course.grade import write_outputs
    from course.grading import grade

    monkeypatch.setattr(course.replay, "MAX_FRAMES", 4)  # a short GIF: software GL is slow
    root = Path(__file__).resolve().parents[1]
    report = grade("a1", root / "teacher" / "solutions" / "a1", episodes=2, question="3")
    assert report.passed
    write_outputs(report, tmp_path, name="alice", key=KEY, replay=True)
    board = build(tmp_path, key=KEY, seeds_sha256={"a1": seeds_hash(public_seeds(2))},
                  episodes={"a1": 2})  # fmt: skip
    assert [r["name"] for r in board.rows] == ["alice"] and board.refused == ()
    assert board.replays == {"a1_policy_results.json": tmp_path / "a1_policy_replay.gif"}
    import imageio.v2 as imageio

    assert len(imageio.mimread(tmp_path / "a1_policy_replay.gif")) == 4
    (tmp_path / "a1_policy_replay.gif").write_bytes(b"GIF89a")  # swapped: not shown
    assert build(tmp_path, key=KEY, seeds_sha256={"a1": seeds_hash(public_seeds(2))},
                 episodes={"a1": 2}).replays == {}  # fmt: skip
