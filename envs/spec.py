"""Deprecated alias of :mod:`aibo_common.spec` (moved in 0.2.0, removed in 0.3.0)."""

from aibo_common.deprecation import warn_moved
from aibo_common.spec import *  # noqa: F403

warn_moved(__name__, "aibo_common.spec")
