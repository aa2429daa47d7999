"""The locked evaluation env and the grader's seeds (course.evaluation)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from course.evaluation import (
    SEEDS_ENV_VAR,
    LockedEnvError,
    LockedEvaluationEnv,
    evaluate_locked,
    grader_seeds,
    parse_seeds,
    public_seeds,
    seeds_hash,
)
from envs.evaluation import evaluate_policy, evaluation_seeds
from fuzzy_agent import as_policy, handcrafted_actor


@pytest.fixture
def locked() -> LockedEvaluationEnv:
    env = LockedEvaluationEnv([11, 12], verbose=False)
    yield env
    env.close()


def test_reseeding_is_refused(locked: LockedEvaluationEnv) -> None:
    with pytest.raises(LockedEnvError, match=r"reset\(seed=3\) \(reseeding\) is refused"):
        locked.reset(seed=3)
    with pytest.raises(LockedEnvError, match="options"):
        locked.reset(options={"ball_xy": (1.0, 0.0)})


@pytest.mark.parametrize("attribute", ["unwrapped", "env"])
def test_unwrapping_is_refused(locked: LockedEvaluationEnv, attribute: str) -> None:
    with pytest.raises(LockedEnvError, match=f"access to .{attribute} is refused"):
        getattr(locked, attribute)


def test_fixed_number_of_episodes_then_refused(locked: LockedEvaluationEnv) -> None:
    with pytest.raises(LockedEnvError, match="call reset"):
        locked.step(0)
    observation, _ = locked.reset()
    with pytest.raises(LockedEnvError, match="still running"):
        locked.reset()
    policy = as_policy(handcrafted_actor())
    for episode in range(2):
        if episode:
            observation, _ = locked.reset()
        while True:
            observation, _, terminated, truncated, _ = locked.step(policy(observation))
            if terminated or truncated:
                break
    assert locked.done and [e.seed for e in locked.results.episodes] == [11, 12]
    with pytest.raises(LockedEnvError, match="all 2 evaluation episodes are done"):
        locked.reset()


def test_locked_evaluation_matches_the_shared_protocol_and_prints_summary(
    capsys: pytest.CaptureFixture[str],
) -> None:
    policy = as_policy(handcrafted_actor())
    seeds = evaluation_seeds(3)
    locked = evaluate_locked(policy, seeds)
    assert locked == evaluate_policy(policy, seeds=seeds)
    printed = capsys.readouterr().out
    returns = [e.episode_return for e in locked.episodes]
    assert (
        f"Evaluation of 3 episodes: mean return {np.mean(returns):.2f} +- {np.std(returns):.2f}"
        in printed
    )
    assert f"success {100 * locked.success_rate:.1f} %" in printed


def test_grader_seeds_default_to_the_public_held_out_seeds(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(SEEDS_ENV_VAR, raising=False)
    assert grader_seeds(4) == public_seeds(4) == evaluation_seeds(4)


def test_grader_seeds_from_variable_file_and_argument(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.setenv(SEEDS_ENV_VAR, "5, 9 13")
    assert grader_seeds(2) == [5, 9]
    seed_file = tmp_path / "seeds.txt"
    seed_file.write_text("# private\n21\n22, 23\n")
    monkeypatch.setenv(SEEDS_ENV_VAR, str(seed_file))
    assert grader_seeds(3) == [21, 22, 23]
    other = tmp_path / "other.txt"
    other.write_text("7 8")
    assert grader_seeds(2, other) == [7, 8]  # an explicit file wins over the variable
    with pytest.raises(ValueError, match="3 episodes need 3 seeds, the set has 2"):
        grader_seeds(3, other)


def test_bad_seeds_are_named(monkeypatch: pytest.MonkeyPatch) -> None:
    with pytest.raises(ValueError, match="'x1' is not a seed"):
        parse_seeds("1 x1")
    with pytest.raises(ValueError, match=r"repeated: \[4\]"):
        parse_seeds("4,4")
    with pytest.raises(ValueError, match="no seeds"):
        parse_seeds("# nothing")
    monkeypatch.setenv(SEEDS_ENV_VAR, "/no/such/seeds.txt")
    with pytest.raises(FileNotFoundError, match="neither seeds nor a seed file"):
        grader_seeds(1)


def test_seeds_hash_names_the_set_and_its_order() -> None:
    assert seeds_hash([1, 2]) == seeds_hash((1, 2))
    assert seeds_hash([1, 2]) != seeds_hash([2, 1]) != seeds_hash([1, 2, 3])
    assert len(seeds_hash([1])) == 64
