"""Which rendering needs a display, and a headless OpenGL back-end when there is none.

MuJoCo picks its OpenGL back-end from the ``MUJOCO_GL`` environment variable when it is
first imported (GLFW, which needs a window system, by default). On a Linux machine with
no display (a server, CI, a container) that default fails at the first ``rgb_array``
frame with a low-level OpenGL error, and the ``human`` viewer kills the process.

So, before MuJoCo is imported (``envs/__init__.py`` calls :func:`choose_headless_gl`),
a user who has not chosen a back-end and has no display gets EGL, or OSMesa if EGL's
library is missing. A user's own ``MUJOCO_GL`` is never overridden. The env refuses
``render_mode="human"`` without a display with a Python exception (see
:func:`display_unavailable_reason`), before anything touches GLFW.

This module imports neither MuJoCo nor Gymnasium.
"""

from __future__ import annotations

import ctypes
import os
import sys
from collections.abc import Mapping, MutableMapping

__all__ = [
    "HEADLESS_BACKENDS",
    "OFFSCREEN_HINT",
    "choose_headless_gl",
    "display_unavailable_reason",
]

HEADLESS_BACKENDS: dict[str, tuple[str, ...]] = {
    "egl": ("libEGL.so.1", "libEGL.so"),
    "osmesa": ("libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so"),
}
"""MuJoCo's headless back-ends in order of preference, with the libraries each loads."""

OFFSCREEN_HINT = (
    "on a machine without a display set MUJOCO_GL=egl (or MUJOCO_GL=osmesa) in the "
    "environment before Python imports mujoco, e.g. `MUJOCO_GL=egl python ...`"
)
"""What to tell a user whose ``rgb_array`` rendering found no OpenGL context."""


def _is_linux(platform: str) -> bool:
    return platform.startswith("linux")


def display_unavailable_reason(
    environ: Mapping[str, str] | None = None, platform: str | None = None
) -> str | None:
    """Why a window cannot be opened here, or None if it can (as far as one can tell).

    On Linux a window needs ``DISPLAY`` (X11) or ``WAYLAND_DISPLAY``, and no headless
    ``MUJOCO_GL`` (``egl`` or ``osmesa`` render offscreen only). Elsewhere a display is
    assumed.

    Args:
        environ: The environment variables (default ``os.environ``).
        platform: ``sys.platform`` (default the running one).
    """
    environ = os.environ if environ is None else environ
    platform = sys.platform if platform is None else platform
    if not _is_linux(platform):
        return None
    backend = environ.get("MUJOCO_GL", "").strip().lower()
    if backend in HEADLESS_BACKENDS:
        return f"MUJOCO_GL={backend} selects offscreen rendering, which opens no window"
    if not environ.get("DISPLAY") and not environ.get("WAYLAND_DISPLAY"):
        return "neither DISPLAY nor WAYLAND_DISPLAY is set"
    return None


def _loadable(names: tuple[str, ...]) -> bool:
    for name in names:
        try:
            ctypes.CDLL(name)
        except OSError:
            continue
        return True
    return False


def choose_headless_gl(
    environ: MutableMapping[str, str] | None = None, platform: str | None = None
) -> str | None:
    """Set ``MUJOCO_GL`` to a headless back-end if the user chose none and there is no display.

    Does nothing if ``MUJOCO_GL`` is set (even to an empty string), if a display is
    available, off Linux, or once MuJoCo has been imported (too late to matter).

    Args:
        environ: The environment to read and update (default ``os.environ``).
        platform: ``sys.platform`` (default the running one).

    Returns:
        The back-end it chose (``"egl"`` or ``"osmesa"``), or None if it chose none.
    """
    environ = os.environ if environ is None else environ
    platform = sys.platform if platform is None else platform
    if "MUJOCO_GL" in environ or "mujoco" in sys.modules or not _is_linux(platform):
        return None
    if environ.get("DISPLAY") or environ.get("WAYLAND_DISPLAY"):
        return None
    for backend, libraries in HEADLESS_BACKENDS.items():
        if _loadable(libraries):
            environ["MUJOCO_GL"] = backend
            return backend
    return None
