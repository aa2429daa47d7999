"""A ready Gradescope autograder: ``python -m course.gradescope ASSIGNMENT --output ZIP``.

Writes the zip Gradescope's "Zip file upload" takes, for one assignment:

- ``setup.sh``: installs bubblewrap (the grader's sandbox) and Python from the image's
  Ubuntu packages, a virtual environment in ``/autograder/venv`` and the package named
  in ``package.txt`` (``--package``: a version, a git URL, or a wheel put in the zip);
- ``run_autograder``: grades ``/autograder/submission`` with the bundled private seeds
  (and key) into ``/autograder/results/results.json``; when the grader cannot start its
  sandbox it writes a zero-score ``results.json`` whose student-visible text says only
  that, the reason going to the hidden output;
- ``seeds.txt`` (``--seeds-file``, else freshly drawn private seeds) and ``key.hex``
  (``--key-file``, optional), read by the grader only: the sandbox never binds
  ``/autograder/source``.

``results.json`` keeps the autograder's standard output hidden from students
(``stdout_visibility``); each test shows its verdict and what the submission printed.
"""

from __future__ import annotations

import argparse
import io
import os
import shlex
import sys
import zipfile
from collections.abc import Sequence
from pathlib import Path

from aibo_common.files import write_bytes_atomic
from course.evaluation import parse_seeds, private_seeds, seeds_problems
from course.grading import ASSIGNMENTS, load_assignment
from course.results import PACKAGE, package_version

__all__ = ["bundle", "main"]

SETUP = """#!/usr/bin/env bash
# Gradescope runs this once, as root, when it builds the autograder's image.
set -euo pipefail
apt-get update -qq
DEBIAN_FRONTEND=noninteractive apt-get install -y -qq bubblewrap python3 python3-venv >/dev/null
python3 -m venv /autograder/venv
cd /autograder/source
/autograder/venv/bin/pip install --quiet "$(cat package.txt)"
"""

RUN = """#!/usr/bin/env bash
# Gradescope runs this for every submission; the files are in /autograder/submission.
set -uo pipefail
cd /autograder/source
RESULTS=/autograder/results/results.json
MUJOCO_GL=egl /autograder/venv/bin/python -m course.grade {assignment} /autograder/submission \\
    --seeds-file /autograder/source/seeds.txt {key} {episodes} \\
    --gradescope "$RESULTS" --output-dir /tmp/grading --name student 2>/tmp/grader.err
status=$?
cat /tmp/grader.err
if [ "$status" -eq 2 ]; then
    /autograder/venv/bin/python - "$RESULTS" <<'PY'
import json, sys
json.dump({{"score": 0, "stdout_visibility": "hidden",
           "output": "The autograder could not start its sandbox; your teacher can see why."}},
          open(sys.argv[1], "w"))
PY
fi
exit 0
"""


def bundle(
    assignment: str,
    output: str | os.PathLike[str],
    *,
    seeds: Sequence[int],
    key: bytes | None = None,
    package: str | None = None,
    episodes: int | None = None,
) -> Path:
    """Write the Gradescope autograder zip for ``assignment``.

    Args:
        assignment: ``"a1"`` .. ``"a4"``.
        output: The zip to write (atomically).
        seeds: The private grading seeds (checked with :func:`seeds_problems`).
        key: The teacher's key, to sign results files on Gradescope.
        package: What ``setup.sh`` installs: a pip requirement, or a local wheel file
            (put in the zip). Default: this version of the package.
        episodes: Evaluation episodes (default: the assignment's).

    Returns:
        The zip's path.

    Raises:
        ValueError: On an unknown assignment, bad seeds, too few of them, or a missing wheel.
    """
    load_assignment(assignment)
    problems = seeds_problems(seeds)
    if problems:
        raise ValueError("the seeds make a poor private set: " + "; ".join(problems))
    needed = episodes or load_assignment(assignment).default_episodes
    if len(seeds) < needed:
        raise ValueError(f"{needed} episodes need {needed} seeds, got {len(seeds)}")
    files: dict[str, bytes] = {"seeds.txt": "".join(f"{s}\n" for s in seeds).encode()}
    requirement = package or f"{PACKAGE}=={package_version()}"
    if requirement.endswith(".whl"):
        wheel = Path(requirement)
        if not wheel.is_file():
            raise ValueError(f"wheel {requirement!r} does not exist")
        files[wheel.name] = wheel.read_bytes()
        requirement = f"./{wheel.name}"
    files["package.txt"] = (requirement + "\n").encode()
    if key is not None:
        files["key.hex"] = (key.hex() + "\n").encode()
    run = RUN.format(
        assignment=assignment,
        key="--key-file /autograder/source/key.hex" if key is not None else "",
        episodes=f"--episodes {int(episodes)}" if episodes else "",
    )
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, text, mode in (("setup.sh", SETUP, 0o755), ("run_autograder", run, 0o755)):
            info = zipfile.ZipInfo(name, date_time=(2026, 1, 1, 0, 0, 0))
            info.external_attr = (0o100000 | mode) << 16
            archive.writestr(info, text)
        for name, data in sorted(files.items()):
            info = zipfile.ZipInfo(name, date_time=(2026, 1, 1, 0, 0, 0))
            info.external_attr = (0o100000 | 0o600) << 16
            archive.writestr(info, data)
    return write_bytes_atomic(output, buffer.getvalue())


def main(argv: Sequence[str] | None = None) -> int:
    """The command line; returns the exit code."""
    parser = argparse.ArgumentParser(
        prog="python -m course.gradescope", description="Build a Gradescope autograder zip."
    )
    parser.add_argument("assignment", choices=ASSIGNMENTS)
    parser.add_argument("--output", type=Path, required=True, help="the zip to write")
    parser.add_argument("--seeds-file", type=Path, help="private seeds (default: draw new ones)")
    parser.add_argument("--key-file", type=Path, help="the teacher's key (signs results files)")
    parser.add_argument(
        "--package", help="pip requirement or wheel to install (default: this version)"
    )
    parser.add_argument(
        "--episodes", type=int, help="evaluation episodes (default: the assignment's)"
    )
    args = parser.parse_args(argv)
    from course.signing import load_key

    try:
        if args.seeds_file is not None:
            seeds = parse_seeds(args.seeds_file.read_text(), str(args.seeds_file))
        else:
            seeds = private_seeds(
                2 * (args.episodes or load_assignment(args.assignment).default_episodes)
            )
        key = load_key(args.key_file, guard=False) if args.key_file else None
        path = bundle(
            args.assignment, args.output, seeds=seeds, key=key, package=args.package,
            episodes=args.episodes,
        )  # fmt: skip
    except (ValueError, OSError) as error:
        parser.error(str(error))
    print(
        f"wrote {path}: upload it as the autograder of {args.assignment} ({shlex.quote(str(path))})"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
