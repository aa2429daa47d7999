"""Starting or joining Ray: the one place the project imports ``ray`` at the top.

Ray is an optional extra (``pip install -e ".[ray]"``); this module imports without it
and :func:`require_ray` names the extra when it is missing. :func:`connect` starts a
local instance (``num_cpus`` CPUs, no dashboard, no usage statistics: nothing leaves the
machine) or joins an existing cluster at ``address`` after checking, within seconds, that
something listens there (``ray.init`` alone can wait for a minute on a wrong address).

Used by :mod:`baselines.harness.ray_backend` (comparison and study jobs, sweeps) and
:mod:`fuzzy_agent.learner.ray_pool` (a generation's individuals); see docs/ray.md.
"""

from __future__ import annotations

import os
import socket
from types import ModuleType
from typing import Any

RAY_EXTRA = 'pip install -e ".[ray]"  (or: pip install "aibo-approach-ball[ray]")'
"""The install command named by :class:`RayNotInstalledError`."""
PROBE_TIMEOUT_S = 5.0
"""Seconds :func:`connect` waits for a TCP connection to a cluster address."""
DEFAULT_RAY_PORT = 6379
"""The port of ``ray start --head`` (used when an address names none)."""


class RayNotInstalledError(ImportError):
    """``ray`` (or Ray Tune) is not importable; the message names the extra to install."""


def require_ray(tune: bool = False) -> ModuleType:
    """Import and return ``ray`` (with ``ray.tune`` if ``tune``).

    Raises:
        RayNotInstalledError: If Ray (or Tune) is not installed, naming :data:`RAY_EXTRA`.
    """
    try:
        import ray

        if tune:
            import ray.tune  # noqa: F401
    except ImportError as error:
        part = "Ray Tune" if tune else "Ray"
        raise RayNotInstalledError(
            f"{part} is not installed ({error}); the Ray backend needs the optional extra: "
            f"{RAY_EXTRA}"
        ) from error
    return ray


def _host_port(address: str) -> tuple[str, int]:
    """``(host, port)`` of ``"host:port"``, ``"ray://host:port"`` or ``"host"``."""
    text = address.removeprefix("ray://")
    host, _, port = text.rpartition(":") if ":" in text else (text, "", "")
    if not host or not port:
        return text, DEFAULT_RAY_PORT
    try:
        number = int(port)
    except ValueError:
        raise ValueError(
            f"Ray address must be 'host:port', 'ray://host:port' or 'auto', got {address!r}"
        ) from None
    return host, number


def check_reachable(address: str, timeout_s: float = PROBE_TIMEOUT_S) -> None:
    """Raise ``ConnectionError`` unless a TCP connection to ``address`` opens in ``timeout_s``.

    Raises:
        ValueError: If ``address`` is malformed.
        ConnectionError: If nothing accepts a connection there (naming the address).
    """
    host, port = _host_port(address)
    try:
        with socket.create_connection((host, port), timeout=timeout_s):
            return
    except OSError as error:
        raise ConnectionError(
            f"no Ray cluster reachable at {address!r} ({host}:{port}: {error}); start one "
            "with `ray start --head` and pass the address it prints, or omit the address "
            "to start a local instance"
        ) from error


def connect(
    address: str | None = None, num_cpus: int | None = None, runtime_env: Any = None
) -> ModuleType:
    """Start a local Ray instance or join the cluster at ``address``; return ``ray``.

    Does nothing if Ray is already initialised in this process (the first call decides).

    Args:
        address: None: start a local instance; ``"auto"``: the cluster started on this
            machine by ``ray start --head``; ``"host:port"`` (or ``"ray://host:port"``
            for Ray Client): that cluster.
        num_cpus: CPUs of a local instance (default: all); refused with an address.
        runtime_env: Ray's ``runtime_env`` (e.g. ``{"working_dir": "."}`` to ship the
            code to a cluster's workers), or None.

    Raises:
        RayNotInstalledError: Without Ray.
        ValueError: For ``num_cpus < 1`` or ``num_cpus`` with an address.
        ConnectionError: If no cluster answers at ``address``.
    """
    if num_cpus is not None and (isinstance(num_cpus, bool) or num_cpus < 1):
        raise ValueError(f"num_cpus must be an integer >= 1, got {num_cpus!r}")
    if address is not None and num_cpus is not None:
        raise ValueError(
            f"num_cpus={num_cpus} sizes a local instance; a cluster at {address!r} has its own"
        )
    ray = require_ray()
    if address not in (None, "auto"):
        check_reachable(address)  # also when initialised: a wrong address is never ignored
    if ray.is_initialized():
        return ray
    # No usage statistics (nothing leaves the machine); Ray reads this at init.
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    if address is None:
        # "local": a new instance, never a cluster that `ray start` left on this machine.
        ray.init(
            address="local", num_cpus=num_cpus, include_dashboard=False, runtime_env=runtime_env
        )
    else:
        ray.init(address=address, runtime_env=runtime_env)
    return ray
