"""MJCF model files of the AIBO-sized quadruped and its field, shipped with the package.

Paths are resolved through this package, so they work from an editable checkout and from
an installed wheel alike, whatever the working directory.
"""

from __future__ import annotations

import functools
import hashlib
import xml.etree.ElementTree as ET
from importlib import resources
from pathlib import Path

__all__ = ["SCENE_XML", "ROBOT_XML", "asset_path", "model_digest"]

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


@functools.cache
def model_digest(name: str = SCENE_XML) -> str:
    """SHA-256 of a shipped model and the files it includes, as canonical XML.

    Each file (the model, then its ``<include file=...>`` files, depth first) is hashed
    as its name and its C14N 2.0 form without comments or surrounding whitespace, so a
    comment or a reformatting is not a new model, a changed attribute is. The kinematic
    twin's calibration records it (the model the twin was fitted to).

    Args:
        name: A shipped model file, e.g. ``"scene.xml"``.

    Raises:
        FileNotFoundError: If it or a file it includes is not shipped.
    """
    digest = hashlib.sha256()
    seen: list[str] = []

    def add(file_name: str) -> None:
        if file_name in seen:
            return
        seen.append(file_name)
        path = asset_path(file_name)
        canonical = ET.canonicalize(from_file=str(path), with_comments=False, strip_text=True)
        digest.update(f"{file_name}\0{canonical}\0".encode())
        for include in ET.parse(path).getroot().iter("include"):
            add(include.attrib["file"])

    add(name)
    return digest.hexdigest()
