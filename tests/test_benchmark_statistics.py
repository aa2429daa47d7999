"""The comparison's statistics against hand-computed cases: paired bootstrap and rliable."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from baselines.harness import aggregates as ag
from baselines.harness.paired import (
    EpisodeMatrix,
    compare_all,
    compare_paired,
    episode_matrices,
    mean_interval,
)

REPO = Path(__file__).resolve().parents[1]


def matrix(name: str, commands: list[list[float | None]]) -> EpisodeMatrix:
    """Runs x episodes; None is a failure (counted as 200 commands)."""
    values = np.array([[200.0 if c is None else c for c in run] for run in commands])
    success = np.array([[0.0 if c is None else 1.0 for c in run] for run in commands])
    return EpisodeMatrix(name, tuple(range(len(commands))), tuple(range(len(commands[0]))),
                         values, success)  # fmt: skip


REFERENCE = matrix("ref", [[20, 30, 25, 25, 40, 22]])


def test_a_known_difference_is_recovered_with_its_hand_computed_interval() -> None:
    # Run 0 is 2 commands slower on every episode, run 1 is 4 slower: the difference is 3,
    # and a resample of the two runs has a mean of 2 (both run 0, p = 1/4), 3 or 4 (p = 1/4),
    # whatever the episodes drawn (each run's difference is the same on every episode).
    agent = matrix("agent", [[c + 2 for c in REFERENCE.commands[0]],
                             [c + 4 for c in REFERENCE.commands[0]]])  # fmt: skip
    result = compare_paired(agent, REFERENCE)
    assert result.commands.value == pytest.approx(3.0)
    assert (result.commands.low, result.commands.high) == (pytest.approx(2.0), pytest.approx(4.0))
    assert result.verdict == "slower" and result.success.value == 0.0
    assert result.p_faster.value == 0.0 and result.ties == 0.0
    assert result.runs == 2 and result.reference_runs == 1 and result.episodes == 6


def test_swapping_agents_flips_the_sign() -> None:
    a = matrix("a", [[18, 33, 25, 20, 41, 22]])
    b = matrix("b", [[20, 30, 25, 25, 40, 30]])
    ab, ba = compare_paired(a, b), compare_paired(b, a)
    # One run each: only the episodes are resampled, the same draws both ways: exact.
    assert ab.commands.value == pytest.approx(-ba.commands.value) == pytest.approx(-11 / 6)
    assert ab.commands.low == pytest.approx(-ba.commands.high)
    assert ab.commands.high == pytest.approx(-ba.commands.low)
    assert ab.p_faster.value == pytest.approx(1 - ba.p_faster.value)
    # Several runs: the draws land on other runs, so the mirror holds to bootstrap noise.
    rng = np.random.default_rng(3)
    many_a = matrix("a", (rng.integers(18, 40, (4, 30))).tolist())
    many_b = matrix("b", (rng.integers(15, 35, (3, 30))).tolist())
    ab, ba = compare_paired(many_a, many_b), compare_paired(many_b, many_a)
    assert ab.commands.value == pytest.approx(-ba.commands.value)
    assert ab.commands.low == pytest.approx(-ba.commands.high, abs=0.25)
    assert ab.verdict == "slower" and ba.verdict == "faster"


def test_identical_agents_give_an_interval_around_zero() -> None:
    twin = matrix("twin", [list(REFERENCE.commands[0])])
    result = compare_paired(twin, REFERENCE)
    assert (result.commands.value, result.commands.low, result.commands.high) == (0.0, 0.0, 0.0)
    assert result.verdict == "not resolved" and result.ties == 1.0
    assert result.p_faster.value == 0.5
    noisy = np.random.default_rng(0).normal(25, 5, (5, 200))
    same = compare_paired(EpisodeMatrix("x", tuple(range(5)), tuple(range(200)), noisy,
                                        np.ones_like(noisy)),
                          EpisodeMatrix("y", tuple(range(5)), tuple(range(200)), noisy.copy(),
                                        np.ones_like(noisy)))  # fmt: skip
    assert same.commands.value == 0.0 and same.commands.low < 0 < same.commands.high
    assert same.verdict == "not resolved"


def test_p_faster_ties_and_failures_by_hand() -> None:
    reference = matrix("ref", [[10, 20, 30, 40]])
    agent = matrix("agent", [[5, 25, 30, None]])  # faster, slower, tie, a failure (200)
    result = compare_paired(agent, reference)
    assert result.p_faster.value == pytest.approx((1 + 0 + 0.5 + 0) / 4)
    assert result.ties == pytest.approx(1 / 4)
    assert result.commands.value == pytest.approx((-5 + 5 + 0 + 160) / 4)
    assert result.success.value == pytest.approx(-1 / 4)


def test_pairing_uses_only_the_episodes_both_played() -> None:
    reference = EpisodeMatrix("ref", (0,), (1, 2, 3, 4), np.array([[10.0, 20, 30, 40]]),
                              np.ones((1, 4)))  # fmt: skip
    agent = EpisodeMatrix("a", (0,), (3, 4, 5), np.array([[31.0, 41, 99]]), np.ones((1, 3)))
    result = compare_paired(agent, reference)
    assert result.episodes == 2 and result.commands.value == pytest.approx(1.0)
    with pytest.raises(ValueError, match="share no held-out episode"):
        compare_paired(EpisodeMatrix("b", (0,), (9,), np.ones((1, 1)), np.ones((1, 1))), reference)
    with pytest.raises(KeyError, match="reference 'nobody'"):
        compare_all({"a": agent}, "nobody")


def test_episode_matrices_from_csv_rows() -> None:
    rows = [
        {"agent": "a", "run_seed": r, "seed": s, "success": str(s != 2), "commands_to_ball":
         "" if s == 2 else 10 + r + s} for r in (1, 0) for s in (3, 2, 1)
    ]  # fmt: skip
    m = episode_matrices(rows)["a"]
    assert m.run_seeds == (0, 1) and m.episode_seeds == (1, 2, 3)
    np.testing.assert_array_equal(m.commands, [[11, 200, 13], [12, 200, 14]])
    np.testing.assert_array_equal(m.success, [[1, 0, 1], [1, 0, 1]])
    with pytest.raises(ValueError, match="twice"):
        episode_matrices(rows + rows[:1])


def test_the_published_full_preset_reproduces_the_issues_hand_computation() -> None:
    # Issue 25 paired docs/results/full_mujoco/episodes.csv (then docs/results/full) by hand: PPO +0.29 (-0.49 to +0.88),
    # the fuzzy GA +0.15 (-0.02 to +0.33), the search oracle -2.90 (-3.66 to -2.15).
    with (REPO / "docs" / "results" / "full_mujoco" / "episodes.csv").open(newline="") as stream:
        matrices = episode_matrices(list(csv.DictReader(stream)))
    found = {c.agent: c for c in compare_all(matrices, "handcrafted")}
    for agent, value, low, high in (("ppo", 0.29, -0.49, 0.88), ("fuzzy_ga_speed", 0.15, -0.02, 0.33),
                                    ("oracle_search", -2.90, -3.66, -2.15)):  # fmt: skip
        c = found[agent].commands
        assert c.value == pytest.approx(value, abs=0.005)
        assert c.low == pytest.approx(low, abs=0.06) and c.high == pytest.approx(high, abs=0.06)
    assert found["ppo"].verdict == "not resolved" and found["oracle_search"].verdict == "faster"


def test_mean_interval_over_runs_and_episodes() -> None:
    constant = matrix("c", [[30] * 5, [30] * 5])
    assert mean_interval(constant).low == mean_interval(constant).high == 30.0
    spread = matrix("s", [[20, 40, 20, 40, 30, 30]])
    interval = mean_interval(spread)
    assert interval.value == 30.0 and 20 < interval.low < 30 < interval.high < 40


def test_normalised_score_is_zero_for_random_and_one_for_the_privileged_reference() -> None:
    by_task = {"t": {"random": matrix("random", [[None, None], [None, 180]]),
                     "privileged_bearing": matrix("privileged_bearing", [[20, 20]]),
                     "x": matrix("x", [[105, 105]])}}  # fmt: skip
    scale = ag.score_scale("t", by_task["t"])
    assert scale is not None
    assert (scale.random_commands, scale.top_commands) == (195.0, 20.0)
    np.testing.assert_allclose(scale.score(np.array([195.0, 20.0, 107.5])), [0.0, 1.0, 0.5])
    scores = ag.normalised_scores(by_task, {"t": scale}, ["random", "x", "privileged_bearing"])
    np.testing.assert_allclose(scores.run_scores["random"].mean(), 0.0, atol=1e-12)
    np.testing.assert_allclose(scores.run_scores["x"], [[0.5142857142857142]])
    assert scores.episode_scores["random"].shape == (2, 1, 2)
    assert ag.score_scale("t", {"x": by_task["t"]["x"]}) is None
    with pytest.raises(ValueError, match="must exceed"):
        ag.ScoreScale("t", 20.0, 30.0)


def test_aggregate_metrics_are_rliables_and_deterministic() -> None:
    from rliable import metrics
    from scipy.stats import trim_mean

    rng = np.random.default_rng(1)
    runs = {"a": rng.uniform(0.5, 1.0, (5, 3)), "b": rng.uniform(0.0, 0.6, (4, 3))}
    state = np.random.get_state()  # noqa: NPY002  (rliable draws from it)
    first = ag.aggregate_metrics(runs, reps=300)
    assert np.array_equal(np.random.get_state()[1], state[1])  # noqa: NPY002  (restored)
    again = ag.aggregate_metrics(runs, reps=300)
    assert first == again
    iqm = first["a"]["iqm"]
    assert iqm.value == pytest.approx(trim_mean(runs["a"], 0.25, axis=None))
    assert iqm.value == pytest.approx(metrics.aggregate_iqm(runs["a"]))
    assert iqm.low <= iqm.value <= iqm.high
    gap = first["b"]["optimality_gap"]
    assert gap.value == pytest.approx(metrics.aggregate_optimality_gap(runs["b"]))
    assert not ag.overlapping(first["a"]["mean"], first["b"]["mean"])


def test_probability_of_improvement_matches_rliables_statistic() -> None:
    from rliable import metrics

    rng = np.random.default_rng(2)
    runs = {"a": rng.integers(0, 4, (5, 2)).astype(float),  # ties between agents too
            "b": rng.integers(0, 4, (3, 2)).astype(float), "fixed": np.full((1, 2), 2.0)}  # fmt: skip
    found = ag.probabilities_of_improvement(runs, reps=500)
    for (x, y), value in found.items():
        assert value.value == pytest.approx(metrics.probability_of_improvement(runs[x], runs[y]))
        assert value.low <= value.value <= value.high
        assert found[(y, x)].value == pytest.approx(1 - value.value)
    assert found[("a", "fixed")].has_interval


def test_performance_profile_and_sample_efficiency_by_hand() -> None:
    episodes = {"a": np.array([[[0.0, 0.5, 1.0, 1.0]]])}
    profile = ag.performance_profiles(episodes, taus=np.array([-0.5, 0.25, 0.75, 1.5]), reps=50)
    np.testing.assert_allclose(profile["a"].fraction, [1.0, 0.75, 0.5, 0.0])
    scale = ag.ScoreScale("t", 200.0, 20.0)
    run = [{"env_steps": 0.0, "success_rate": 0.0, "mean_commands_to_ball": float("nan")},
           {"env_steps": 1000.0, "success_rate": 1.0, "mean_commands_to_ball": 20.0}]  # fmt: skip
    curves = ag.sample_efficiency({"a": {"t": [run, run]}}, {"t": scale}, points=3, reps=50)
    np.testing.assert_allclose(curves["a"].steps, [0, 500, 1000])
    np.testing.assert_allclose(curves["a"].iqm, [0.0, 0.5, 1.0])
    assert ag.curve_commands(0.5, 30.0) == 115.0 and ag.curve_commands(0.0, float("nan")) == 200.0
