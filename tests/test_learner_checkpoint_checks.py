"""A corrupted checkpoint is refused field by field before ``--resume`` touches any file."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

import pytest

from fuzzy_agent.learner import CheckpointError, LearnerConfig, train

TINY = {"population": 3, "trials": 1, "budget_steps": None, "init": "handcrafted"}
NAN = float("nan")


def _genes_with_nan(data: dict[str, Any]) -> dict[str, Any]:
    return {**data, "best_genes": [NAN, *data["best_genes"][1:]]}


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
    (lambda d: {**d, "archive": [{**d["archive"][0], "count": 0}]}, "'count' must be an integer"),
    (lambda d: {**d, "optimizer": {**d["optimizer"], "generation": 5}}, "'optimizer.generation'"),
]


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
    path.write_text(json.dumps(corrupt(json.loads(path.read_text()))))
    before = snapshot(run_dir)
    with pytest.raises(CheckpointError) as caught:
        train(LearnerConfig(generations=3, seed=0, **TINY), run_dir, resume=True)
    assert str(path) in str(caught.value) and message in str(caught.value)
    assert snapshot(run_dir) == before


def test_the_untouched_checkpoint_resumes(finished_run: Path, tmp_path: Path) -> None:
    shutil.copytree(finished_run, tmp_path / "run")
    result = train(LearnerConfig(generations=3, seed=0, **TINY), tmp_path / "run", resume=True)
    assert result.generations == 3
