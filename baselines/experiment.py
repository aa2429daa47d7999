"""Deprecated alias of :mod:`baselines.harness` (split in 0.2.0, removed in 0.3.0).

The job model is :mod:`baselines.harness.jobs`, the local backend
:mod:`baselines.harness.local` and the run loop :mod:`baselines.harness.run`.
"""

from aibo_common.deprecation import warn_moved
from baselines.harness.jobs import *  # noqa: F403
from baselines.harness.local import *  # noqa: F403
from baselines.harness.run import *  # noqa: F403

warn_moved(__name__, "baselines.harness.jobs, baselines.harness.local and baselines.harness.run")
