"""Old import paths kept working for one release after a module moved."""

from __future__ import annotations

import warnings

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
