"""Deprecated alias of :mod:`baselines.harness.cli` (moved in 0.2.0, removed in 0.3.0)."""

from aibo_common.deprecation import warn_moved
from baselines.harness.cli import *  # noqa: F403

warn_moved(__name__, "baselines.harness.cli")
