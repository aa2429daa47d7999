"""The teacher's seeds helper: ``python -m course.seeds new|check``.

``python -m course.seeds new --count 50 --output seeds.txt`` draws private grading seeds
(:func:`course.evaluation.private_seeds`: distinct, none a training seed of any
assignment nor a public seed) and writes them, one per line, with mode 0600; it never
overwrites a file. ``python -m course.seeds check seeds.txt`` says what is wrong with a
seed file (training seeds, public seeds, repeats, malformed lines): exit 0 when it is a
good private set, 1 when not. Keep the file outside the folders the sandbox binds (the
grader refuses it there) and give it to the grader with ``--seeds-file``.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path

from course.evaluation import parse_seeds, private_seeds, seeds_hash, seeds_problems

__all__ = ["main", "write_seeds"]


def write_seeds(seeds: Sequence[int], path: str | os.PathLike[str]) -> Path:
    """Write ``seeds`` one per line to a new file (mode 0600).

    Raises:
        FileExistsError: If ``path`` exists.
    """
    destination = Path(path)
    destination.parent.mkdir(parents=True, exist_ok=True)
    descriptor = os.open(destination, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(descriptor, "w") as handle:
        handle.write("# private grading seeds (python -m course.seeds new)\n")
        handle.write("".join(f"{seed}\n" for seed in seeds))
    return destination


def main(argv: Sequence[str] | None = None) -> int:
    """The command line; returns the exit code."""
    parser = argparse.ArgumentParser(
        prog="python -m course.seeds", description="Private grading seeds for the course."
    )
    sub = parser.add_subparsers(dest="command", required=True)
    new = sub.add_parser("new", help="draw private seeds into a new file")
    new.add_argument("--count", type=int, default=100, help="how many (default 100)")
    new.add_argument(
        "--output", type=Path, required=True, help="the file to write (never overwritten)"
    )
    check = sub.add_parser("check", help="check a seed file")
    check.add_argument("path", type=Path)
    args = parser.parse_args(argv)
    if args.command == "new":
        if args.count < 1:
            parser.error(f"--count must be >= 1, got {args.count}")
        try:
            path = write_seeds(private_seeds(args.count), args.output)
        except FileExistsError:
            parser.error(f"{args.output} exists; seeds are never overwritten")
        print(f"wrote {args.count} private seeds to {path}")
        return 0
    try:
        seeds = parse_seeds(args.path.read_text(), str(args.path))
    except (OSError, UnicodeDecodeError, ValueError) as error:
        print(f"{args.path}: {error}", file=sys.stderr)
        return 1
    problems = seeds_problems(seeds)
    for problem in problems:
        print(f"{args.path}: {problem}", file=sys.stderr)
    if not problems:
        print(f"{args.path}: {len(seeds)} private seeds, sha256 {seeds_hash(seeds)[:12]}...")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
