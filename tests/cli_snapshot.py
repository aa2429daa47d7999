"""The public flags of every command, for tests/test_cli_flags.py.

Each command's flags are read from its ``--help`` (so whatever parser builds it, tyro or
argparse, the snapshot is what a user sees), and for the tyro commands the defaults from
their config dataclasses (which are the command-line defaults). ``python -m
tests.cli_snapshot --write`` stores them in ``cli_flags.json`` beside this file, after a
change that the changelog records; a removed or renamed flag first gets a deprecated alias
(:func:`aibo_common.deprecation.rewrite_renamed_flags`).
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import os
import re
import sys
from collections.abc import Callable, Sequence
from importlib import import_module
from pathlib import Path
from typing import Any

SNAPSHOT = Path(__file__).with_name("cli_flags.json")
FLAG = re.compile(r"(?<![\w-])--[a-z][a-z0-9-]*")
OPTION_LINE = re.compile(r"^[\s│|]*(-[^\s].*?)(?:\s{2,}|$)")
"""A help line that starts with an option: its option strings, up to the help text."""

COMMANDS: dict[str, tuple[str, Sequence[str], Sequence[str]]] = {
    # command: (module with main(argv), arguments before --help, config dataclasses)
    "python -m fuzzy_agent train": ("fuzzy_agent.cli", ["train"], ["fuzzy_agent.cli:Train", "fuzzy_agent.learner:LearnerConfig"]),
    "python -m fuzzy_agent train-paper": ("fuzzy_agent.cli", ["train-paper"], []),
    "python -m fuzzy_agent evaluate": ("fuzzy_agent.cli", ["evaluate"], ["fuzzy_agent.cli:Evaluate"]),
    "python -m baselines.compare": ("baselines.compare", [], ["baselines.compare:CompareArgs"]),
    "python -m baselines.train": ("baselines.train", [], ["baselines.sb3.training:Args"]),
    "python -m baselines.sweep": ("baselines.sweep", [], ["baselines.sweep:SweepArgs"]),
    "python -m baselines.failures": ("baselines.failures", [], ["baselines.failures:FailuresArgs"]),
    "python -m envs.gait_table": ("envs.gait_table", [], []),
    "python -m envs.kinematic.calibrate": ("envs.kinematic.calibrate", [], []),
}  # fmt: skip
"""The commands of the manual whose flags are snapshotted."""


def _help_text(module: str, before: Sequence[str]) -> str:
    main: Callable[[list[str]], Any] = import_module(module).main
    out = io.StringIO()
    columns = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "200"  # fewer wrapped flag names
    try:
        quiet = contextlib.redirect_stderr(io.StringIO())
        with contextlib.redirect_stdout(out), quiet, contextlib.suppress(SystemExit):
            main([*before, "--help"])
    finally:
        if columns is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = columns
    return out.getvalue()


def _defaults(target: str) -> dict[str, str]:
    module, _, name = target.partition(":")
    config = getattr(import_module(module), name)
    defaults = {}
    for field in dataclasses.fields(config):
        if field.default is not dataclasses.MISSING:
            value = field.default
        elif field.default_factory is not dataclasses.MISSING:
            value = field.default_factory()
        else:
            continue
        if dataclasses.is_dataclass(value):
            continue  # a nested config: its own entry
        defaults[field.name] = repr(value)
    return defaults


def snapshot() -> dict[str, dict[str, Any]]:
    """Every command's flags (sorted) and its config dataclasses' defaults."""
    result = {}
    for command, (module, before, configs) in COMMANDS.items():
        lines = _help_text(module, before).splitlines()
        heads = [m.group(1) for m in map(OPTION_LINE.match, lines) if m]
        flags = sorted({f for head in heads for f in FLAG.findall(head)} - {"--help"})
        result[command] = {
            "flags": flags,
            "defaults": {target: _defaults(target) for target in configs},
        }
    return result


def main(argv: Sequence[str] | None = None) -> int:
    """Print the snapshot's differences, or store it with ``--write``."""
    args = list(sys.argv[1:] if argv is None else argv)
    current = snapshot()
    if "--write" in args:
        SNAPSHOT.write_text(json.dumps(current, indent=1, sort_keys=True) + "\n")
        print(f"wrote {SNAPSHOT}")
    else:
        print(json.dumps(current, indent=1, sort_keys=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
