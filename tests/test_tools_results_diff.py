"""tools/results_diff.py: the episode-by-episode check of two comparison reports."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

TOOL = Path(__file__).resolve().parents[1] / "tools" / "results_diff.py"
HEADER = "agent,run_seed,seed,success,commands_to_ball,length,episode_return,fell\n"


def write_report(folder: Path, rows: list[str]) -> Path:
    folder.mkdir()
    (folder / "episodes.csv").write_text(HEADER + "".join(row + "\n" for row in rows))
    return folder


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, str(TOOL), *args], capture_output=True, text=True)


def test_it_counts_same_behaviour_and_same_return_per_agent(tmp_path: Path) -> None:
    before = write_report(tmp_path / "before", [
        "hand,0,1000000,True,25,25,40.0,False", "hand,0,1000001,True,30,30,38.0,False",
        "ppo,0,1000000,True,27,27,39.0,False", "old,0,1000000,False,,200,1.0,False",
    ])  # fmt: skip
    after = write_report(tmp_path / "after", [
        "hand,0,1000000,True,25,25,28.4,False", "hand,0,1000001,True,30,30,38.0,False",
        "ppo,0,1000000,True,26,26,28.4,False", "new,0,1000000,True,22,22,28.4,False",
    ])  # fmt: skip
    done = run(str(before), str(after))
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert "| hand | 2 | 2 | 1 |" in lines  # same episodes, one return changed
    assert "| ppo | 1 | 0 | 0 |" in lines  # one command fewer: another episode
    assert "In one report only: new, old." in lines


def test_a_folder_without_episodes_is_a_clear_error(tmp_path: Path) -> None:
    done = run(str(tmp_path), str(tmp_path))
    assert done.returncode == 2
    assert "episodes.csv not found: pass a comparison's output folder" in done.stderr


GOOD = ["hand,0,1000000,True,25,25,40.0,False", "hand,0,1000001,True,30,30,38.0,False"]


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("agent,episode_return\nhand,40.0\nhand,38.0\n", "has no column 'seed'"),
        ("run_seed,seed,success,commands_to_ball,length,episode_return,fell\n0,1,True,2,2,1,False\n",
         "has no column 'agent'"),
        (HEADER + "hand,0,1000000,True,25,25,abc,False\n",
         "field 'episode_return' in row 1 must be a finite number, got 'abc'"),
        (HEADER + "hand,0,1000000,True,25,25,nan,False\n", "must be a finite number, got 'nan'"),
        (HEADER + "hand,0,1000000\n", "row 1 has fewer fields than the header's 8"),
        (HEADER + "hand,0,1000000,True,25,25,40.0,False,x\n", "row 1 has more fields"),
        (b"\xff\xfe\x00\x01", "is not UTF-8 text"),
        ("", "has no column 'agent'"),
        (HEADER + "hand,0," + "9" * 200_000 + ",True,25,25,40,False\n", "is not a valid CSV file"),
    ],
)  # fmt: skip
@pytest.mark.parametrize("first", [True, False])
def test_a_malformed_report_is_one_line_naming_the_file(
    tmp_path: Path, content: str | bytes, message: str, first: bool
) -> None:
    """Either side; before, a first file without behaviour columns gave "all same behaviour"."""
    good = write_report(tmp_path / "good", GOOD)
    bad = tmp_path / "bad"
    bad.mkdir()
    path = bad / "episodes.csv"
    path.write_bytes(content) if isinstance(content, bytes) else path.write_text(content)
    done = run(*((str(bad), str(good)) if first else (str(good), str(bad))))
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.startswith(f"error: {path}: ") and message in done.stderr
    assert done.stderr.count("\n") == 1


def test_a_directory_or_a_fifo_named_episodes_is_refused_at_once(tmp_path: Path) -> None:
    good = write_report(tmp_path / "good", GOOD)
    (tmp_path / "dir" / "episodes.csv").mkdir(parents=True)
    (tmp_path / "fifo").mkdir()
    os.mkfifo(tmp_path / "fifo" / "episodes.csv")
    for name, kind in (("dir", "a directory"), ("fifo", "a FIFO")):
        done = run(str(tmp_path / name), str(good))
        path = tmp_path / name / "episodes.csv"
        assert done.returncode == 2 and done.stderr == f"error: {path}: is {kind}, not a file\n"


@pytest.mark.parametrize("name", ["full", "full_mujoco", "twin", "pixels"])
def test_the_published_results_are_read(name: str) -> None:
    folder = Path(__file__).resolve().parents[1] / "docs" / "results" / name
    done = run(str(folder), str(folder))
    assert done.returncode == 0, done.stderr
    rows = [
        line for line in done.stdout.splitlines() if line.startswith("| ") and "---" not in line
    ]
    for row in rows[1:]:  # every agent's episodes all the same as themselves
        _, agent, episodes, behaviour, returns, _ = (cell.strip() for cell in row.split("|"))
        assert episodes == behaviour == returns, row
