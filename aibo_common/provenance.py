"""Where a result came from: the package and env versions, the commit, the libraries.

Every results file the project writes records :func:`provenance`, so a figure can be
traced to the code that made it (docs/versioning.md). Reading it costs a ``git`` call when
the code runs from a checkout, and nothing else.
"""

from __future__ import annotations

import platform
import subprocess
from functools import cache
from importlib import metadata
from pathlib import Path
from typing import Any

DISTRIBUTION = "aibo-approach-ball"
"""The distribution whose version results record."""
LIBRARIES = ("mujoco", "gymnasium", "numpy", "numba", "torch", "stable-baselines3", "sb3-contrib")
"""The libraries whose versions a result records (those installed)."""


def package_version() -> str:
    """The installed version of :data:`DISTRIBUTION` (``"0+unknown"`` from a bare checkout)."""
    try:
        return metadata.version(DISTRIBUTION)
    except metadata.PackageNotFoundError:
        return "0+unknown"


@cache
def git_commit() -> str | None:
    """The commit of the checkout this code runs from, ``+dirty`` if it has changes; else None.

    None for an installed wheel (no checkout), or where ``git`` is missing.
    """
    root = Path(__file__).resolve().parents[1]
    try:
        head = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "HEAD"],
            capture_output=True, text=True, timeout=10, check=True,
        ).stdout.strip()  # fmt: skip
        status = subprocess.run(
            ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True, text=True, timeout=30, check=True,
        ).stdout  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        return None
    if not head:
        return None
    return f"{head}+dirty" if status.strip() else head


def library_versions() -> dict[str, str]:
    """The installed versions of :data:`LIBRARIES` (missing ones left out)."""
    versions = {}
    for name in LIBRARIES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return versions


def provenance(env_ids: tuple[str, ...] = ()) -> dict[str, Any]:
    """What a results file records about the code and machine that made it.

    Args:
        env_ids: The env ids the results ran (their registered versions are recorded;
            an id is ``Name-vN``, so the version is its suffix).

    Returns:
        ``package_version``, ``commit`` (None outside a checkout), ``envs`` (id ->
        version), ``python``, ``platform`` and ``libraries`` (name -> version).
    """
    return {
        "package_version": package_version(),
        "commit": git_commit(),
        "envs": {env_id: int(env_id.rpartition("-v")[2]) for env_id in env_ids},
        "python": platform.python_version(),
        "platform": platform.platform(),
        "libraries": library_versions(),
    }
