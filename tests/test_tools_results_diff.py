"""tools/results_diff.py: the episode-by-episode check of two comparison reports."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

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
