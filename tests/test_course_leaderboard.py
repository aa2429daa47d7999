"""The leaderboard command: ranking, refusals, and the page in a real headless browser."""

from __future__ import annotations

import copy
import json
import re
from pathlib import Path

import pytest
from _chromium import dump_dom

from course.evaluation import public_seeds, seeds_hash
from course.leaderboard import build, main
from course.results import make_results, write_results
from envs.evaluation import EpisodeResult, EvaluationResult

SEEDS = seeds_hash(public_seeds(50))


def _record(name: str, successes: int, commands: int, seeds: str = SEEDS) -> dict:
    episodes = tuple(
        EpisodeResult(seed=i, success=i < successes, commands_to_ball=commands if i < successes else None,
                      length=commands if i < successes else 200, episode_return=float(commands), fell=False)
        for i in range(4)
    )  # fmt: skip
    return make_results(EvaluationResult(episodes), name=name, seeds_sha256=seeds, assignment="a1")


@pytest.fixture
def results_dir(tmp_path: Path) -> Path:
    folder = tmp_path / "results"
    write_results(_record("slow <b>", 4, 30), folder / "slow_results.json")
    write_results(_record("fast", 4, 22), folder / "fast_results.json")
    write_results(_record("unreliable", 3, 15), folder / "sub" / "unreliable_results.json")
    old = copy.deepcopy(_record("old env", 4, 10))
    old["env_version"] = 1
    write_results(old, folder / "old_results.json")
    write_results(_record("private", 4, 10, "f" * 64), folder / "private_results.json")
    (folder / "broken_results.json").write_text("{not json")
    return folder


def test_ranks_by_success_then_commands_and_refuses_mismatches(results_dir: Path) -> None:
    board = build(results_dir, seeds_sha256=SEEDS)
    assert [r["name"] for r in board.rows] == ["fast", "slow <b>", "unreliable"]
    reasons = dict(board.refused)
    assert reasons["old_results.json"] == "env version v1, not v0"
    assert reasons["private_results.json"].startswith("other seeds (sha256 ffffffffffff")
    assert reasons["broken_results.json"].startswith("not JSON")
    assert build(results_dir, seeds_sha256=SEEDS, assignment="a2").rows == ()


def test_command_writes_markdown_and_html_that_a_browser_shows(
    results_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "board"
    assert main([str(results_dir), "--output-dir", str(out), "--episodes", "50"]) == 0
    captured = capsys.readouterr()
    assert "3 ranked, 3 refused" in captured.out and "refused old_results.json" in captured.err
    markdown = (out / "leaderboard.md").read_text()
    assert "| 1 | fast | 100.0 % | 22.0 +- 0.0 |" in markdown
    dom, console = dump_dom(out / "leaderboard.html")
    assert console == []
    rows = re.findall(r'<tr class="entry" data-rank="(\d)"><td>\d</td><td>([^<]*)</td>', dom)
    assert rows == [("1", "fast"), ("2", "slow &lt;b&gt;"), ("3", "unreliable")]
    assert dom.count("<li><code>") == 3 and "old env" not in dom


def test_bad_folder_is_a_usage_error(tmp_path: Path) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main([str(tmp_path / "nowhere")])
    assert exit_info.value.code == 2


def test_the_grader_output_feeds_the_leaderboard(tmp_path: Path) -> None:
    from course.grading import grade

    root = Path(__file__).resolve().parents[1]
    report = grade("a1", root / "course" / "solutions" / "a1", episodes=2, output_dir=tmp_path)
    assert report.passed
    board = build(tmp_path, seeds_sha256=seeds_hash(public_seeds(2)))
    assert [r["name"] for r in board.rows] == ["a1"] and board.refused == ()
    assert json.loads((tmp_path / "a1_policy_results.json").read_text())["assignment"] == "a1"
