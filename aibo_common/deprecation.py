"""Old import paths and command-line flags kept working for one release after they changed."""

from __future__ import annotations

import sys
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

REMOVED_IN = "0.3.0"
"""The release that drops the deprecated import paths of 0.2.0."""


def warn_moved(old: str, new: str) -> None:
    """Warn that module ``old`` is a deprecated alias of ``new`` (call it from ``old``'s body)."""
    warnings.warn(
        f"{old} moved to {new}; import it from there ({old} is removed in {REMOVED_IN})",
        DeprecationWarning,
        stacklevel=3,
    )


def warn_moved_name(module: str, name: str, new_module: str) -> object:
    """Warn that ``module.name`` moved to ``new_module``; return the object from there.

    For a module's ``__getattr__`` (PEP 562): a module that still exists keeps the names
    it gave away working for one release.
    """
    from importlib import import_module

    warnings.warn(
        f"{module}.{name} moved to {new_module}.{name}; import it from there (the old name "
        f"is removed in {REMOVED_IN})",
        DeprecationWarning,
        stacklevel=3,
    )
    return getattr(import_module(new_module), name)


@dataclass(frozen=True)
class RenamedFlag:
    """A command-line flag of an earlier release and what replaces it.

    Attributes:
        replacement: The arguments that replace it: the new flag's name for a flag that
            takes a value (the value follows), the whole replacement for a switch
            (``("--verbose", "0")`` for ``--quiet``).
        takes_value: Whether the old flag is followed by a value.
    """

    replacement: tuple[str, ...]
    takes_value: bool


def rewrite_renamed_flags(
    argv: Sequence[str], renamed: Mapping[str, RenamedFlag], prog: str
) -> list[str]:
    """Command-line arguments with each deprecated flag replaced by its new spelling.

    A renamed flag keeps working for one minor release and prints a warning to stderr
    that names the new spelling. ``--old VALUE`` and ``--old=VALUE`` are both rewritten,
    and a value ``none`` becomes ``None`` (the new flags' spelling of no value).

    Args:
        argv: The arguments.
        renamed: Old flag -> what replaces it.
        prog: The command's name, for the warning.

    Returns:
        The rewritten arguments.
    """
    out: list[str] = []
    value_follows = False  # the previous argument was a renamed flag that takes a value
    for arg in argv:
        if value_follows:
            out.append("None" if arg.lower() == "none" else arg)
            value_follows = False
            continue
        flag, equals, value = arg.partition("=")
        if flag not in renamed:
            out.append(arg)
            continue
        rename = renamed[flag]
        print(
            f"{prog}: warning: {flag} is deprecated, use {' '.join(rename.replacement)} "
            f"instead ({flag} is removed in {REMOVED_IN})",
            file=sys.stderr,
        )
        out.extend(rename.replacement)
        if equals:
            out.append("None" if value.lower() == "none" else value)
        value_follows = rename.takes_value and not equals
    return out
