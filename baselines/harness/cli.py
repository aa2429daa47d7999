"""The command-line style of ``baselines.train`` and ``baselines.compare``: ``tyro``.

A command's options are the fields of its config dataclass, with the docstring under
each field as its help (CleanRL style); this module adds the one error convention.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping, Sequence
from typing import NoReturn, TypeVar

from aibo_common.deprecation import RenamedFlag, rewrite_renamed_flags

T = TypeVar("T")


def parse(
    config: type[T],
    argv: Sequence[str] | None,
    prog: str,
    description: str,
    renamed: Mapping[str, RenamedFlag] | None = None,
) -> T:
    """Parse ``argv`` (default ``sys.argv[1:]``) into an instance of dataclass ``config``.

    Args:
        config: The command's config dataclass (one option per field).
        argv: The arguments.
        prog: The command's name, for help and errors.
        description: The help's description.
        renamed: Deprecated flags and what replaces them
            (:func:`aibo_common.deprecation.rewrite_renamed_flags`); each warns once used.
    """
    import tyro

    args = list(sys.argv[1:] if argv is None else argv)
    if renamed:
        args = rewrite_renamed_flags(args, renamed, prog)
    return tyro.cli(config, args=args, prog=prog, description=description)


def fail(prog: str, message: str) -> NoReturn:
    """Print ``prog: error: message`` to stderr and exit with status 2 (as argparse does)."""
    print(f"{prog}: error: {message}", file=sys.stderr)
    raise SystemExit(2)
