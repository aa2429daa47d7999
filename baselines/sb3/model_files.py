"""Saving and loading SB3 model files with a recorded SHA-256: never unpickle a stranger's zip.

A Stable-Baselines3 ``model.zip`` holds pickled Python objects, and loading one runs
whatever code they name (a crafted zip can run any command as the loading user). So every
model the project saves gets its SHA-256 recorded beside it, in ``model.zip.sha256``
(the ``sha256sum`` format), and :func:`load_model` loads a file only if its digest
matches the record. A file without a record (made elsewhere, or by an older version of
this project) or one whose bytes changed since it was saved is refused with
:class:`UntrustedModelError`, unless the caller says it trusts the file
(``trust_model=True``; on the command line, ``python -m baselines.failures --trust-model``).
This guards against a swapped or tampered file in a run folder;
it cannot vouch for a file that was recorded by someone you do not trust, so only load
run folders and zips from sources you trust.

The file is read once: its bytes are hashed and SB3 loads those same bytes (from memory),
so a file swapped between the check and the load cannot be what is unpickled.
"""

from __future__ import annotations

import hashlib
import io
import os
import re
from pathlib import Path
from typing import Any

from aibo_common.files import atomic_path, write_text_atomic
from aibo_common.reading import InvalidFileError, decode_text, read_bytes

DIGEST_SUFFIX = ".sha256"
"""The digest record of ``model.zip`` is ``model.zip.sha256``."""


TRUST_ADVICE = (
    "loading an SB3 zip runs the pickled code inside it; pass trust_model=True (on the "
    "command line: python -m baselines.failures --trust-model) only if you trust where the "
    "file came from"
)
"""What a refusal tells the user to do."""
_SHA256 = re.compile(r"[0-9a-f]{64}")


class UntrustedModelError(ValueError):
    """A model file without a matching recorded SHA-256, loaded without ``trust_model``."""


def file_sha256(path: str | os.PathLike[str]) -> str:
    """The SHA-256 (hex) of a file's bytes."""
    hasher = hashlib.sha256()
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            hasher.update(block)
    return hasher.hexdigest()


def digest_path(path: str | os.PathLike[str]) -> Path:
    """Where the SHA-256 of the model file ``path`` is recorded."""
    path = Path(path)
    return path.with_name(path.name + DIGEST_SUFFIX)


def save_model(model: Any, path: str | os.PathLike[str]) -> Path:
    """Save an SB3 model to ``path`` atomically and record its SHA-256 beside it.

    Returns:
        The model's path.
    """
    destination = Path(path)
    with atomic_path(destination) as temporary:
        model.save(temporary)
        digest = file_sha256(temporary)
    write_text_atomic(digest_path(destination), f"{digest}  {destination.name}\n")
    return destination


def read_model_bytes(path: str | os.PathLike[str], *, trust_model: bool = False) -> bytes:
    """The bytes of ``path``, read once, if they are a model this project saved, unchanged since.

    Args:
        path: The model file.
        trust_model: Skip the check: the caller trusts the file (it may run code).

    Returns:
        The file's bytes (what :func:`load_model` hands to SB3).

    Raises:
        FileNotFoundError: If ``path`` does not exist.
        aibo_common.reading.InvalidFileError: If it is not a regular file.
        UntrustedModelError: If its SHA-256 is not recorded or differs from the record.
    """
    path = Path(path)
    try:
        data = read_bytes(path)
    except FileNotFoundError:
        raise FileNotFoundError(f"no model file at {path}") from None
    if trust_model:
        return data
    record = digest_path(path)
    try:
        fields = decode_text(read_bytes(record), record).split()
        recorded = fields[0] if fields and _SHA256.fullmatch(fields[0]) else None
    except (OSError, InvalidFileError):
        recorded = None
    if recorded is None:
        raise UntrustedModelError(
            f"{path} has no recorded SHA-256 ({record.name} is missing, unreadable or not a "
            f"sha256sum line), so it was not saved by this project; {TRUST_ADVICE}"
        )
    actual = hashlib.sha256(data).hexdigest()
    if actual != recorded:
        raise UntrustedModelError(
            f"{path} changed since it was saved: its SHA-256 is {actual}, the record in "
            f"{record.name} says {recorded}; {TRUST_ADVICE}"
        )
    return data


def check_model(path: str | os.PathLike[str], *, trust_model: bool = False) -> None:
    """Check that ``path`` is a model this project saved, unchanged since (:func:`read_model_bytes`).

    Only a check: :func:`load_model` loads the bytes it checked, never the path again.

    Args:
        path: The model file.
        trust_model: Skip the check: the caller trusts the file (it may run code).

    Raises:
        FileNotFoundError: If ``path`` does not exist.
        UntrustedModelError: If its SHA-256 is not recorded or differs from the record.
    """
    read_model_bytes(path, trust_model=trust_model)


def load_model(
    algo_class: Any, path: str | os.PathLike[str], *, trust_model: bool = False, **kwargs: Any
) -> Any:
    """``algo_class.load`` of the bytes :func:`read_model_bytes` checked (read once).

    Args:
        algo_class: The SB3 algorithm class (e.g. ``stable_baselines3.PPO``).
        path: The model file.
        trust_model: Load even without a matching recorded SHA-256 (the file may run code).
        **kwargs: Passed to ``algo_class.load`` (e.g. ``device="cpu"``).

    Raises:
        UntrustedModelError: See :func:`read_model_bytes`.
        aibo_common.reading.InvalidFileError: If SB3 cannot load the bytes (not a zip, or
            not a model of ``algo_class``).
    """
    data = read_model_bytes(path, trust_model=trust_model)
    try:
        return algo_class.load(io.BytesIO(data), **kwargs)
    except Exception as error:  # noqa: BLE001  (SB3 and zipfile raise many types)
        raise InvalidFileError(
            path,
            f"is not a {algo_class.__name__} model SB3 can load ({type(error).__name__}: "
            f"{str(error)[:200]})",
        ) from None
