"""Saving and loading SB3 model files with a recorded SHA-256: never unpickle a stranger's zip.

A Stable-Baselines3 ``model.zip`` holds pickled Python objects, and loading one runs
whatever code they name (a crafted zip can run any command as the loading user). So every
model the project saves gets its SHA-256 recorded beside it, in ``model.zip.sha256``
(the ``sha256sum`` format), and :func:`load_model` loads a file only if its digest
matches the record. A file without a record (made elsewhere, or by an older version of
this project) or one whose bytes changed since it was saved is refused with
:class:`UntrustedModelError`, unless the caller says it trusts the file
(``trust_model=True``). This guards against a swapped or tampered file in a run folder;
it cannot vouch for a file that was recorded by someone you do not trust, so only load
run folders and zips from sources you trust.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
from typing import Any

from aibo_common.files import atomic_path, write_text_atomic

DIGEST_SUFFIX = ".sha256"
"""The digest record of ``model.zip`` is ``model.zip.sha256``."""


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


def check_model(path: str | os.PathLike[str], *, trust_model: bool = False) -> None:
    """Check that ``path`` is a model this project saved, unchanged since.

    Args:
        path: The model file.
        trust_model: Skip the check: the caller trusts the file (it may run code).

    Raises:
        FileNotFoundError: If ``path`` does not exist.
        UntrustedModelError: If its SHA-256 is not recorded or differs from the record.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no model file at {path}")
    if trust_model:
        return
    record = digest_path(path)
    advice = (
        "loading an SB3 zip runs the pickled code inside it; pass trust_model=True "
        "(--trust-model) only if you trust where the file came from"
    )
    try:
        recorded = record.read_text(encoding="utf-8").split()[0]
    except (OSError, UnicodeDecodeError, IndexError):
        raise UntrustedModelError(
            f"{path} has no recorded SHA-256 ({record.name} is missing or unreadable), so it "
            f"was not saved by this project; {advice}"
        ) from None
    actual = file_sha256(path)
    if actual != recorded:
        raise UntrustedModelError(
            f"{path} changed since it was saved: its SHA-256 is {actual}, the record in "
            f"{record.name} says {recorded}; {advice}"
        )


def load_model(
    algo_class: Any, path: str | os.PathLike[str], *, trust_model: bool = False, **kwargs: Any
) -> Any:
    """``algo_class.load(path, **kwargs)`` after :func:`check_model`.

    Args:
        algo_class: The SB3 algorithm class (e.g. ``stable_baselines3.PPO``).
        path: The model file.
        trust_model: Load even without a matching recorded SHA-256 (the file may run code).
        **kwargs: Passed to ``algo_class.load`` (e.g. ``device="cpu"``).

    Raises:
        UntrustedModelError: See :func:`check_model`.
    """
    check_model(path, trust_model=trust_model)
    return algo_class.load(path, **kwargs)
