"""The command-line style of ``baselines.train`` and ``baselines.compare``: ``tyro``.

A command's options are the fields of its config dataclass, with the docstring under
each field as its help (CleanRL style); this module adds the one error convention.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from typing import NoReturn, TypeVar

T = TypeVar("T")


def parse(config: type[T], argv: Sequence[str] | None, prog: str, description: str) -> T:
    """Parse ``argv`` (default ``sys.argv[1:]``) into an instance of dataclass ``config``."""
    import tyro

    return tyro.cli(config, args=argv, prog=prog, description=description)


def fail(prog: str, message: str) -> NoReturn:
    """Print ``prog: error: message`` to stderr and exit with status 2 (as argparse does)."""
    print(f"{prog}: error: {message}", file=sys.stderr)
    raise SystemExit(2)
