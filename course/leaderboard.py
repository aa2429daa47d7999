"""The leaderboard: ``python -m course.leaderboard RESULTS_DIR``.

Reads every ``*_results.json`` under ``RESULTS_DIR`` (the results files the grader
writes, see :mod:`course.results`), keeps those measured on the same env version and
the same seeds, ranks them (success rate, then fewer commands to the ball, then higher
mean return) and writes ``leaderboard.md`` and a static ``leaderboard.html`` (no
JavaScript, no network) into ``--output-dir``. Files from another env version, another
seed set or of another assignment are refused, each with its reason, in both pages and
on the standard error.

The expected seed set is ``--seeds-sha256``, else the hash of the grader's seeds
(``--seeds-file``, ``AIBO_GRADER_SEEDS`` or the public seeds) for ``--episodes``.
"""

from __future__ import annotations

import argparse
import html
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from aibo_common.files import write_text_atomic
from course.evaluation import grader_seeds, seeds_hash
from course.results import env_version, load_results

__all__ = ["Leaderboard", "build", "main", "to_html", "to_markdown"]

DEFAULT_EPISODES = 50
"""Episodes of the expected seed set when ``--episodes`` is not given (assignments 1 and 3)."""


@dataclass(frozen=True)
class Leaderboard:
    """Ranked results and the refused files.

    Attributes:
        title: The page title.
        rows: Accepted results records, best first.
        refused: ``(file, reason)`` for every file left out.
        env_version: The env version every row was measured on.
        seeds_sha256: The seed set every row was measured on.
    """

    title: str
    rows: tuple[dict[str, Any], ...]
    refused: tuple[tuple[str, str], ...]
    env_version: int
    seeds_sha256: str


def _rank_key(record: dict[str, Any]) -> tuple[float, float, float, str]:
    commands = record["mean_commands"]
    return (
        -record["success_rate"],
        commands if commands is not None else math.inf,
        -record["mean_reward"],
        record["name"],
    )


def build(
    folder: str | Path,
    *,
    seeds_sha256: str,
    assignment: str | None = None,
    title: str = "AiboApproachBall-v0 leaderboard",
) -> Leaderboard:
    """Rank the results files under ``folder``.

    Args:
        folder: Searched recursively for ``*_results.json``.
        seeds_sha256: The seed set a file must have been measured on.
        assignment: Keep only this assignment's files (``None``: any).
        title: The page title.

    Returns:
        The leaderboard.

    Raises:
        ValueError: If ``folder`` is not a folder.
    """
    root = Path(folder)
    if not root.is_dir():
        raise ValueError(f"results folder {str(root)!r} does not exist")
    version = env_version()
    rows, refused = [], []
    for path in sorted(root.rglob("*_results.json")):
        name = str(path.relative_to(root))
        try:
            record = load_results(path)
        except ValueError as error:
            refused.append((name, str(error).removeprefix(f"{path}: ")))
            continue
        if record["env_version"] != version:
            refused.append((name, f"env version v{record['env_version']}, not v{version}"))
        elif record["seeds_sha256"] != seeds_sha256:
            refused.append((name, f"other seeds (sha256 {record['seeds_sha256'][:12]}...)"))
        elif assignment is not None and record["assignment"] != assignment:
            refused.append((name, f"assignment {record['assignment']!r}, not {assignment!r}"))
        else:
            rows.append(record)
    return Leaderboard(
        title, tuple(sorted(rows, key=_rank_key)), tuple(refused), version, seeds_sha256
    )


_COLUMNS = ("rank", "name", "success", "commands to ball", "mean return", "episodes", "falls")


def _cells(rank: int, record: dict[str, Any]) -> tuple[str, ...]:
    commands = record["mean_commands"]
    return (
        str(rank),
        record["name"],
        f"{100 * record['success_rate']:.1f} %",
        "-" if commands is None else f"{commands:.1f} +- {record['std_commands']:.1f}",
        f"{record['mean_reward']:.2f} +- {record['std_reward']:.2f}",
        str(record["n_evaluation_episodes"]),
        str(record["falls"]),
    )


def _caption(board: Leaderboard) -> str:
    return (
        f"AiboApproachBall-v{board.env_version}, seeds sha256 {board.seeds_sha256[:12]}...; "
        "ranked by success, then commands to the ball, then return."
    )


def to_markdown(board: Leaderboard) -> str:
    """The leaderboard as a Markdown page."""
    lines = [f"# {board.title}", "", _caption(board), ""]
    lines.append("| " + " | ".join(_COLUMNS) + " |")
    lines.append("|" + "---|" * len(_COLUMNS))
    for rank, record in enumerate(board.rows, 1):
        cells = (c.replace("|", "\\|") for c in _cells(rank, record))
        lines.append("| " + " | ".join(cells) + " |")
    if board.refused:
        lines += ["", "Refused:", ""]
        lines += [f"- `{name}`: {reason}" for name, reason in board.refused]
    return "\n".join(lines) + "\n"


_STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 60em; color: #222; }
table { border-collapse: collapse; width: 100%; }
th, td { border-bottom: 1px solid #ccc; padding: 0.4em 0.8em; text-align: right; }
td:nth-child(2), th:nth-child(2) { text-align: left; }
tbody tr:first-child { font-weight: bold; }
caption { caption-side: bottom; padding-top: 0.6em; color: #555; }
"""


def to_html(board: Leaderboard) -> str:
    """The leaderboard as a static, self-contained HTML page."""
    escape = html.escape
    head = "".join(f"<th>{escape(c)}</th>" for c in _COLUMNS)
    body = "\n".join(
        f'<tr class="entry" data-rank="{rank}">'
        + "".join(f"<td>{escape(c)}</td>" for c in _cells(rank, record))
        + "</tr>"
        for rank, record in enumerate(board.rows, 1)
    )
    refused = "".join(
        f"<li><code>{escape(name)}</code>: {escape(reason)}</li>" for name, reason in board.refused
    )
    refused_block = f'<h2>Refused</h2>\n<ul id="refused">{refused}</ul>' if refused else ""
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{escape(board.title)}</title>
<style>{_STYLE}</style>
</head>
<body>
<h1>{escape(board.title)}</h1>
<table id="leaderboard">
<caption>{escape(_caption(board))}</caption>
<thead><tr>{head}</tr></thead>
<tbody>
{body}
</tbody>
</table>
{refused_block}
</body>
</html>
"""


def main(argv: Sequence[str] | None = None) -> int:
    """The command line; returns the exit code."""
    parser = argparse.ArgumentParser(
        prog="python -m course.leaderboard", description="Rank a folder of results files."
    )
    parser.add_argument("results_dir", type=Path, help="folder of *_results.json files")
    parser.add_argument("--output-dir", type=Path, default=Path("leaderboard"))
    parser.add_argument("--assignment", help="keep only this assignment's results")
    parser.add_argument("--title", default="AiboApproachBall-v0 leaderboard")
    parser.add_argument("--seeds-sha256", help="the expected seed set's hash")
    parser.add_argument(
        "--seeds-file", type=Path, help="the grader's seeds (else $AIBO_GRADER_SEEDS)"
    )
    parser.add_argument("--episodes", type=int, default=DEFAULT_EPISODES, help="episodes graded")
    args = parser.parse_args(argv)
    try:
        expected = args.seeds_sha256 or seeds_hash(grader_seeds(args.episodes, args.seeds_file))
        board = build(
            args.results_dir, seeds_sha256=expected, assignment=args.assignment, title=args.title
        )
    except (ValueError, FileNotFoundError) as error:
        parser.error(str(error))
    for name, reason in board.refused:
        print(f"refused {name}: {reason}", file=sys.stderr)
    markdown = write_text_atomic(args.output_dir / "leaderboard.md", to_markdown(board))
    page = write_text_atomic(args.output_dir / "leaderboard.html", to_html(board))
    print(f"{len(board.rows)} ranked, {len(board.refused)} refused: wrote {markdown} and {page}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
