"""The teacher bundle: ``python -m teacher.bundle --output teacher_kit.zip``.

Packs ``teacher/README.md`` and ``teacher/solutions/`` (every assignment's reference
solution, with a4's three models and its written answer) into one zip, for a teacher
who works from the installed package rather than a checkout: students install the
package, which has no solution; the teacher unpacks this beside it and grades the
solutions as any submission (``python -m course.grade a1 teacher/solutions/a1``).
"""

from __future__ import annotations

import argparse
import io
import os
import sys
import zipfile
from collections.abc import Sequence
from pathlib import Path

from aibo_common.files import write_bytes_atomic

__all__ = ["bundle", "main"]

TEACHER = Path(__file__).resolve().parent
"""The ``teacher/`` folder of the checkout."""


def bundle_files(root: Path = TEACHER) -> list[Path]:
    """The files the bundle carries, sorted (no caches)."""
    files = [root / "README.md"]
    files += (
        p for p in (root / "solutions").rglob("*") if p.is_file() and "__pycache__" not in p.parts
    )
    return sorted(files)


def bundle(output: str | os.PathLike[str], root: Path = TEACHER) -> Path:
    """Write the teacher bundle (deterministic: sorted entries, fixed times).

    Args:
        output: The zip to write (atomically).
        root: The ``teacher/`` folder.

    Returns:
        The zip's path.
    """
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for path in bundle_files(root):
            info = zipfile.ZipInfo(
                str(Path("teacher") / path.relative_to(root)), date_time=(2026, 1, 1, 0, 0, 0)
            )
            info.external_attr = 0o100644 << 16
            archive.writestr(info, path.read_bytes())
    return write_bytes_atomic(output, buffer.getvalue())


def main(argv: Sequence[str] | None = None) -> int:
    """The command line; returns the exit code."""
    parser = argparse.ArgumentParser(
        prog="python -m teacher.bundle", description=__doc__.split("\n")[0]
    )
    parser.add_argument("--output", type=Path, default=Path("teacher_kit.zip"))
    args = parser.parse_args(argv)
    path = bundle(args.output)
    print(f"wrote {path} ({len(bundle_files())} files)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
