"""A stable command line: every command's flags are snapshotted, and the flags of 0.1 still work.

A flag that disappears or changes its default fails ``test_flags_match_the_snapshot``;
a flag of the 0.1.0 release that was renamed must keep a deprecated alias that warns.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from cli_snapshot import COMMANDS, SNAPSHOT, snapshot

from aibo_common.deprecation import REMOVED_IN, rewrite_renamed_flags
from baselines import compare
from baselines.harness.cli import parse
from fuzzy_agent import cli as fuzzy_cli

RELEASED_0_1 = {
    "python -m fuzzy_agent train": (
        "--generations", "--population", "--seed", "--budget", "--patience", "--fitness",
        "--td-form", "--init", "--trials", "--individual-trials", "--beta", "--gamma", "--lam",
        "--p-c", "--p-m", "--sigma", "--elite", "--min-evaluations", "--eval-every",
        "--eval-episodes", "--workers", "--run-dir", "--resume", "--no-progress",
    ),
    "python -m fuzzy_agent evaluate": ("--episodes", "--json"),
    "python -m baselines.compare": (
        "--preset", "--output-dir", "--workers", "--force", "--agents", "--seeds", "--quiet",
    ),
    "python -m baselines.train": (
        "--algo", "--timesteps", "--seed", "--output-dir", "--env-id", "--conf-file",
        "--eval-freq", "--eval-episodes", "--final-eval-episodes", "--tensorboard",
        "--no-tensorboard", "--verbose", "--run-dir",
    ),
}  # fmt: skip
"""The flags of the first release (0.1.0, 2026-12-13), read from its parsers."""
RENAMED = {
    "python -m fuzzy_agent train": fuzzy_cli.RENAMED_FLAGS,
    "python -m fuzzy_agent evaluate": {},
    "python -m baselines.compare": compare.RENAMED_FLAGS,
    "python -m baselines.train": {},
}


@pytest.fixture(scope="module")
def current() -> dict[str, dict[str, object]]:
    return snapshot()


def test_flags_match_the_snapshot(current: dict[str, dict[str, object]]) -> None:
    stored = json.loads(SNAPSHOT.read_text())
    assert sorted(stored) == sorted(COMMANDS)
    for command in COMMANDS:
        before, now = stored[command], current[command]
        gone = sorted(set(before["flags"]) - set(now["flags"]))
        new = sorted(set(now["flags"]) - set(before["flags"]))
        assert (gone, new, now["defaults"]) == ([], [], before["defaults"]), (
            f"{command}: flags removed {gone}, added {new}, or a default changed. A removed "
            "or renamed flag needs a deprecated alias (aibo_common.deprecation) and every "
            "change a CHANGELOG.md entry; then `python -m tests.cli_snapshot --write`"
        )


@pytest.mark.parametrize("command", sorted(RELEASED_0_1))
def test_every_flag_of_the_first_release_still_works(
    command: str, current: dict[str, dict[str, object]]
) -> None:
    flags = set(current[command]["flags"])  # type: ignore[arg-type]
    renamed = RENAMED[command]
    missing = [f for f in RELEASED_0_1[command] if f not in flags and f not in renamed]
    assert missing == []
    for old, rename in renamed.items():  # an alias points at a flag that exists
        assert rename.replacement[0] in flags, (old, rename)


def test_a_renamed_flag_warns_and_is_rewritten(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["train", "--budget", "none", "--sigma=0.2", "--individual-trials", "--seed", "3"]
    out = rewrite_renamed_flags(argv, fuzzy_cli.RENAMED_FLAGS, "prog")
    assert out == ["train", "--budget-steps", "None", "--sigma-fraction", "0.2",
                   "--no-shared-trials", "--seed", "3"]  # fmt: skip
    warnings = capsys.readouterr().err.splitlines()
    assert warnings == [
        f"prog: warning: --budget is deprecated, use --budget-steps instead (--budget is removed in {REMOVED_IN})",
        f"prog: warning: --sigma is deprecated, use --sigma-fraction instead (--sigma is removed in {REMOVED_IN})",
        f"prog: warning: --individual-trials is deprecated, use --no-shared-trials instead (--individual-trials is removed in {REMOVED_IN})",
    ]  # fmt: skip


def test_compare_quiet_still_means_verbose_0(capsys: pytest.CaptureFixture[str]) -> None:
    args = parse(compare.CompareArgs, ["--quiet"], "prog", "", renamed=compare.RENAMED_FLAGS)
    assert args.verbose == 0
    assert "--quiet is deprecated, use --verbose 0" in capsys.readouterr().err


def test_fuzzy_train_with_the_old_budget_flag_trains(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # The first release's `train --budget N`, on the twin for speed: the run stops on that
    # budget and records it as budget_steps.
    run = tmp_path / "run"
    status = fuzzy_cli.main([
        "train", "--budget", "600", "--env-id", "AiboApproachBallKinematic-v0",
        "--population", "3", "--trials", "1", "--final-candidates", "0", "--eval-every", "0",
        "--no-progress", "--run-dir", str(run),
    ])  # fmt: skip
    assert status == 0
    assert "--budget is deprecated, use --budget-steps" in capsys.readouterr().err
    config = json.loads((run / "config.json").read_text())
    result = json.loads((run / "result.json").read_text())
    assert config["budget_steps"] == 600
    assert result["stop_reason"] == "budget" and 0 < result["env_steps"] <= 600
