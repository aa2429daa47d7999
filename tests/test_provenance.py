"""What every results file records about the code that made it (aibo_common.provenance)."""

from __future__ import annotations

import re
import subprocess
from importlib import metadata
from pathlib import Path

import pytest

from aibo_common import provenance as P


def test_provenance_names_the_checkout_the_versions_and_the_envs() -> None:
    record = P.provenance(("AiboApproachBall-v0", "AiboApproachBallKinematic-v1"))
    head = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                          check=True, cwd=P.__file__.rsplit("/aibo_common/", 1)[0]).stdout.strip()  # fmt: skip
    assert re.fullmatch(r"[0-9a-f]{40}(\+dirty)?", record["commit"])
    assert record["commit"].split("+")[0] == head
    assert record["package_version"] == metadata.version("aibo-approach-ball")
    assert record["envs"] == {"AiboApproachBall-v0": 0, "AiboApproachBallKinematic-v1": 1}
    assert record["libraries"]["mujoco"] == metadata.version("mujoco")
    assert set(record) == {"package_version", "commit", "envs", "python", "platform", "libraries"}


def test_outside_a_checkout_the_commit_is_none(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    # An installed wheel has no .git above it: git fails, and the commit is None.
    fake = tmp_path / "site" / "aibo_common" / "provenance.py"
    fake.parent.mkdir(parents=True)
    fake.write_text("")
    monkeypatch.setattr(P, "__file__", str(fake))
    P.git_commit.cache_clear()
    try:
        assert P.git_commit() is None
    finally:
        P.git_commit.cache_clear()
