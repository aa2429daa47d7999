"""MJCF model files of the AIBO-sized quadruped and its field, shipped with the package.

Paths are resolved through this package, so they work from an editable checkout and from
an installed wheel alike, whatever the working directory.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

__all__ = ["SCENE_XML", "ROBOT_XML", "asset_path"]

SCENE_XML = "scene.xml"
"""The field, ball and obstacles, with the robot included: what the env loads."""

ROBOT_XML = "aibo.xml"
"""The robot alone."""


def asset_path(name: str = SCENE_XML) -> Path:
    """Return the absolute path of a model file shipped in this package.

    Args:
        name: File name inside the package, e.g. ``"scene.xml"``.

    Raises:
        FileNotFoundError: If no such file ships with the package.
    """
    path = Path(str(resources.files(__name__).joinpath(name)))
    if not path.is_file():
        shipped = sorted(p.name for p in path.parent.glob("*.xml"))
        raise FileNotFoundError(f"no model file {name!r} in {path.parent}; shipped: {shipped}")
    return path
