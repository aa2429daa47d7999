"""Directory locks: a run or results folder is owned by one process at a time.

:class:`DirectoryLock` creates ``{directory}/.lock`` atomically (the holder's record is
written to a temporary file first, then hard-linked to the lock name, which fails if the
name exists; on a file system without hard links, ``O_CREAT | O_EXCL``), so two processes
can never both believe they hold it. A second process gets a :class:`DirectoryLockedError`
that names the holder (pid, host, start time, command). A lock whose holder is dead (a pid
on this host that no longer runs, or runs another program) is *stale*: it is recovered by
renaming it to a name of this process's own (atomic: only one recoverer wins) and checking
that what was renamed is the stale record that was judged, so a fresh lock taken by
another recoverer in between is put back, not stolen.

Locks are re-entrant within a process (``compare`` holds its output folder and calls the
harness, which takes the same lock). The lock is released (the file removed) on leaving
the ``with`` block, also on an exception; after a ``kill -9`` it is left behind and the
next process recovers it as stale. Standard library only.
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
import sys
import time
import uuid
from dataclasses import asdict, dataclass
from pathlib import Path
from types import TracebackType
from typing import Any

from aibo_common.reading import InvalidFileError, decode_text, parse_json, read_bytes

LOCK_FILE = ".lock"
"""Name of the lock file inside the locked directory."""

_HELD: dict[Path, tuple[str, int]] = {}
"""Locks this process holds: resolved lock path -> (token, depth)."""
MAX_PID = 2**31 - 1
"""Largest pid a lock file may name (pids are positive C ints)."""


class DirectoryLockedError(RuntimeError):
    """Another live process holds the directory's lock."""


@dataclass(frozen=True)
class LockHolder:
    """Who holds a lock (the lock file's JSON content).

    Attributes:
        pid: Process id of the holder.
        host: Host name of the holder (pids are only checked on this host).
        started: When the lock was taken (local time, ISO 8601).
        command: The holder's command line.
        token: A random id of this holding (tells two holdings by one pid apart).
        process_start: The holder's start time in clock ticks since boot (Linux), so a
            pid reused by another program is recognised; None elsewhere.
    """

    pid: int
    host: str
    started: str
    command: str
    token: str
    process_start: int | None = None

    def describe(self) -> str:
        """``pid 123 on host h since 2026-12-16T18:00:00 (python -m ...)``."""
        return f"pid {self.pid} on host {self.host} since {self.started} ({self.command})"


def _process_start(pid: int) -> int | None:
    """Start time of ``pid`` in clock ticks since boot (Linux ``/proc``), None if unknown."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    # The command name (field 2) is in parentheses and may hold spaces: split after it.
    return int(stat.rsplit(")", 1)[1].split()[19])


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # it exists, owned by someone else
        return True
    except OSError:
        return False
    return True


def is_stale(holder: LockHolder) -> bool:
    """Whether ``holder`` is certainly dead: a pid on this host that is gone or reused."""
    if holder.host != socket.gethostname():
        return False
    if not _pid_alive(holder.pid):
        return True
    started = _process_start(holder.pid)
    return (
        holder.process_start is not None
        and started is not None
        and (started != holder.process_start)
    )


def _holder_problem(data: Any) -> str | None:
    """Why ``data`` is not a :class:`LockHolder` record (None if it is one)."""
    if not isinstance(data, dict):
        return f"its content is a JSON {type(data).__name__}, not an object"
    wanted = {"pid", "host", "started", "command", "token", "process_start"}
    if set(data) - wanted or not {"pid", "host", "started", "command", "token"} <= set(data):
        return f"its keys are {sorted(data)[:8]}, not {sorted(wanted)}"
    pid = data["pid"]
    if isinstance(pid, bool) or not isinstance(pid, int) or not 1 <= pid <= MAX_PID:
        return f"'pid' must be an integer in [1, {MAX_PID}], got {repr(pid)[:40]}"
    for key in ("host", "started", "command", "token"):
        if not isinstance(data[key], str):
            return f"{key!r} must be a string, got {repr(data[key])[:40]}"
    start = data.get("process_start")
    if start is not None and (isinstance(start, bool) or not isinstance(start, int) or start < 0):
        return f"'process_start' must be an integer >= 0 or null, got {repr(start)[:40]}"
    return None


def read_holder(path: Path) -> LockHolder | None:
    """The holder recorded in the lock file ``path``; None if there is none.

    The file is read as :mod:`aibo_common.reading` reads every file (a regular file,
    strict JSON) and every field's type and range is checked, so a foreign or damaged
    lock is a :class:`DirectoryLockedError`, never a traceback or a hang.

    Raises:
        DirectoryLockedError: If the file is not a lock file of this module.
    """
    try:
        data: Any = parse_json(decode_text(read_bytes(path), path), path)
    except FileNotFoundError:
        return None
    except InvalidFileError as error:
        problem: str | None = f"the file {error.problem}"
    else:
        problem = _holder_problem(data)
    if problem is not None:
        raise DirectoryLockedError(
            f"{path} is not a lock file this code wrote ({problem}); if no process uses "
            f"{path.parent}, remove {path}"
        )
    return LockHolder(**data)


def _create(path: Path, text: str) -> bool:
    """Create ``path`` with ``text`` if it does not exist, atomically; whether it did."""
    temporary = path.with_name(f"{path.name}.{os.getpid()}.{uuid.uuid4().hex}")
    temporary.write_text(text, encoding="utf-8")
    try:
        try:
            os.link(temporary, path)
            return True
        except FileExistsError:
            return False
        except OSError:  # no hard links here: exclusive create (content follows at once)
            try:
                handle = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                return False
            with os.fdopen(handle, "w", encoding="utf-8") as stream:
                stream.write(text)
            return True
    finally:
        temporary.unlink(missing_ok=True)


def _recover(path: Path, stale: LockHolder) -> None:
    """Remove the stale lock ``stale`` at ``path``, never a fresh one."""
    claimed = path.with_name(f"{path.name}.stale.{os.getpid()}.{uuid.uuid4().hex}")
    try:
        os.rename(path, claimed)
    except FileNotFoundError:  # another process recovered it first
        return
    try:
        renamed = read_holder(claimed)
    except DirectoryLockedError:
        renamed = None
    if renamed is not None and renamed.token != stale.token:
        # Another recoverer took a fresh lock between our read and the rename: put it back.
        with contextlib.suppress(FileExistsError):
            os.link(claimed, path)
    claimed.unlink(missing_ok=True)


def _unwritable(what: str, directory: Path, error: OSError) -> OSError:
    """The error of a folder this process cannot write in, naming it and the system's reason."""
    return type(error)(
        error.errno, f"cannot write in {what} {directory} ({error.strerror}); it must be writable"
    )


class DirectoryLock:
    """Exclusive ownership of ``directory`` by this process (a context manager).

    Args:
        directory: The folder to own (created if missing).
        what: How messages name it, e.g. ``"run directory"``.

    Raises:
        DirectoryLockedError: On entering, if a live process holds it.
    """

    def __init__(self, directory: str | os.PathLike[str], what: str = "directory") -> None:
        self.directory = Path(directory)
        self.what = what
        self.path = self.directory / LOCK_FILE
        self._created = False

    def _key(self) -> Path:
        return self.path.resolve()

    def acquire(self) -> None:
        """Take the lock (re-entrant in this process); see the class docstring."""
        if self.directory.exists() and not self.directory.is_dir():
            raise NotADirectoryError(f"{self.what} {self.directory} is a file, not a directory")
        key = self._key()
        if key in _HELD:
            token, depth = _HELD[key]
            _HELD[key] = (token, depth + 1)
            return
        holder = LockHolder(
            pid=os.getpid(),
            host=socket.gethostname(),
            started=time.strftime("%Y-%m-%dT%H:%M:%S"),
            command=" ".join([Path(sys.executable).name, *sys.argv]),
            token=uuid.uuid4().hex,
            process_start=_process_start(os.getpid()),
        )
        text = json.dumps(asdict(holder)) + "\n"
        self._created = not self.directory.exists()
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise _unwritable(self.what, self.directory, error) from None
        for _ in range(10):  # a few rounds: recoveries by other processes may interleave
            try:
                created = _create(self.path, text)
            except OSError as error:
                raise _unwritable(self.what, self.directory, error) from None
            if created:
                _HELD[key] = (holder.token, 1)
                return
            current = read_holder(self.path)
            if current is None:
                continue
            if not is_stale(current):
                raise DirectoryLockedError(
                    f"{self.what} {self.directory} is in use by {current.describe()}; wait "
                    f"for it to finish or stop it (if it is gone, remove {self.path})"
                )
            _recover(self.path, current)
        raise DirectoryLockedError(f"could not lock {self.what} {self.directory}: contended")

    def release(self) -> None:
        """Release the lock (the last release of a re-entrant holding removes the file)."""
        key = self._key()
        if key not in _HELD:
            return
        token, depth = _HELD[key]
        if depth > 1:
            _HELD[key] = (token, depth - 1)
            return
        del _HELD[key]
        try:
            current = read_holder(self.path)
        except DirectoryLockedError:
            return
        if current is not None and current.token == token:  # never remove another's lock
            try:
                self.path.unlink(missing_ok=True)
                if self._created and not any(self.directory.iterdir()):
                    self.directory.rmdir()  # a run that wrote nothing leaves no folder behind
            except OSError as error:
                # Releasing must not hide what ended the run (often the same cause, e.g.
                # a folder made read-only); the lock left behind is stale once this process
                # ends, and the next run takes it over.
                print(
                    f"warning: could not remove the lock {self.path} ({error.strerror}); "
                    "the next run takes it over",
                    file=sys.stderr,
                )

    def __enter__(self) -> DirectoryLock:
        self.acquire()
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.release()
