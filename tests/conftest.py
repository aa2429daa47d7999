"""Shared test set-up: headless rendering, and the ``render`` marker's skip rule.

Tests marked ``render`` need an OpenGL context (MuJoCo's EGL backend by default, no
display needed). Where none can be made they are skipped with the reason, unless
``AIBO_REQUIRE_RENDER=1`` is set (CI sets it, so a missing backend fails CI instead of
passing silently).
"""

from __future__ import annotations

import functools
import os
import re
import subprocess
import sys

import pytest

# Rendering tests use MuJoCo's EGL backend (software, no display); must precede mujoco.
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("MPLBACKEND", "Agg")

_EXCEPTION_LINE = re.compile(r"^[\w.]*(Error|Exception)\b:")
_GL_PROBE = "import mujoco; c = mujoco.GLContext(16, 16); c.make_current(); c.free()"


@functools.cache
def _opengl_unavailable() -> str | None:
    """Why no OpenGL context can be made here (None if one can).

    Probed in a subprocess: a failing GL backend can end the process, not just raise.
    """
    probe = subprocess.run(
        [sys.executable, "-c", _GL_PROBE], capture_output=True, text=True, timeout=120
    )
    if probe.returncode == 0:
        return None
    lines = (probe.stderr or probe.stdout).strip().splitlines() or ["no output"]
    # The first error line names the cause; later ones come from clean-up after it.
    cause = next((line for line in lines if _EXCEPTION_LINE.match(line)), lines[-1])
    return f"no OpenGL context with MUJOCO_GL={os.environ.get('MUJOCO_GL')}: {cause.strip()}"


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Skip ``render`` tests, with the reason, where no OpenGL context can be made."""
    del config
    render_items = [item for item in items if item.get_closest_marker("render")]
    if not render_items:
        return
    reason = _opengl_unavailable()
    if reason is None:
        return
    if os.environ.get("AIBO_REQUIRE_RENDER") == "1":
        raise pytest.UsageError(f"AIBO_REQUIRE_RENDER=1 but {reason}")
    for item in render_items:
        item.add_marker(pytest.mark.skip(reason=reason))
