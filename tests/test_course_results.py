"""Results files (Hugging Face style) and their validation (course.results)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from course.evaluation import evaluate_locked, seeds_hash
from course.results import (
    RESULTS_FORMAT,
    env_version,
    load_results,
    make_results,
    results_problems,
    write_results,
)
from course.signing import verify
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
        ({"version": 1}, "'version' 1 is not supported"),
        ({"success_rate": 1.5}, "'success_rate' must be in [0, 1]"),
        ({"success_rate": 0.3}, "'success_rate' 0.3 is not a whole number of 2 episodes"),
        ({"n_evaluation_episodes": True}, "'n_evaluation_episodes' must be int"),
        ({"n_evaluation_episodes": 0}, "'n_evaluation_episodes' must be in [1, 100000]"),
        ({"mean_reward": "high"}, "'mean_reward' must be int or float"),
        ({"mean_reward": float("inf")}, "'mean_reward' must be finite"),
        ({"mean_commands": float("nan")}, "'mean_commands' must be finite"),
        ({"mean_commands": -3.0}, "'mean_commands' must be in [1, 200]"),
        ({"mean_commands": None}, "must be null exactly when no episode succeeded"),
        ({"std_reward": -1.0}, "'std_reward' must be >= 0"),
        ({"falls": -1}, "'falls' must be in [0, 2]"),
        ({"falls": 3}, "'falls' must be in [0, 2]"),
        ({"seeds_sha256": "abc"}, "must be 64 hex digits"),
        ({"mean_commands": "x"}, "'mean_commands' must be int or float or null"),
        ({"eval_datetime": "yesterday"}, "'eval_datetime' is not an ISO 8601 time"),
        ({"sandbox": "docker"}, "'sandbox' must be one of"),
        ({"env_kwargs": {"x": [1]}}, "'env_kwargs' value of 'x' must be a plain JSON scalar"),
        ({"extra": 1}, "unknown keys ['extra']"),
    ],
)
def test_bad_records_are_explained(change: dict[str, object], problem: str, tmp_path: Path) -> None:
    record = {**make_results(_result(), name="x", seeds_sha256="0" * 64), **change}
    assert any(problem in p for p in results_problems(record)), results_problems(record)
    with pytest.raises(ValueError, match="not a valid results record"):
        write_results(record, tmp_path / "bad.json")
    assert not (tmp_path / "bad.json").exists()
    (tmp_path / "bad.json").write_text(json.dumps(record))  # NaN and inf as JSON's NaN/Infinity
    with pytest.raises(
        ValueError, match=r"bad.json: not (a valid results file|JSON \(NaN|JSON \(Infinity)"
    ):
        load_results(tmp_path / "bad.json")


def test_missing_keys_and_non_objects() -> None:
    assert results_problems({"score": 1}) == [
        "'format' must be 'aibo-approach-ball.results', got None"
    ]
    assert results_problems([1]) == ["a results file holds one JSON object, got list"]
    record = make_results(_result(), name="x", seeds_sha256="0" * 64)
    del record["env_version"]
    assert results_problems(record) == ["missing key 'env_version'"]


def test_unreadable_files_are_one_line_errors(tmp_path: Path) -> None:
    (tmp_path / "dir_results.json").mkdir()
    (tmp_path / "dup.json").write_text('{"format": 1, "format": 2}')
    (tmp_path / "bin.json").write_bytes(b"\xff\xfe")
    (tmp_path / "big.json").write_text(" " * (2**16 + 1))
    for name, message in [
        ("dir_results.json", "not a regular file"),
        ("dup.json", "repeated keys ['format']"),
        ("bin.json", "not UTF-8 text"),
        ("big.json", "more than a results file's"),
        ("missing.json", "cannot be read"),
    ]:
        with pytest.raises(ValueError, match=re.escape(message)) as error:
            load_results(tmp_path / name)
        assert "\n" not in str(error.value) and name in str(error.value)


@settings(
    max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(st.recursive(st.none() | st.booleans() | st.floats() | st.integers() | st.text(),
                    lambda inner: st.lists(inner) | st.dictionaries(st.text(), inner)))  # fmt: skip
def test_fuzzed_json_is_a_valid_record_or_a_one_line_error(tmp_path: Path, value: object) -> None:
    base = make_results(_result(), name="x", seeds_sha256="0" * 64)
    for candidate in (value, {**base, "mean_commands": value}, {**base, "env_kwargs": value}):
        path = tmp_path / "fuzz.json"
        path.write_text(json.dumps(candidate))
        try:
            record = load_results(path)
        except ValueError as error:
            assert "\n" not in str(error)
        else:
            assert results_problems(record) == []


def test_signed_records_verify_and_edits_do_not(tmp_path: Path) -> None:
    key = bytes(32)
    record = make_results(_result(), name="alice", seeds_sha256="0" * 64, key=key)
    assert verify(record, key) and not verify(record, bytes([1] * 32))
    assert not verify({**record, "success_rate": 1.0}, key)
    assert not verify({**record, "signature": None}, key)
    assert load_results(write_results(record, tmp_path / "r.json")) == record
