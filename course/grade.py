"""The autograder: ``python -m course.grade ASSIGNMENT SUBMISSION``.

Runs the assignment's checks on a submission folder (see :mod:`course.grading`; the
submission's code runs only in the sandbox, :mod:`course.sandbox`), prints the human
summary, then, with every submission process gone, writes ``gradescope.json`` and one
results file per evaluation (``{assignment}_{evaluation}_results.json``, signed with
``--key-file``) into ``--output-dir`` (default ``grading/``). ``-q N`` runs only check N
(its number or its name). Exit code 0 when every check passed, 1 otherwise, 2 on bad
arguments or when no sandbox can run (the message says how to fix it).

``--class``: ``SUBMISSION`` is a folder of submission folders, one per student (the
folder's name is the student's). Each is graded in turn; the output folder gets
``{student}_gradescope.json``, ``{student}_{assignment}_{evaluation}_results.json``,
with ``--replay`` a GIF of one episode beside each results file, ``class.csv`` (a row
per student) and ``students.txt`` (the roster, for ``course.leaderboard --roster``).

Evaluation seeds: ``--seeds-file``, else ``AIBO_GRADER_SEEDS``, else the public seeds.
The key: ``--key-file``, else ``AIBO_GRADER_KEY_FILE``; without one the results files
are unsigned (the leaderboard refuses them).
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import io
import json
import re
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from aibo_common.files import write_text_atomic
from course.evaluation import seeds_hash
from course.grading import ASSIGNMENTS, GradeReport, grade
from course.results import make_results, write_results
from course.sandbox import SANDBOXES, SandboxUnavailable
from course.signing import load_key

__all__ = ["STUDENT_NAME", "main", "write_outputs"]

STUDENT_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._@+-]{0,99}")
"""What a student's name (a submission folder's, in ``--class``) may be: it goes in file names."""
UNCONFINED_WARNING = (
    "WARNING: --sandbox none: the submission's code runs UNCONFINED, with your user's access "
    "to files and network, and may read the seeds and the key. Use it only for code you trust "
    "(your own reference solutions); results files record it and the leaderboard refuses them."
)


def _option(text: str) -> tuple[str, Any]:
    key, sep, value = text.partition("=")
    if not sep or not key.isidentifier():
        raise argparse.ArgumentTypeError(f"--option takes KEY=VALUE, got {text!r}")
    with contextlib.suppress(json.JSONDecodeError):
        return key, json.loads(value)
    return key, value


def write_outputs(
    report: GradeReport,
    output_dir: Path,
    *,
    name: str,
    prefix: str = "",
    gradescope: Path | None = None,
    key: bytes | None = None,
    replay: bool = False,
) -> list[Path]:
    """Write a graded submission's files: Gradescope's JSON, the results files, replays.

    Args:
        report: The grading's report.
        output_dir: Where the files go.
        name: The name the results files record.
        prefix: Put before every file name (``"alice_"`` in a class).
        gradescope: Gradescope's file (default ``output_dir / f"{prefix}gradescope.json"``).
        key: The teacher's key (sign the results files).
        replay: Render one episode of each evaluated policy into a GIF beside its file.

    Returns:
        The files written.
    """
    written = []
    assignment = report.assignment.id
    for evaluation in report.evaluations:
        stem = f"{prefix}{assignment}_{evaluation.name}"
        replay_sha256 = None
        if replay and evaluation.replay is not None:
            from course.replay import write_replay

            gif, replay_sha256 = write_replay(
                evaluation.replay, output_dir / f"{stem}_replay.gif", evaluation.env_kwargs
            )
            written.append(gif)
        record = make_results(
            evaluation.result,
            name=name,
            seeds_sha256=seeds_hash(report.seeds),
            assignment=assignment,
            evaluation=evaluation.name,
            env_kwargs=evaluation.env_kwargs,
            sandbox=report.sandbox,
            replay_sha256=replay_sha256,
            key=key,
        )
        written.append(write_results(record, output_dir / f"{stem}_results.json"))
    target = gradescope or output_dir / f"{prefix}gradescope.json"
    written.insert(0, write_text_atomic(target, json.dumps(report.gradescope(), indent=2) + "\n"))
    return written


def _class_table(rows: list[tuple[str, GradeReport]]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    checks = [o.name for o in rows[0][1].outcomes] if rows else []
    writer.writerow(["student", "score", "max_score", "passed", *checks])
    for student, report in rows:
        scores = [f"{o.score:g}" for o in report.outcomes]
        writer.writerow(
            [student, f"{report.score:g}", f"{report.max_score:g}", report.passed, *scores]
        )
    return buffer.getvalue()


def main(argv: Sequence[str] | None = None) -> int:
    """The command line; returns the exit code."""
    parser = argparse.ArgumentParser(
        prog="python -m course.grade", description="Grade a course assignment submission."
    )
    parser.add_argument("assignment", choices=ASSIGNMENTS, help="which assignment")
    parser.add_argument("submission", type=Path, help="the submission folder (--class: of them)")
    parser.add_argument("--class", dest="whole_class", action="store_true",
                        help="SUBMISSION holds one submission folder per student")  # fmt: skip
    parser.add_argument("-q", "--question", help="run only this check (number or name)")
    parser.add_argument("--episodes", type=int, help="evaluation episodes (default per assignment)")
    parser.add_argument("--seeds-file", type=Path, help="grader seeds (else $AIBO_GRADER_SEEDS)")
    parser.add_argument("--key-file", type=Path, help="the teacher's key: sign the results files")
    parser.add_argument("--output-dir", type=Path, default=Path("grading"))
    parser.add_argument("--gradescope", type=Path, help="Gradescope results.json path")
    parser.add_argument("--name", help="name in the results files (default: the folder's)")
    parser.add_argument("--replay", action="store_true", help="a GIF of one episode per evaluation")
    parser.add_argument("--sandbox", choices=SANDBOXES, default="bubblewrap",
                        help="where the submission runs (none: unconfined, trusted code only)")  # fmt: skip
    parser.add_argument(
        "--option", type=_option, action="append", default=[], metavar="KEY=VALUE",
        help="assignment setting, e.g. timesteps=512 for a4",
    )  # fmt: skip
    args = parser.parse_args(argv)
    if args.episodes is not None and args.episodes < 1:
        parser.error(f"--episodes must be >= 1, got {args.episodes}")
    if args.whole_class and (args.name or args.gradescope):
        parser.error("--class names every student by their folder: no --name or --gradescope")
    try:
        key = load_key(args.key_file)
    except (ValueError, FileNotFoundError) as error:
        parser.error(str(error))
    if args.sandbox == "none":
        print(UNCONFINED_WARNING, file=sys.stderr)
    if args.whole_class:
        if not args.submission.is_dir():
            parser.error(f"class folder {str(args.submission)!r} does not exist")
        folders = sorted(p for p in args.submission.iterdir() if p.is_dir())
        bad = [p.name for p in folders if not STUDENT_NAME.fullmatch(p.name)]
        if bad:
            parser.error(f"submission folder names must match {STUDENT_NAME.pattern}: {bad[:5]}")
        if not folders:
            parser.error(f"{args.submission} holds no submission folder")
        students = [(p.name, p) for p in folders]
    else:
        students = [(args.name or args.submission.resolve().name, args.submission)]
    rows = []
    for student, folder in students:
        try:
            report = grade(
                args.assignment, folder, episodes=args.episodes, seeds_file=args.seeds_file,
                options=dict(args.option), sandbox=args.sandbox, question=args.question,
            )  # fmt: skip
        except SandboxUnavailable as error:
            print(f"python -m course.grade: error: {error}", file=sys.stderr)
            return 2
        except (ValueError, FileNotFoundError) as error:
            parser.error(str(error))
        if args.whole_class:
            print(f"== {student}")
        print(report.summary())
        written = write_outputs(
            report, args.output_dir, name=student,
            prefix=f"{student}_" if args.whole_class else "", gradescope=args.gradescope,
            key=key, replay=args.replay,
        )  # fmt: skip
        for path in written:
            print(f"wrote {path}")
        rows.append((student, report))
    if args.whole_class:
        table = write_text_atomic(args.output_dir / "class.csv", _class_table(rows))
        roster = write_text_atomic(
            args.output_dir / "students.txt", "".join(f"{s}\n" for s, _ in rows)
        )
        print(f"wrote {table} and {roster}")
    return 0 if all(report.passed for _, report in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
