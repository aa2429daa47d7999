"""Deprecated alias of :mod:`baselines.sb3.extractors` (moved in 0.2.0, removed in 0.3.0)."""

from aibo_common.deprecation import warn_moved
from baselines.sb3.extractors import *  # noqa: F403

warn_moved(__name__, "baselines.sb3.extractors")
