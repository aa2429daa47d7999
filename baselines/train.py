"""``python -m baselines.train``: train one Stable-Baselines3 agent on ``AiboApproachBall-v0``.

Usage::

    python -m baselines.train --algo ppo --timesteps 30000 --seed 0 --output-dir runs

The options are the fields of :class:`baselines.sb3.training.Args`; what a run writes is
described in :mod:`baselines.sb3.training`.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from typing import Any

from aibo_common.deprecation import warn_moved_name
from aibo_common.spec import ENV_ID
from baselines.harness.cli import fail, parse
from baselines.sb3.algos import ALGOS
from baselines.sb3.hyperparams import load_hyperparams
from baselines.sb3.training import Args, resolve_pretraining, train, training_steps, validate_args

_MOVED = {
    **dict.fromkeys(
        ("MONITOR_INFO_KEYWORDS", "Args", "TrainResult", "Pretraining", "resolve_pretraining",
         "run_name", "constructor_kwargs", "class_entries", "env_wrapper_factory",
         "make_callbacks", "validate_args", "training_steps", "train"),
        "baselines.sb3.training",
    ),
    **dict.fromkeys(
        ("MODEL_FILE", "RUN_FILE", "make_policy", "run_env_kwargs", "load_policy"),
        "baselines.sb3.policy",
    ),
    "HeldOutEvalCallback": "baselines.sb3.evaluation",
}  # fmt: skip
"""Names this module held before 0.2.0, and where they are now."""


def __getattr__(name: str) -> Any:
    if name in _MOVED:
        return warn_moved_name(__name__, name, _MOVED[name])
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def main(argv: Sequence[str] | None = None) -> int:
    """Command-line entry point; returns the exit status."""
    prog = "python -m baselines.train"
    args = parse(Args, argv, prog, f"Train one SB3 agent ({', '.join(ALGOS)}) on {ENV_ID} "
                 "with held-out evaluation.")  # fmt: skip
    try:
        validate_args(args)
        hyperparams = load_hyperparams(args.algo, args.env_id, args.conf_file)
        training_steps(args, hyperparams, resolve_pretraining(args, hyperparams))
    except (ValueError, KeyError, FileNotFoundError) as error:
        fail(prog, str(error).strip("'\""))
    try:
        train(args)
    except OSError as error:  # e.g. a run folder that cannot be written
        fail(prog, str(error))
    return 0


if __name__ == "__main__":
    sys.exit(main())
