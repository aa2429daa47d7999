"""Compare two comparison reports episode by episode: which agents' runs are unchanged.

A check for refactors and fixes: run the same preset before and after a change, then

    python tools/results_diff.py docs/results/full /work/results_full

prints, per agent present in both reports, how many of its held-out episodes (the
``episodes.csv`` rows of the agent, in order: runs by seed, then episodes by seed) have
the same seed, success, commands to the ball, length and fall, and how many the same
return, as a Markdown table. An
agent whose episodes all match behaves identically; equal episodes with other returns
mean only the reward changed.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path

EPISODES = "episodes.csv"
BEHAVIOUR = ("seed", "success", "commands_to_ball", "length", "fell")
"""The columns that say what happened in an episode (the return is compared apart)."""


def read_episodes(folder: Path) -> dict[str, list[dict[str, str]]]:
    """The ``episodes.csv`` rows of a report folder, by agent, in file order.

    Raises:
        FileNotFoundError: If the folder has no ``episodes.csv``.
    """
    path = folder / EPISODES
    if not path.is_file():
        raise FileNotFoundError(f"{path} not found: pass a comparison's output folder")
    rows: dict[str, list[dict[str, str]]] = defaultdict(list)
    with path.open(newline="") as stream:
        for row in csv.DictReader(stream):
            rows[row["agent"]].append(row)
    return dict(rows)


def same_return(a: str, b: str) -> bool:
    """Whether two returns agree to 1e-9 (relative)."""
    return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=1e-12)


def diff_table(before: Path, after: Path) -> str:
    """The Markdown table of the agents both reports hold."""
    old, new = read_episodes(before), read_episodes(after)
    lines = [
        "| agent | episodes | same behaviour | same return |",
        "|---|---|---|---|",
    ]
    for agent in [name for name in old if name in new]:
        pairs = list(zip(old[agent], new[agent], strict=False))
        behaviour = sum(all(a[k] == b[k] for k in BEHAVIOUR if k in a) for a, b in pairs)
        returns = sum(same_return(a["episode_return"], b["episode_return"]) for a, b in pairs)
        count = (
            f"{len(pairs)}"
            if len(old[agent]) == len(new[agent])
            else (f"{len(pairs)} (before {len(old[agent])}, after {len(new[agent])})")
        )
        lines.append(f"| {agent} | {count} | {behaviour} | {returns} |")
    only = sorted(set(old) ^ set(new))
    if only:
        lines.append("")
        lines.append(f"In one report only: {', '.join(only)}.")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Print the table; exit status 2 with a message for a folder without episodes."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", type=Path, help="the earlier report folder")
    parser.add_argument("after", type=Path, help="the later report folder")
    args = parser.parse_args(argv)
    try:
        print(diff_table(args.before, args.after))
    except FileNotFoundError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
