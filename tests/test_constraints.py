"""constraints.txt pins every dependency, within pyproject's ranges, and is what is installed.

The published figures record the library versions that made them (aibo_common.provenance);
``pip install -c constraints.txt`` reproduces those versions, and CI installs with it.
"""

from __future__ import annotations

from importlib import metadata
from pathlib import Path

import tomllib
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

from aibo_common.provenance import LIBRARIES

ROOT = Path(__file__).resolve().parents[1]
PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]


def pins() -> dict[str, Version]:
    """constraints.txt as {canonical name: version}."""
    pinned = {}
    for line in (ROOT / "constraints.txt").read_text(encoding="utf-8").splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        name, sep, version = line.partition("==")
        assert sep, f"constraints.txt: {line!r} is not an exact pin (name==version)"
        pinned[canonicalize_name(name)] = Version(version)
    return pinned


def requirements(extra: str | None) -> list[Requirement]:
    """The core requirements, or an extra's, with the project's own extras expanded."""
    entries = PROJECT["dependencies"] if extra is None else PROJECT["optional-dependencies"][extra]
    out = []
    for entry in entries:
        requirement = Requirement(entry)
        if canonicalize_name(requirement.name) == canonicalize_name(PROJECT["name"]):
            for sub in sorted(requirement.extras):
                out += requirements(sub)
        else:
            out.append(requirement)
    return out


def test_every_core_and_dev_requirement_is_pinned_within_its_range() -> None:
    pinned = pins()
    for requirement in requirements(None) + requirements("dev"):
        name = canonicalize_name(requirement.name)
        assert name in pinned, f"{requirement.name} is a requirement but not in constraints.txt"
        assert requirement.specifier.contains(pinned[name], prereleases=True), (
            f"constraints.txt pins {requirement.name}=={pinned[name]}, outside pyproject's "
            f"{requirement.specifier}"
        )


def test_the_installed_libraries_are_the_pinned_ones() -> None:
    # What results record (provenance's libraries) is what constraints.txt reproduces.
    pinned = pins()
    for name in LIBRARIES:
        try:
            installed = Version(metadata.version(name))
        except metadata.PackageNotFoundError:
            continue
        assert installed == pinned[canonicalize_name(name)], (
            f"{name} {installed} is installed but constraints.txt pins {pinned[canonicalize_name(name)]}: "
            "install with pip install -c constraints.txt, or regenerate the file"
        )
