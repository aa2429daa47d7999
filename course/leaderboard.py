"""The leaderboard: ``python -m course.leaderboard RESULTS_DIR --key-file KEY``.

Reads every ``*_results.json`` under ``RESULTS_DIR`` (the results files the grader
writes, see :mod:`course.results`), fully validated, and trusts none of them: a file
counts only if its signature is the teacher's key's (:mod:`course.signing`), it was
graded in the sandbox, and it was measured exactly as the assignment grades: the env id
and version, the installed package version, the assignment's standard ``env_kwargs``
for that evaluation, its number of episodes and the expected seed set. Anything else is
refused with a one-line reason naming the file, on the standard error and in the pages.

One board per setting: each assignment's evaluation (a4's three endings apart), ranked
by success rate, then fewer commands to the ball, then higher mean return, then name and
file (the order never depends on the order files are found in). A student with two
accepted files in one board keeps the newer. With ``--roster`` (one name per line, e.g.
the ``students.txt`` of ``course.grade --class``) every board lists the students that
have no file in it. A replay GIF beside a results file (``*_replay.gif``, whose SHA-256
the signed file records) is copied beside the pages and shown in its row.

Outputs: ``leaderboard.md`` and a static ``leaderboard.html`` (no JavaScript, no
network) in ``--output-dir``. The expected seed set of an assignment is
``--seeds-sha256``, else the hash of the grader's seeds (``--seeds-file``,
``AIBO_GRADER_SEEDS`` or the public seeds) for ``--episodes``, by default the
assignment's own number of episodes.
"""

from __future__ import annotations

import argparse
import hashlib
import html
import math
import os
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import envs
from aibo_common.files import write_bytes_atomic, write_text_atomic
from course.evaluation import grader_seeds, seeds_hash
from course.grading import ASSIGNMENTS, load_assignment
from course.results import env_version, load_results, package_version
from course.signing import load_key, verify

__all__ = ["Board", "Leaderboard", "build", "main", "to_html", "to_markdown"]

MAX_FILES = 100_000
"""Most results files one leaderboard reads."""


@dataclass(frozen=True)
class Board:
    """One setting's ranking.

    Attributes:
        assignment: The assignment.
        evaluation: The evaluation (``"policy"``, ``"absorbing"``, ...).
        env_kwargs: Its standard ``gym.make`` keyword arguments.
        rows: ``(file, record)`` accepted, best first.
        missing: Roster students with no accepted file in this board.
    """

    assignment: str
    evaluation: str
    env_kwargs: dict[str, Any]
    rows: tuple[tuple[str, dict[str, Any]], ...]
    missing: tuple[str, ...] = ()

    @property
    def title(self) -> str:
        """``"a4: absorbing"``."""
        return f"{self.assignment}: {self.evaluation}"


@dataclass(frozen=True)
class Leaderboard:
    """Every board and the refused files.

    Attributes:
        title: The page title.
        boards: One per setting that has an accepted file or a roster, in assignment order.
        refused: ``(file, reason)`` for every file left out, sorted by file.
        env_version: The env version every row was measured on.
        seeds_sha256: The expected seed set of each assignment.
        replays: ``file -> GIF path`` of rows with a verified replay.
    """

    title: str
    boards: tuple[Board, ...]
    refused: tuple[tuple[str, str], ...]
    env_version: int
    seeds_sha256: dict[str, str]
    replays: dict[str, Path] = field(default_factory=dict)

    @property
    def rows(self) -> tuple[dict[str, Any], ...]:
        """Every accepted record, board by board."""
        return tuple(record for board in self.boards for _, record in board.rows)


def _rank_key(item: tuple[str, dict[str, Any]]) -> tuple[float, float, float, str, str]:
    name, record = item
    commands = record["mean_commands"]
    return (
        -record["success_rate"],
        commands if commands is not None else math.inf,
        -record["mean_reward"],
        record["name"],
        name,
    )


def _refusal(
    record: dict[str, Any],
    *,
    key: bytes,
    seeds_sha256: dict[str, str],
    episodes: dict[str, int],
    version: str,
) -> str | None:
    """Why ``record`` does not count (``None`` when it does)."""
    if record["signature"] is None:
        return "unsigned: not written by the grader with the teacher's key"
    if not verify(record, key):
        return "bad signature: edited after grading, or signed with another key"
    if record["sandbox"] != "bubblewrap":
        return f"graded with --sandbox {record['sandbox']}, not in the sandbox"
    if record["env_id"] != envs.ENV_ID or record["env_version"] != env_version():
        return f"env {record['env_id']} v{record['env_version']}, not {envs.ENV_ID}"
    if record["package_version"] != version:
        return f"package version {record['package_version']}, not {version}"
    assignment = record["assignment"]
    if assignment not in ASSIGNMENTS or assignment not in seeds_sha256:
        return f"assignment {assignment!r}, not one of {sorted(seeds_sha256)}"
    standard = load_assignment(assignment).standard_env_kwargs
    if record["evaluation"] not in standard:
        return f"evaluation {record['evaluation']!r} is not one {assignment} ranks"
    if record["env_kwargs"] != standard[record["evaluation"]]:
        return (
            f"env_kwargs {record['env_kwargs']}, not {assignment}'s "
            f"{standard[record['evaluation']]} for {record['evaluation']!r}"
        )
    if record["n_evaluation_episodes"] != episodes[assignment]:
        return f"{record['n_evaluation_episodes']} episodes, not {episodes[assignment]}"
    if record["seeds_sha256"] != seeds_sha256[assignment]:
        return f"other seeds (sha256 {record['seeds_sha256'][:12]}...)"
    return None


def _replay(path: Path, record: dict[str, Any]) -> Path | None:
    expected = record["replay_sha256"]
    gif = path.with_name(path.name.removesuffix("_results.json") + "_replay.gif")
    if expected is None or not gif.is_file() or gif.is_symlink() or gif.stat().st_size > 2**24:
        return None
    return gif if hashlib.sha256(gif.read_bytes()).hexdigest() == expected else None


def build(
    folder: str | os.PathLike[str],
    *,
    key: bytes,
    seeds_sha256: dict[str, str],
    episodes: dict[str, int],
    roster: Sequence[str] = (),
    package: str | None = None,
    title: str = "AiboApproachBall-v0 leaderboard",
) -> Leaderboard:
    """Rank the results files under ``folder``.

    Args:
        folder: Searched recursively for ``*_results.json``.
        key: The teacher's key (the files' signatures must be its).
        seeds_sha256: Each ranked assignment's expected seed set; other assignments'
            files are refused.
        episodes: Each ranked assignment's expected number of episodes.
        roster: Students every board should have (the ones without a file are listed).
        package: The expected package version (default: the installed one).
        title: The page title.

    Returns:
        The leaderboard.

    Raises:
        ValueError: If ``folder`` is not a folder or holds more than :data:`MAX_FILES`.
    """
    root = Path(folder)
    if not root.is_dir():
        raise ValueError(f"results folder {str(root)!r} does not exist or is not a folder")
    paths = sorted(root.rglob("*_results.json"))
    if len(paths) > MAX_FILES:
        raise ValueError(f"{root} holds {len(paths)} results files, more than {MAX_FILES}")
    version = package or package_version()
    accepted: dict[tuple[str, str], dict[str, tuple[str, dict[str, Any], Path]]] = {}
    refused: list[tuple[str, str]] = []
    for path in paths:
        name = str(path.relative_to(root))
        try:
            record = load_results(path)
        except ValueError as error:
            refused.append((name, str(error).removeprefix(f"{path}: ")))
            continue
        reason = _refusal(
            record, key=key, seeds_sha256=seeds_sha256, episodes=episodes, version=version
        )
        if reason is not None:
            refused.append((name, reason))
            continue
        board = accepted.setdefault((record["assignment"], record["evaluation"]), {})
        previous = board.get(record["name"])
        if previous is not None:
            older, newer = sorted(
                [previous, (name, record, path)], key=lambda e: (e[1]["eval_datetime"], e[0])
            )
            refused.append((older[0], f"superseded by {newer[0]} (same student, newer)"))
            board[record["name"]] = newer
        else:
            board[record["name"]] = (name, record, path)
    boards, replays = [], {}
    for assignment in sorted(seeds_sha256):
        standard = load_assignment(assignment).standard_env_kwargs
        for evaluation, env_kwargs in standard.items():
            entries = accepted.get((assignment, evaluation), {})
            if not entries and not roster:
                continue
            rows = tuple(sorted(((n, r) for n, r, _ in entries.values()), key=_rank_key))
            for n, r, p in entries.values():
                gif = _replay(p, r)
                if gif is not None:
                    replays[n] = gif
            missing = tuple(s for s in roster if s not in entries)
            boards.append(Board(assignment, evaluation, dict(env_kwargs), rows, missing))
    return Leaderboard(
        title, tuple(boards), tuple(sorted(refused)), env_version(), dict(seeds_sha256), replays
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


def _caption(board: Leaderboard, item: Board) -> str:
    kwargs = ", ".join(f"{k}={v!r}" for k, v in item.env_kwargs.items()) or "standard protocol"
    return (
        f"AiboApproachBall-v{board.env_version} ({kwargs}), seeds sha256 "
        f"{board.seeds_sha256[item.assignment][:12]}...; ranked by success, then commands "
        "to the ball, then return."
    )


def _replay_name(name: str) -> str:
    return "replays/" + name.replace(os.sep, "__").removesuffix("_results.json") + ".gif"


def to_markdown(board: Leaderboard) -> str:
    """The leaderboard as a Markdown page."""
    lines = [f"# {board.title}", ""]
    for item in board.boards:
        lines += [f"## {item.title}", "", _caption(board, item), ""]
        lines.append("| " + " | ".join((*_COLUMNS, "replay")) + " |")
        lines.append("|" + "---|" * (len(_COLUMNS) + 1))
        for rank, (name, record) in enumerate(item.rows, 1):
            replay = f"![replay]({_replay_name(name)})" if name in board.replays else ""
            cells = (c.replace("|", "\\|") for c in (*_cells(rank, record), replay))
            lines.append("| " + " | ".join(cells) + " |")
        if item.missing:
            lines += ["", "Missing (no results file): " + ", ".join(item.missing)]
        lines.append("")
    if board.refused:
        lines += ["Refused:", ""]
        lines += [f"- `{name}`: {reason}" for name, reason in board.refused]
    return "\n".join(lines).rstrip() + "\n"


_STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 64em; color: #222; }
table { border-collapse: collapse; width: 100%; margin-bottom: 1em; }
th, td { border-bottom: 1px solid #ccc; padding: 0.4em 0.8em; text-align: right; }
td:nth-child(2), th:nth-child(2) { text-align: left; }
tbody tr:first-child { font-weight: bold; }
caption { caption-side: bottom; padding-top: 0.6em; color: #555; }
img.replay { height: 4em; }
"""


def to_html(board: Leaderboard) -> str:
    """The leaderboard as a static, self-contained HTML page (replays as local images)."""
    escape = html.escape
    head = "".join(f"<th>{escape(c)}</th>" for c in (*_COLUMNS, "replay"))
    sections = []
    for item in board.boards:
        rows = []
        for rank, (name, record) in enumerate(item.rows, 1):
            replay = (
                f'<img class="replay" alt="replay" src="{escape(_replay_name(name))}">'
                if name in board.replays
                else ""
            )
            cells = "".join(f"<td>{escape(c)}</td>" for c in _cells(rank, record))
            rows.append(f'<tr class="entry" data-rank="{rank}">{cells}<td>{replay}</td></tr>')
        missing = (
            f'<p class="missing">Missing (no results file): {escape(", ".join(item.missing))}</p>'
            if item.missing
            else ""
        )
        sections.append(
            f'<h2>{escape(item.title)}</h2>\n<table class="board" '
            f'data-board="{escape(item.title)}">\n<caption>{escape(_caption(board, item))}'
            f"</caption>\n<thead><tr>{head}</tr></thead>\n<tbody>\n" + "\n".join(rows)
            + f"\n</tbody>\n</table>\n{missing}"
        )  # fmt: skip
    refused = "".join(
        f"<li><code>{escape(name)}</code>: {escape(reason)}</li>" for name, reason in board.refused
    )
    refused_block = f'<h2>Refused</h2>\n<ul id="refused">{refused}</ul>' if refused else ""
    body = "\n".join(sections)
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{escape(board.title)}</title>
<style>{_STYLE}</style>
</head>
<body>
<h1>{escape(board.title)}</h1>
{body}
{refused_block}
</body>
</html>
"""


def _roster(path: Path) -> list[str]:
    if not path.is_file() or path.stat().st_size > 2**22:
        raise ValueError(f"roster {str(path)!r} is not a file of names (one per line)")
    names = [line.split("#", 1)[0].strip() for line in path.read_text().splitlines()]
    return sorted({n for n in names if n})


def main(argv: Sequence[str] | None = None) -> int:
    """The command line; returns the exit code."""
    parser = argparse.ArgumentParser(
        prog="python -m course.leaderboard", description="Rank a folder of signed results files."
    )
    parser.add_argument("results_dir", type=Path, help="folder of *_results.json files")
    parser.add_argument(
        "--key-file", type=Path, help="the teacher's key (else $AIBO_GRADER_KEY_FILE)"
    )
    parser.add_argument("--output-dir", type=Path, default=Path("leaderboard"))
    parser.add_argument("--assignment", choices=ASSIGNMENTS, action="append",
                        help="rank only this assignment (repeatable; default: all)")  # fmt: skip
    parser.add_argument("--roster", type=Path, help="students, one per line: list the missing")
    parser.add_argument("--title", default="AiboApproachBall-v0 leaderboard")
    parser.add_argument("--seeds-sha256", help="the expected seed set's hash")
    parser.add_argument(
        "--seeds-file", type=Path, help="the grader's seeds (else $AIBO_GRADER_SEEDS)"
    )
    parser.add_argument("--episodes", type=int, help="episodes graded (default: the assignment's)")
    parser.add_argument("--package-version", help="expected package version (default: installed)")
    args = parser.parse_args(argv)
    if args.episodes is not None and args.episodes < 1:
        parser.error(f"--episodes must be >= 1, got {args.episodes}")
    assignments = sorted(set(args.assignment or ASSIGNMENTS))
    try:
        key = load_key(args.key_file, guard=False)
        if key is None:
            parser.error(
                "the leaderboard needs the teacher's key: --key-file (or $AIBO_GRADER_KEY_FILE)"
            )
        episodes = {a: args.episodes or load_assignment(a).default_episodes for a in assignments}
        expected: dict[str, str] = {
            a: args.seeds_sha256 or seeds_hash(grader_seeds(episodes[a], args.seeds_file))
            for a in assignments
        }
        board = build(
            args.results_dir, key=key, seeds_sha256=expected, episodes=episodes,
            roster=_roster(args.roster) if args.roster else (),
            package=args.package_version, title=args.title,
        )  # fmt: skip
    except (ValueError, FileNotFoundError, OSError) as error:
        parser.error(str(error))
    for name, reason in board.refused:
        print(f"refused {name}: {reason}", file=sys.stderr)
    for name, gif in board.replays.items():
        write_bytes_atomic(args.output_dir / _replay_name(name), gif.read_bytes())
    markdown = write_text_atomic(args.output_dir / "leaderboard.md", to_markdown(board))
    page = write_text_atomic(args.output_dir / "leaderboard.html", to_html(board))
    print(
        f"{len(board.rows)} ranked on {len(board.boards)} boards, {len(board.refused)} refused: "
        f"wrote {markdown} and {page}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
