"""The autograder: ``python -m course.grade ASSIGNMENT SUBMISSION``.

Runs the assignment's checks on a submission folder (see :mod:`course.grading`), prints
the human summary and writes ``gradescope.json`` and the results files into
``--output-dir`` (default ``grading/``). Exit code 0 when every check passed, 1
otherwise, 2 on bad arguments. Evaluation seeds: ``--seeds-file``, else
``AIBO_GRADER_SEEDS``, else the public seeds.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from aibo_common.files import write_text_atomic
from course.grading import ASSIGNMENTS, grade

__all__ = ["main"]


def _option(text: str) -> tuple[str, Any]:
    key, sep, value = text.partition("=")
    if not sep or not key.isidentifier():
        raise argparse.ArgumentTypeError(f"--option takes KEY=VALUE, got {text!r}")
    with contextlib.suppress(json.JSONDecodeError):
        return key, json.loads(value)
    return key, value


def main(argv: Sequence[str] | None = None) -> int:
    """The command line; returns the exit code."""
    parser = argparse.ArgumentParser(
        prog="python -m course.grade", description="Grade a course assignment submission."
    )
    parser.add_argument("assignment", choices=ASSIGNMENTS, help="which assignment")
    parser.add_argument("submission", type=Path, help="the submission folder")
    parser.add_argument("--episodes", type=int, help="evaluation episodes (default per assignment)")
    parser.add_argument("--seeds-file", type=Path, help="grader seeds (else $AIBO_GRADER_SEEDS)")
    parser.add_argument("--output-dir", type=Path, default=Path("grading"))
    parser.add_argument("--gradescope", type=Path, help="Gradescope results.json path")
    parser.add_argument("--name", help="name in the results files (default: the folder's)")
    parser.add_argument(
        "--option", type=_option, action="append", default=[], metavar="KEY=VALUE",
        help="assignment setting, e.g. timesteps=512 for a4",
    )  # fmt: skip
    args = parser.parse_args(argv)
    if args.episodes is not None and args.episodes < 1:
        parser.error(f"--episodes must be >= 1, got {args.episodes}")
    options = dict(args.option)
    if args.name:
        options["name"] = args.name
    try:
        report = grade(
            args.assignment, args.submission, episodes=args.episodes,
            seeds_file=args.seeds_file, output_dir=args.output_dir, options=options,
        )  # fmt: skip
    except (ValueError, FileNotFoundError) as error:
        parser.error(str(error))
    print(report.summary())
    gradescope = args.gradescope or args.output_dir / "gradescope.json"
    write_text_atomic(gradescope, json.dumps(report.gradescope(), indent=2) + "\n")
    for path in (gradescope, *report.results_files):
        print(f"wrote {path}")
    return 0 if report.passed else 1


if __name__ == "__main__":
    sys.exit(main())
