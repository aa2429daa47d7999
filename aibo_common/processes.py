"""Worker-process hygiene shared by every pool of the project: die with the parent.

A worker process (a comparison job, a learner's trial worker) calls
:func:`become_worker` first: it exits within :data:`PARENT_POLL_S` seconds of its parent's
death (a ``kill -9`` of the parent cannot run any clean-up, so the worker must notice by
itself, or it would go on running queued work and race with a rerun), and it ignores
Ctrl-C, which the terminal sends to the whole process group: the parent decides what an
interrupt stops. Standard library only.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time

INTERRUPTED_EXIT_STATUS = 130
"""Exit status of a command stopped by Ctrl-C (128 + SIGINT, the shell's convention)."""
PARENT_POLL_S = 0.25
"""Seconds between two checks of the parent's pid by a worker's watchdog thread."""
_PR_SET_PDEATHSIG = 1


def _set_parent_death_signal() -> None:
    """On Linux, ask the kernel to SIGKILL this process when its parent exits (best effort)."""
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):  # no prctl here: the watchdog thread suffices
        pass


def _watch(parent: int) -> None:
    while True:
        if os.getppid() != parent:  # re-parented: the parent is gone
            os._exit(1)
        time.sleep(PARENT_POLL_S)


def become_worker(parent: int, *, ignore_interrupt: bool = True) -> None:
    """Make this process a worker of ``parent``: exit when it dies; leave Ctrl-C to it.

    Two mechanisms: on Linux the kernel's parent-death signal (immediate; it fires when the
    parent process or, with threads, the thread that started this process ends), and on
    every platform a daemon thread that polls :func:`os.getppid` and calls
    :func:`os._exit` once the parent has changed (re-parenting means the parent died).
    The parent dying before this call is caught by the first poll.

    Args:
        parent: The parent's pid (``os.getpid()`` of the process that started this one).
        ignore_interrupt: Ignore SIGINT (the parent stops its workers on Ctrl-C).
    """
    if ignore_interrupt:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    _set_parent_death_signal()
    if os.getppid() != parent:
        os._exit(1)
    threading.Thread(target=_watch, args=(parent,), name="parent-watchdog", daemon=True).start()
