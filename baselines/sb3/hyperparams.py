"""RL Zoo style hyperparameter files: ``baselines/sb3/<algo>.yml``, keyed by env id.

The same files drive :mod:`baselines.train` and ``python -m rl_zoo3.train --conf-file``.
This module imports neither torch nor SB3.
"""

from __future__ import annotations

import ast
from pathlib import Path
from typing import Any

import yaml

from baselines.sb3.algos import default_conf_file

ZOO_KEYS: tuple[str, ...] = (
    "n_timesteps", "policy", "n_envs", "env_wrapper", "monitor_kwargs", "env_kwargs",
    "callback",
)  # fmt: skip
"""Keys of the RL Zoo format that are not algorithm constructor arguments."""
PRETRAIN_KEYS: tuple[str, ...] = ("pretrain_env", "pretrain_steps")
"""This project's keys (not the RL Zoo's): train on ``pretrain_env`` for ``pretrain_steps``
env steps first (:mod:`baselines.train`); a file using them is not for ``rl_zoo3``."""
RUN_KEYS: tuple[str, ...] = ZOO_KEYS + PRETRAIN_KEYS
"""Every key of an entry that is not an algorithm constructor argument."""
_UNSUPPORTED_ZOO_KEYS = ("normalize", "frame_stack", "vec_env_wrapper")


def load_hyperparams(algo: str, env_id: str, conf_file: str | Path | None = None) -> dict[str, Any]:
    """Read the hyperparameters of ``algo`` on ``env_id`` from an RL Zoo style YAML file.

    Args:
        algo: A name of :data:`baselines.sb3.algos.ALGOS`.
        env_id: The top-level key to read.
        conf_file: The YAML file (default: :func:`baselines.sb3.algos.default_conf_file`).

    Returns:
        The entry of ``env_id``, with a ``monitor_kwargs`` literal string parsed.

    Raises:
        FileNotFoundError: If the file does not exist.
        KeyError: If it has no entry for ``env_id``.
        ValueError: If the entry is not a mapping or uses RL Zoo keys this project does not
            support.
    """
    path = Path(conf_file) if conf_file is not None else default_conf_file(algo)
    if not path.is_file():
        raise FileNotFoundError(f"hyperparameter file not found: {path}")
    with path.open() as stream:
        content = yaml.safe_load(stream) or {}
    if env_id not in content:
        raise KeyError(f"no hyperparameters for {env_id!r} in {path} (keys: {sorted(content)})")
    entry = content[env_id]
    if not isinstance(entry, dict):
        raise ValueError(f"hyperparameters of {env_id!r} in {path} must be a mapping")
    unsupported = sorted(key for key in _UNSUPPORTED_ZOO_KEYS if key in entry)
    if unsupported:
        raise ValueError(f"{path}: RL Zoo keys {unsupported} are not supported by baselines.train")
    if isinstance(entry.get("policy_kwargs"), str):
        raise ValueError(f"{path}: write policy_kwargs as a YAML mapping, not a Python string")
    entry = dict(entry)
    monitor_kwargs = entry.get("monitor_kwargs")
    if isinstance(monitor_kwargs, str):
        # The RL Zoo eval()s this string; accept only a plain literal here.
        try:
            monitor_kwargs = ast.literal_eval(monitor_kwargs)
        except (ValueError, SyntaxError) as error:
            raise ValueError(f"{path}: monitor_kwargs must be a Python dict literal") from error
    if monitor_kwargs is not None and not isinstance(monitor_kwargs, dict):
        raise ValueError(f"{path}: monitor_kwargs must be a mapping, got {monitor_kwargs!r}")
    if monitor_kwargs is not None:
        entry["monitor_kwargs"] = monitor_kwargs
    return entry
