"""Reading back what the project wrote: strict readers and the checksum of a record.

Every file a run reads back (checkpoints, controllers, ``run.json``, per-job results,
episodes and learning-curve files, locks) goes through these readers, so a bad file is
one :class:`InvalidFileError` naming the file (and the field), never a traceback, a hang
or a silent guess:

- only a regular file is read (a FIFO, a device or a directory is refused without being
  opened for reading, so nothing blocks), at most :data:`MAX_FILE_BYTES`;
- text must be UTF-8; JSON must be strict: a key given twice is refused (instead of the
  last one winning), and so is nesting deeper than :data:`MAX_JSON_DEPTH` (no file of the
  project nests more than 6 levels; a deeper one could only exhaust the stack later);
- a CSV must have the expected header and every row all of its columns.

A *record* (a JSON object the project writes and reads back: a learner checkpoint, a
job's ``result.json``) carries a :data:`CHECKSUM_FIELD`: the SHA-256 of its canonical
JSON (sorted keys, no spaces) without that field (:func:`with_checksum`), recomputed by
the reader (:func:`verify_checksum`). A hand-edited or spliced record no longer matches
and is refused, naming the field. The checksum guards against accidents and edits, not
against someone who recomputes it: what a record says is also checked for consistency
by its reader. Standard library only.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import os
import stat
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

MAX_FILE_BYTES = 1 << 30
"""Largest file a reader accepts (1 GiB; a long learner run's checkpoint is tens of MB)."""
MAX_JSON_DEPTH = 32
"""Deepest nesting of arrays and objects a JSON reader accepts."""
CHECKSUM_FIELD = "checksum"
"""The key of a record's checksum."""
CHECKSUM_PREFIX = "sha256:"
"""How a checksum starts (the algorithm, so another can follow)."""


class InvalidFileError(ValueError):
    """A file read back is unreadable, malformed, or not what the project wrote.

    Args:
        path: The file.
        problem: What is wrong with it (one line).
        field: The field at fault, if one is (e.g. ``"rows[3].env_steps"``).

    Attributes:
        path: The file.
        field: The field at fault, or None.
    """

    def __init__(self, path: str | os.PathLike[str], problem: str, field: str | None = None):
        self.path = Path(path)
        self.problem = problem
        self.field = field
        where = f"field {field!r} " if field else ""
        super().__init__(f"{self.path}: {where}{problem}")

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:  # picklable across processes
        return type(self), (self.path, self.problem, self.field)


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISSOCK(mode):
        return "a socket"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    return "not a regular file"


def read_bytes(path: str | os.PathLike[str], limit: int = MAX_FILE_BYTES) -> bytes:
    """The bytes of a regular file, read once.

    The file is opened non-blocking and checked with ``fstat`` on the open descriptor, so
    a FIFO cannot block the reader and the bytes read are those of the file checked.

    Args:
        path: The file.
        limit: Most bytes accepted.

    Raises:
        FileNotFoundError: If there is no such file (callers often treat that apart).
        InvalidFileError: If it is not a regular file, too large, or cannot be read.
    """
    source = Path(path)
    try:
        handle = os.open(source, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except FileNotFoundError:
        raise
    except OSError as error:
        if isinstance(error, IsADirectoryError):  # Windows; Linux opens directories
            raise InvalidFileError(source, "is a directory, not a file") from None
        raise InvalidFileError(source, f"cannot be read ({error.strerror})") from None
    try:
        info = os.fstat(handle)
        if not stat.S_ISREG(info.st_mode):
            raise InvalidFileError(source, f"is {_kind(info.st_mode)}, not a file")
        if info.st_size > limit:
            raise InvalidFileError(source, f"is {info.st_size} bytes; at most {limit} are read")
        chunks, size = [], 0
        while chunk := os.read(handle, 1 << 20):
            size += len(chunk)
            if size > limit:
                raise InvalidFileError(source, f"is larger than the {limit} bytes read")
            chunks.append(chunk)
        return b"".join(chunks)
    except OSError as error:
        raise InvalidFileError(source, f"cannot be read ({error.strerror})") from None
    finally:
        os.close(handle)


def decode_text(data: bytes, path: str | os.PathLike[str]) -> str:
    """``data`` as UTF-8 text.

    Raises:
        InvalidFileError: If it is not UTF-8.
    """
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise InvalidFileError(path, f"is not UTF-8 text (byte {error.start})") from None


class _DuplicateKeyError(Exception):
    def __init__(self, key: str) -> None:
        self.key = key


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    result: dict[str, Any] = {}
    for key, value in pairs:
        if key in result:
            raise _DuplicateKeyError(key)
        result[key] = value
    return result


def _too_deep(value: Any, limit: int) -> bool:
    """Whether ``value`` nests arrays and objects deeper than ``limit`` (no recursion)."""
    stack: list[tuple[Any, int]] = [(value, 1)]
    while stack:
        item, depth = stack.pop()
        children: Iterable[Any]
        if isinstance(item, dict):
            children = item.values()
        elif isinstance(item, list):
            children = item
        else:
            continue
        if depth > limit:
            return True
        stack.extend((child, depth + 1) for child in children)
    return False


def parse_json(text: str, path: str | os.PathLike[str], max_depth: int = MAX_JSON_DEPTH) -> Any:
    """Parse strict JSON: no key twice in an object, nesting at most ``max_depth``.

    ``NaN`` and ``Infinity`` are accepted as Python's ``json`` writes them; the readers
    of each file say where a number must be finite.

    Raises:
        InvalidFileError: Naming what is wrong and where.
    """
    try:
        value = json.loads(text, object_pairs_hook=_unique_keys)
    except _DuplicateKeyError as error:
        raise InvalidFileError(
            path, f"has the key {error.key!r} twice in one object (which one is meant?)"
        ) from None
    except json.JSONDecodeError as error:
        raise InvalidFileError(path, f"is not valid JSON ({error})") from None
    except RecursionError:
        raise InvalidFileError(path, f"nests deeper than {max_depth} levels") from None
    except ValueError as error:  # e.g. an integer beyond Python's digit limit
        raise InvalidFileError(path, f"is not valid JSON ({error})") from None
    if _too_deep(value, max_depth):
        raise InvalidFileError(path, f"nests deeper than {max_depth} levels")
    return value


def read_json(path: str | os.PathLike[str], max_depth: int = MAX_JSON_DEPTH) -> Any:
    """The strict JSON content of a regular file (:func:`read_bytes`, :func:`parse_json`).

    Raises:
        FileNotFoundError: If there is no such file.
        InvalidFileError: If it is not a regular file, not UTF-8, or not strict JSON.
    """
    return parse_json(decode_text(read_bytes(path), path), path, max_depth)


def read_json_object(path: str | os.PathLike[str]) -> dict[str, Any]:
    """:func:`read_json` of a file that must hold a JSON object.

    Raises:
        FileNotFoundError: If there is no such file.
        InvalidFileError: As :func:`read_json`, or if the content is not an object.
    """
    value = read_json(path)
    if not isinstance(value, dict):
        raise InvalidFileError(path, f"must hold a JSON object, not {type(value).__name__}")
    return value


def read_csv(path: str | os.PathLike[str], columns: Sequence[str]) -> list[dict[str, str]]:
    """The rows of a CSV file whose header has at least ``columns``; every row complete.

    Returns:
        One dict per row, of every column of the header (strings).

    Raises:
        FileNotFoundError: If there is no such file.
        InvalidFileError: Not a regular UTF-8 file, not CSV, a missing column, or a row
            with fewer or more fields than the header (naming the row, 1 = first data row).
    """
    text = decode_text(read_bytes(path), path)
    reader = csv.DictReader(io.StringIO(text, newline=""))
    try:
        header = reader.fieldnames or []
        missing = [column for column in columns if column not in header]
        if missing:
            raise InvalidFileError(
                path, f"has no column {missing[0]!r} (its header: {list(header)[:12]})"
            )
        if len(set(header)) != len(header):
            raise InvalidFileError(path, f"names a column twice in its header {header}")
        rows: list[dict[str, str]] = []
        for number, row in enumerate(reader, start=1):
            if None in row or any(value is None for value in row.values()):
                raise InvalidFileError(
                    path, f"row {number} has {'more' if None in row else 'fewer'} fields than "
                    f"the header's {len(header)}"
                )  # fmt: skip
            rows.append(row)
        return rows
    except csv.Error as error:
        raise InvalidFileError(path, f"is not a valid CSV file ({error})") from None


def canonical_json(data: Mapping[str, Any]) -> bytes:
    """The bytes a checksum covers: sorted keys, no spaces, ASCII (floats as ``repr``)."""
    return json.dumps(data, sort_keys=True, separators=(",", ":"), ensure_ascii=True).encode()


def checksum(data: Mapping[str, Any]) -> str:
    """``"sha256:<hex>"`` of the canonical JSON of ``data`` without :data:`CHECKSUM_FIELD`."""
    content = {key: value for key, value in data.items() if key != CHECKSUM_FIELD}
    return CHECKSUM_PREFIX + hashlib.sha256(canonical_json(content)).hexdigest()


def with_checksum(data: Mapping[str, Any]) -> dict[str, Any]:
    """``data`` with its :func:`checksum` as :data:`CHECKSUM_FIELD` (the writer's side)."""
    content = {key: value for key, value in data.items() if key != CHECKSUM_FIELD}
    return {**content, CHECKSUM_FIELD: checksum(content)}


def verify_checksum(
    data: Mapping[str, Any], path: str | os.PathLike[str], *, required: bool = True
) -> bool:
    """Check a record's :data:`CHECKSUM_FIELD` against its content (the reader's side).

    Args:
        data: The parsed record.
        path: Its file (for the message).
        required: A record without a checksum is refused (else it is accepted unverified).

    Returns:
        Whether the record had a checksum (and it matched).

    Raises:
        InvalidFileError: Naming :data:`CHECKSUM_FIELD`, if it is missing (``required``),
            malformed, or does not match the content (an edited or spliced file).
    """
    recorded = data.get(CHECKSUM_FIELD)
    if recorded is None and CHECKSUM_FIELD not in data:
        if required:
            raise InvalidFileError(
                path, "is missing: the file was not written by this code", CHECKSUM_FIELD
            )
        return False
    if not isinstance(recorded, str) or not recorded.startswith(CHECKSUM_PREFIX):
        raise InvalidFileError(
            path, f"must be '{CHECKSUM_PREFIX}<hex>', got {recorded!r}"[:200], CHECKSUM_FIELD
        )
    if recorded != checksum(data):
        raise InvalidFileError(
            path,
            "does not match the file's content: it was edited, or pieced together from "
            "other files, after it was written",
            CHECKSUM_FIELD,
        )
    return True


def file_sha256(path: str | os.PathLike[str]) -> str:
    """The SHA-256 (hex) of a regular file's bytes (:func:`read_bytes`).

    Raises:
        FileNotFoundError: If there is no such file.
        InvalidFileError: As :func:`read_bytes`.
    """
    return hashlib.sha256(read_bytes(path)).hexdigest()


def is_number(value: Any) -> bool:
    """Whether ``value`` is a JSON number (an int or float, not a bool)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def is_finite(value: Any) -> bool:
    """Whether ``value`` is a finite JSON number (a huge integer counts if a float holds it)."""
    if not is_number(value):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:  # an int beyond float range
        return False
