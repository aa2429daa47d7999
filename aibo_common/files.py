"""Atomic file writers shared by every package: readers see the old file or the new one.

Each writer writes to a temporary file in the destination's folder, flushes it to disk
and renames it over the destination (:func:`os.replace`), so a crash or a kill never
leaves a half-written file. Parent folders are created. Files get the usual
permissions of a new file (``0666`` less the umask), not ``mkstemp``'s ``0600``.
This module imports only the standard library (matplotlib and torch objects are passed
in, never imported), so writing a report costs no heavy import.
"""

from __future__ import annotations

import contextlib
import csv
import errno
import io
import os
import tempfile
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import IO, Any


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success rename it to ``path``.

    For writers that want a file name (``Figure.savefig``, ``model.save``). The
    temporary name keeps ``path``'s suffix, so writers that pick a format from it work.
    On an exception the temporary file is removed and ``path`` is untouched.

    Raises:
        OSError: If the folder cannot be created or written in; the message names
            ``path``, its folder and the system's reason (e.g. ``Permission denied``).
    """
    destination = Path(path)
    try:
        destination.parent.mkdir(parents=True, exist_ok=True)
        handle, name = tempfile.mkstemp(
            dir=destination.parent, prefix=f".{destination.name}.", suffix=destination.suffix
        )
    except OSError as error:  # name the file wanted and the folder, not a temporary name
        raise type(error)(
            error.errno,
            f"cannot write {destination} in the folder {destination.parent} ({error.strerror})",
        ) from None
    os.close(handle)
    temporary = Path(name)
    try:
        yield temporary
        os.chmod(temporary, 0o666 & ~_umask())
        os.replace(temporary, destination)
    except OSError as error:
        with contextlib.suppress(OSError):  # the folder may have become read-only
            temporary.unlink(missing_ok=True)
        if error.errno in (errno.EACCES, errno.EPERM, errno.EROFS):
            # The folder changed under us (made read-only mid-run): name it, as above.
            raise type(error)(
                error.errno,
                f"cannot write {destination} in the folder {destination.parent} ({error.strerror})",
            ) from None
        raise
    except BaseException:
        with contextlib.suppress(OSError):
            temporary.unlink(missing_ok=True)
        raise


def write_atomic(
    path: str | os.PathLike[str], write: Callable[[IO[bytes]], Any], *, fsync: bool = True
) -> Path:
    """Write ``path`` atomically with ``write(stream)`` on a binary stream.

    Args:
        path: Destination file.
        write: Called once with the open binary stream of the temporary file.
        fsync: Flush the data to disk before the rename (crash-safe).

    Returns:
        The destination path.
    """
    destination = Path(path)
    with atomic_path(destination) as temporary, open(temporary, "wb") as stream:
        write(stream)
        stream.flush()
        if fsync:
            os.fsync(stream.fileno())
    return destination


def write_bytes_atomic(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically."""
    return write_atomic(path, lambda stream: stream.write(data))


def write_text_atomic(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return write_bytes_atomic(path, text.encode("utf-8"))


def write_csv_atomic(
    path: str | os.PathLike[str],
    rows: Sequence[Mapping[str, Any]],
    columns: Sequence[str],
) -> Path:
    """Write ``rows`` as a CSV with the header ``columns``, atomically.

    Raises:
        ValueError: If a row has a key that is not in ``columns``.
    """
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(columns), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return write_text_atomic(path, buffer.getvalue())


def save_figure_atomic(figure: Any, path: str | os.PathLike[str], **savefig_kwargs: Any) -> Path:
    """Save a matplotlib ``Figure`` to ``path`` atomically (format from the suffix)."""
    destination = Path(path)
    with atomic_path(destination) as temporary:
        figure.savefig(temporary, **savefig_kwargs)
    return destination
