"""Results files signed by the grader with a teacher-held key (HMAC-SHA256).

A results file's ``signature`` is the HMAC-SHA256 (Python's :mod:`hmac`) of the file's
canonical JSON without the signature, under a 32-byte key that only the teacher has.
The grader signs what it measured, after the submission's process is gone (the key is
never in the sandbox: the grader refuses a key file inside a folder the sandbox binds);
the leaderboard verifies, so a file edited by hand, or written without the key, is
refused.

``python -m course.signing new-key PATH`` writes a new key (hex, mode 0600; refuses to
overwrite one).
"""

from __future__ import annotations

import argparse
import hashlib
import hmac
import json
import os
import secrets
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

__all__ = ["KEY_BYTES", "KEY_ENV_VAR", "canonical", "load_key", "main", "new_key", "sign", "verify"]

KEY_BYTES = 32
"""Length of a key (bytes; the file holds them as 64 hex digits)."""
KEY_ENV_VAR = "AIBO_GRADER_KEY_FILE"
"""Environment variable naming the key file when ``--key-file`` is not given."""


def canonical(record: dict[str, Any]) -> bytes:
    """The bytes a signature covers: the record without ``signature``, as sorted compact JSON."""
    body = {key: value for key, value in record.items() if key != "signature"}
    return json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=False).encode()


def sign(record: dict[str, Any], key: bytes) -> dict[str, Any]:
    """``record`` with its ``signature`` (hex HMAC-SHA256 of :func:`canonical`)."""
    digest = hmac.new(key, canonical(record), hashlib.sha256).hexdigest()
    return {**record, "signature": digest}


def verify(record: dict[str, Any], key: bytes) -> bool:
    """Whether ``record``'s signature is the key's (constant-time comparison)."""
    claimed = record.get("signature")
    if not isinstance(claimed, str):
        return False
    expected = hmac.new(key, canonical(record), hashlib.sha256).hexdigest()
    return hmac.compare_digest(claimed, expected)


def new_key(path: str | os.PathLike[str]) -> Path:
    """Write a new random key to ``path`` (mode 0600).

    Raises:
        FileExistsError: If ``path`` exists (a key is never overwritten).
    """
    destination = Path(path)
    destination.parent.mkdir(parents=True, exist_ok=True)
    descriptor = os.open(destination, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(descriptor, "w") as handle:
        handle.write(secrets.token_hex(KEY_BYTES) + "\n")
    return destination


def load_key(path: str | os.PathLike[str] | None = None, *, guard: bool = True) -> bytes | None:
    """Read the teacher's key from ``path``, else from :data:`KEY_ENV_VAR`; ``None`` if neither.

    Args:
        path: The key file.
        guard: Refuse a key file that the sandbox would let submissions read.

    Raises:
        ValueError: If the file is not a key (or, with ``guard``, is inside the sandbox).
        FileNotFoundError: If it does not exist.
    """
    name = path if path is not None else os.environ.get(KEY_ENV_VAR) or None
    if name is None:
        return None
    source = Path(name)
    if not source.is_file():
        raise FileNotFoundError(f"key file {str(source)!r} does not exist or is not a file")
    if guard:
        from course.sandbox import check_outside_sandbox

        check_outside_sandbox(source, "the key file")
    text = source.read_bytes()[: 4 * KEY_BYTES].decode("ascii", "replace").strip()
    try:
        key = bytes.fromhex(text)
    except ValueError:
        key = b""
    if len(key) != KEY_BYTES:
        raise ValueError(
            f"{source} is not a key ({2 * KEY_BYTES} hex digits); make one with "
            "python -m course.signing new-key PATH"
        )
    return key


def main(argv: Sequence[str] | None = None) -> int:
    """The command line; returns the exit code."""
    parser = argparse.ArgumentParser(
        prog="python -m course.signing", description="The teacher's key for signed results."
    )
    sub = parser.add_subparsers(dest="command", required=True)
    new = sub.add_parser("new-key", help="write a new key (never overwrites)")
    new.add_argument("path", type=Path)
    args = parser.parse_args(argv)
    try:
        print("wrote", new_key(args.path))
    except FileExistsError:
        parser.error(f"{args.path} exists; a key is never overwritten")
    return 0


if __name__ == "__main__":
    sys.exit(main())
