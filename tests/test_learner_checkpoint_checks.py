"""A corrupted checkpoint is refused field by field before ``--resume`` touches any file.

The corruptions are written with their checksum recomputed (as by someone who knows the
rule), so each one reaches the field and consistency checks; an edit that keeps the old
checksum is refused by the checksum itself.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import warnings
from pathlib import Path
from typing import Any

import pytest

from aibo_common.reading import with_checksum
from fuzzy_agent.learner import (
    CheckpointError,
    LearnerConfig,
    UnverifiedCheckpointWarning,
    train,
)

TINY = {"population": 3, "trials": 1, "budget_steps": None, "init": "handcrafted",
        "final_candidates": 0}  # fmt: skip
NAN = float("nan")


def _genes_with_nan(data: dict[str, Any]) -> dict[str, Any]:
    return {**data, "best_genes": [NAN, *data["best_genes"][1:]]}


def _not_a_partition(genes: list[float]) -> list[float]:
    """Finite genes that form no partition: the first set's c and d swapped."""
    return [*genes[:2], genes[3] + 0.25, genes[2], *genes[4:]]


def _best_entry(data: dict[str, Any]) -> dict[str, Any]:
    return next(e for e in data["archive"] if e["genes"] == data["best_genes"])


def _archive_sum(data: dict[str, Any]) -> dict[str, Any]:
    _best_entry(data)["sum"] = 1e300
    return data


def _drop_row_field(data: dict[str, Any]) -> dict[str, Any]:
    del data["rows"][1]["best_fitness"]
    return data


def _other_settings(data: dict[str, Any]) -> dict[str, Any]:
    data["optimizer"]["settings"]["p_m"] = 0.9
    return data


CORRUPTIONS = [
    (lambda d: {**d, "generation": 1.5}, "field 'generation' must be an integer >= 0, got 1.5"),
    (lambda d: {**d, "generation": True}, "field 'generation' must be an integer"),
    (lambda d: {**d, "env_steps": -100000}, "field 'env_steps' must be an integer >= 0"),
    (lambda d: {**d, "rows": []}, "field 'rows' must be a list of 2 log rows"),
    (lambda d: {**d, "wall_time": NAN}, "field 'wall_time' must be a finite number >= 0.0"),
    (_genes_with_nan, "field 'best_genes[0]' must be a finite number, got nan"),
    (lambda d: {**d, "best_genes": None}, "field 'best_genes' must be a gene vector after 2"),
    (lambda d: {**d, "consequents": d["consequents"][:-1]}, "field 'consequents' must be a list"),
    (lambda d: {**d, "stale": 7}, "field 'stale' must be an integer in [0, 2]"),
    (lambda d: {**d, "best_fitness": "high"}, "field 'best_fitness' must be a finite number or"),
    (lambda d: {**d, "stop_reason": "bored"}, "field 'stop_reason' must be one of"),
    (lambda d: {**d, "rows": [d["rows"][1], d["rows"][0]]}, "field 'rows[0]' must be a log row"),
    (lambda d: {**d, "archive": [{**d["archive"][0], "count": 0}]}, "'archive[0].count' must be an integer"),
    (lambda d: {**d, "optimizer": {**d["optimizer"], "generation": 5}}, "'optimizer.generation'"),
    # Fields of the right type that do not agree (the issue-29 cases first).
    (lambda d: {**d, "best_genes": _not_a_partition(d["best_genes"])},
     "field 'best_genes' is not a valid actor of the template: input 'theta' is not a valid"),
    (lambda d: {**d, "initial_best_genes": _not_a_partition(d["initial_best_genes"])},
     "field 'initial_best_genes' is not a valid actor of the template"),
    (lambda d: {**d, "archive": [{**d["archive"][0], "genes": _not_a_partition(
        d["archive"][0]["genes"])}, *d["archive"][1:]]},
     "field 'archive[0].genes' is not a valid actor of the template"),
    (_drop_row_field, "field 'rows[1].best_fitness' is missing"),
    (_archive_sum, "field 'archive["),
    (lambda d: {**d, "env_steps": 10**40}, "field 'env_steps' must be the last log row's env_steps"),
    (lambda d: {**d, "env_steps": d["env_steps"] + 1}, "must be the last log row's env_steps"),
    (lambda d: {**d, "best_fitness": 1e300}, "field 'best_fitness' must be the last log row's"),
    (lambda d: {**d, "record_fitness": 1e9}, "field 'record_fitness' must be the highest"),
    (lambda d: {**d, "wall_time": 0.0}, "field 'wall_time' must be the last log row's wall_time"),
    (lambda d: {**d, "rows": [d["rows"][0], {**d["rows"][1], "success_rate": 5.0}]},
     "field 'rows[1].success_rate' must be a finite number in [0, 1]"),
    (lambda d: {**d, "rows": [{**d["rows"][0], "env_steps": 0}, d["rows"][1]]},
     "field 'rows[0].env_steps' must be an integer in [3, 600]"),
    (lambda d: {**d, "archive": [{**d["archive"][0], "count": 99}, *d["archive"][1:]]},
     "field 'archive[0].count' must be at most the 2 generation(s) run"),
    (lambda d: {**d, "archive": [*d["archive"], d["archive"][0]]}, "repeats archive[0]"),
    (_other_settings, "field 'optimizer.settings' is not that of the optimiser this config builds"),
    (lambda d: {**d, "optimizer": {**d["optimizer"], "kind": "cmaes"}},
     "field 'optimizer.kind' must be the config's optimizer 'ga'"),
    (lambda d: {**d, "secret": 1}, "field 'secret' is not a field of a checkpoint"),
]  # fmt: skip


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    run_dir = tmp_path_factory.mktemp("ckpt") / "run"
    train(LearnerConfig(generations=2, seed=0, **TINY), run_dir)
    return run_dir


def snapshot(run_dir: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(run_dir.iterdir())}


@pytest.mark.parametrize(("corrupt", "message"), CORRUPTIONS)
def test_each_bad_field_is_named_and_nothing_is_overwritten(
    finished_run: Path, tmp_path: Path, corrupt: Any, message: str
) -> None:
    run_dir = tmp_path / "run"
    shutil.copytree(finished_run, run_dir)
    path = run_dir / "checkpoint.json"
    path.write_text(json.dumps(with_checksum(corrupt(json.loads(path.read_text())))))
    before = snapshot(run_dir)
    with pytest.raises(CheckpointError) as caught:
        train(LearnerConfig(generations=3, seed=0, **TINY), run_dir, resume=True)
    assert str(path) in str(caught.value) and message in str(caught.value)
    assert "\n" not in str(caught.value)
    assert snapshot(run_dir) == before


def _written(text: str) -> Any:
    return lambda path: path.write_text(text)


@pytest.mark.parametrize(
    ("damage", "message"),
    [
        (lambda p: p.write_text(p.read_text().replace('"env_steps": ', '"env_steps": 1 + ', 1)),
         "the file is not valid JSON"),
        (_written("[" * 100_000 + "]" * 100_000), "the file nests deeper than 32 levels"),
        (lambda p: p.write_text(p.read_text().rstrip()[:-1] + ', "env_steps": 10000}'),
         "the file has the key 'env_steps' twice in one object"),
        (lambda p: (p.unlink(), os.mkfifo(p)), "the file is a FIFO, not a file"),
        (lambda p: p.write_bytes(b"\x89PNG\r\n\x1a\n\xff\x00"), "the file is not UTF-8 text"),
        # A plausible edit that keeps the old checksum: the checksum refuses it.
        (lambda p: p.write_text(p.read_text().replace('"stop_reason": "generations"',
                                                      '"stop_reason": "patience"')),
         "field 'checksum' does not match the file's content"),
    ],
)  # fmt: skip
def test_damaged_or_edited_files_are_refused_and_nothing_is_written(
    finished_run: Path, tmp_path: Path, damage: Any, message: str
) -> None:
    run_dir = tmp_path / "run"
    shutil.copytree(finished_run, run_dir)
    path = run_dir / "checkpoint.json"
    damage(path)
    before = {p.name: p.read_bytes() for p in run_dir.iterdir() if p.is_file()}
    with pytest.raises(CheckpointError) as caught:
        train(LearnerConfig(generations=3, seed=0, **TINY), run_dir, resume=True)
    assert str(path) in str(caught.value) and message in str(caught.value), caught.value
    assert {p.name: p.read_bytes() for p in run_dir.iterdir() if p.is_file()} == before


def test_the_command_refuses_in_one_line_and_every_later_resume_too(
    finished_run: Path, tmp_path: Path
) -> None:
    """The issue's case through ``python -m fuzzy_agent``: genes that are no partition."""
    run_dir = tmp_path / "run"
    shutil.copytree(finished_run, run_dir)
    path = run_dir / "checkpoint.json"
    data = json.loads(path.read_text())
    path.write_text(json.dumps(with_checksum({**data, "best_genes": _not_a_partition(
        data["best_genes"])})))  # fmt: skip
    before = snapshot(run_dir)
    command = [sys.executable, "-m", "fuzzy_agent", "train", "--generations", "3", "--seed", "0",
               "--population", "3", "--trials", "1", "--budget-steps", "None", "--init",
               "handcrafted", "--final-candidates", "0", "--no-progress", "--run-dir",
               str(run_dir), "--resume"]  # fmt: skip
    for _ in range(2):
        done = subprocess.run(command, capture_output=True, text=True, timeout=300)
        assert done.returncode == 2 and "Traceback" not in done.stderr
        assert done.stderr.count("\n") == 1 and f"checkpoint {path} is corrupted: field " \
            "'best_genes' is not a valid actor" in done.stderr  # fmt: skip
        assert snapshot(run_dir) == before


def test_the_untouched_checkpoint_resumes(finished_run: Path, tmp_path: Path) -> None:
    shutil.copytree(finished_run, tmp_path / "run")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a checkpoint with its checksum: no warning
        result = train(LearnerConfig(generations=3, seed=0, **TINY), tmp_path / "run", resume=True)
    assert result.generations == 3


def test_a_checkpoint_written_before_checksums_resumes_with_a_warning(
    finished_run: Path, tmp_path: Path
) -> None:
    run_dir = tmp_path / "run"
    shutil.copytree(finished_run, run_dir)
    path = run_dir / "checkpoint.json"
    data = json.loads(path.read_text())
    del data["checksum"]
    path.write_text(json.dumps(data))
    with pytest.warns(UnverifiedCheckpointWarning, match="has no checksum"):
        resumed = train(LearnerConfig(generations=3, seed=0, **TINY), run_dir, resume=True)
    straight = train(LearnerConfig(generations=3, seed=0, **TINY), tmp_path / "straight")
    assert resumed.best_actor == straight.best_actor and resumed.rows[-1]["env_steps"] == (
        straight.rows[-1]["env_steps"])  # fmt: skip
    assert "checksum" in json.loads(path.read_text())  # rewritten with one
