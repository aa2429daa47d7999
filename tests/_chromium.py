"""Headless Debian chromium for the page checks (test helper, not a test module)."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--enable-logging=stderr",
    "--log-level=0",
)
_CONSOLE = re.compile(r":(?:INFO|WARNING|ERROR):CONSOLE[^\]]*\] (.*)")


def chromium() -> str:
    """The chromium binary, or skip the test saying how to get it."""
    binary = shutil.which("chromium") or shutil.which("chromium-browser")
    if binary is None:
        pytest.skip("chromium is not installed (apt-get install -y chromium; .ci/run does it)")
    return binary


def dump_dom(page: Path, *extra: str) -> tuple[str, list[str]]:
    """The DOM chromium builds from ``page`` and the console messages it logged."""
    done = subprocess.run(
        [chromium(), *FLAGS, *extra, "--dump-dom", page.resolve().as_uri()],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout, [m.group(1) for m in map(_CONSOLE.search, done.stderr.splitlines()) if m]
