"""Results files (Hugging Face style) and their validation (course.results)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from course.evaluation import evaluate_locked, seeds_hash
from course.results import (
    RESULTS_FORMAT,
    env_version,
    load_results,
    make_results,
    results_problems,
    write_results,
)
from envs.evaluation import EpisodeResult, EvaluationResult
from fuzzy_agent import as_policy, handcrafted_actor


def _result() -> EvaluationResult:
    return EvaluationResult(
        (
            EpisodeResult(
                seed=1,
                success=True,
                commands_to_ball=10,
                length=10,
                episode_return=30.0,
                fell=False,
            ),
            EpisodeResult(
                seed=2,
                success=False,
                commands_to_ball=None,
                length=200,
                episode_return=10.0,
                fell=True,
            ),
        )
    )


def test_record_holds_the_figures_and_the_provenance(tmp_path: Path) -> None:
    record = make_results(_result(), name="alice", seeds_sha256=seeds_hash([1, 2]), assignment="a1")
    assert results_problems(record) == []
    assert (record["mean_reward"], record["std_reward"]) == (20.0, 10.0)
    assert (record["success_rate"], record["mean_commands"], record["falls"]) == (0.5, 10.0, 1)
    assert record["env_id"] == "AiboApproachBall-v0" and record["env_version"] == env_version() == 0
    assert record["package"] == "aibo-approach-ball" and record["deterministic"] is True
    path = write_results(record, tmp_path / "r.json")
    assert load_results(path) == record


def test_a_real_evaluation_round_trips(tmp_path: Path) -> None:
    seeds = [1_000_000, 1_000_001]
    result = evaluate_locked(as_policy(handcrafted_actor()), seeds, verbose=False)
    record = make_results(result, name="handcrafted", seeds_sha256=seeds_hash(seeds))
    assert record["n_evaluation_episodes"] == 2 and record["assignment"] is None
    assert (
        load_results(write_results(record, tmp_path / "r.json"))["success_rate"]
        == result.success_rate
    )


def test_no_success_gives_null_commands() -> None:
    failed = EvaluationResult(_result().episodes[1:])
    record = make_results(failed, name="x", seeds_sha256="0" * 64)
    assert record["mean_commands"] is None and results_problems(record) == []


@pytest.mark.parametrize(
    ("change", "problem"),
    [
        ({"format": "other"}, f"'format' must be {RESULTS_FORMAT!r}"),
        ({"version": 2}, "'version' 2 is not supported"),
        ({"success_rate": 1.5}, "'success_rate' must be in [0, 1]"),
        ({"n_evaluation_episodes": True}, "'n_evaluation_episodes' must be int"),
        ({"mean_reward": "high"}, "'mean_reward' must be int or float"),
        ({"seeds_sha256": "abc"}, "must be 64 hex digits"),
        ({"mean_commands": "x"}, "'mean_commands' must be int or float or null"),
    ],
)
def test_bad_records_are_explained(change: dict[str, object], problem: str, tmp_path: Path) -> None:
    record = {**make_results(_result(), name="x", seeds_sha256="0" * 64), **change}
    assert any(problem in p for p in results_problems(record)), results_problems(record)
    with pytest.raises(ValueError, match="not a valid results record"):
        write_results(record, tmp_path / "bad.json")
    assert not (tmp_path / "bad.json").exists()
    (tmp_path / "bad.json").write_text(json.dumps(record))
    with pytest.raises(ValueError, match="bad.json: not a valid results file"):
        load_results(tmp_path / "bad.json")


def test_missing_keys_and_non_objects() -> None:
    assert results_problems({"score": 1}) == [
        "'format' must be 'aibo-approach-ball.results', got None"
    ]
    assert results_problems([1]) == ["a results file holds one JSON object, got list"]
    record = make_results(_result(), name="x", seeds_sha256="0" * 64)
    del record["env_version"]
    assert results_problems(record) == ["missing key 'env_version'"]
