"""Compare two comparison reports episode by episode: which agents' runs are unchanged.

A check for refactors and fixes: run the same preset before and after a change, then

    python tools/results_diff.py docs/results/full /work/results_full

prints, per agent present in both reports, how many of its held-out episodes (the
``episodes.csv`` rows of the agent, in order: runs by seed, then episodes by seed) have
the same seed, success, commands to the ball, length and fall, and how many the same
return, as a Markdown table. An
agent whose episodes all match behaves identically; equal episodes with other returns
mean only the reward changed.

Both files must have the report's columns (``agent``, the behaviour columns and
``episode_return``, a finite number); anything else is a one-line error (exit status 2)
naming the file, the row and the column.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path

from aibo_common.reading import InvalidFileError, read_csv

EPISODES = "episodes.csv"
BEHAVIOUR = ("seed", "success", "commands_to_ball", "length", "fell")
"""The columns that say what happened in an episode (the return is compared apart)."""
COLUMNS = ("agent", *BEHAVIOUR, "episode_return")
"""The columns both files must have."""


def read_episodes(folder: Path) -> dict[str, list[dict[str, str]]]:
    """The ``episodes.csv`` rows of a report folder, by agent, in file order.

    Raises:
        FileNotFoundError: If the folder has no ``episodes.csv``.
        aibo_common.reading.InvalidFileError: If it is not a CSV with :data:`COLUMNS`, or
            a return is not a finite number (naming the row).
    """
    path = folder / EPISODES
    if not path.exists():
        raise FileNotFoundError(f"{path} not found: pass a comparison's output folder")
    rows: dict[str, list[dict[str, str]]] = defaultdict(list)
    for number, row in enumerate(read_csv(path, COLUMNS), start=1):
        try:
            value = float(row["episode_return"])
        except ValueError:
            value = math.nan
        if not math.isfinite(value):
            raise InvalidFileError(
                path, f"in row {number} must be a finite number, got {row['episode_return'][:20]!r}",
                "episode_return",
            )  # fmt: skip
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
        behaviour = sum(all(a[k] == b[k] for k in BEHAVIOUR) for a, b in pairs)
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
    """Print the table; exit status 2 with a one-line message for a missing or bad file."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", type=Path, help="the earlier report folder")
    parser.add_argument("after", type=Path, help="the later report folder")
    args = parser.parse_args(argv)
    try:
        print(diff_table(args.before, args.after))
    except (FileNotFoundError, InvalidFileError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
