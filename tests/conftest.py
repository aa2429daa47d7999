"""Shared test set-up: headless rendering and small env factories."""

from __future__ import annotations

import os

# Rendering tests use MuJoCo's EGL backend (software, no display); must precede mujoco.
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("MPLBACKEND", "Agg")
