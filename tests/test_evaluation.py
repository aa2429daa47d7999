"""The evaluation protocol's figures: each one against a hand count or a manual loop."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import envs
from aibo_common import spec
from envs.evaluation import (
    EVAL_SEED_BASE,
    EpisodeResult,
    EvaluationResult,
    evaluate_policy,
    evaluation_seeds,
    mean_commands_with_failures,
    run_episode,
    training_seed,
)
from envs.scripted import greedy_policy

GREEDY_SEEDS = (102, 103)
"""Seeds from which the greedy policy reaches the ball (in 22 and 17 commands)."""


def manual_episode(seed: int, policy=greedy_policy, **kwargs: object) -> dict:  # noqa: ANN001
    """One episode by hand: every reward summed, the terminal one included."""
    env = gym.make(envs.ENV_ID, **kwargs)
    obs, _ = env.reset(seed=seed)
    rewards = []
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        rewards.append(float(reward))
        if terminated or truncated:
            break
    env.close()
    return {"rewards": rewards, "info": info, "terminated": terminated}


def test_evaluate_policy_reports_what_a_manual_loop_measures() -> None:
    result = evaluate_policy(greedy_policy, seeds=GREEDY_SEEDS)
    assert [e.seed for e in result.episodes] == list(GREEDY_SEEDS)
    for episode in result.episodes:
        manual = manual_episode(episode.seed)
        rewards, info = manual["rewards"], manual["info"]
        assert manual["terminated"] and info["is_success"]
        assert episode.success and not episode.fell
        assert episode.length == len(rewards) == info["commands"]
        assert episode.commands_to_ball == info["commands_to_success"] == len(rewards)
        assert episode.episode_return == pytest.approx(sum(rewards), rel=1e-12)
        # The last step's absorbing value is most of the return: dropping it shows.
        assert rewards[-1] > 0.5 * sum(rewards)
    assert result.success_rate == 1.0 and result.falls == 0
    assert result.mean_commands_to_ball == np.mean([e.length for e in result.episodes])


def test_evaluation_counts_falls_and_failures() -> None:
    # fall_tilt so small that the first command is a fall: every episode fails at once.
    result = evaluate_policy(greedy_policy, seeds=(1, 2), env_kwargs={"fall_tilt": 0.01})
    assert result.falls == 2 and result.success_rate == 0.0
    for episode in result.episodes:
        assert episode.fell and not episode.success and episode.commands_to_ball is None
        assert episode.length == 1
        assert episode.episode_return == sum(
            manual_episode(episode.seed, fall_tilt=0.01)["rewards"]
        )
    assert math.isnan(result.mean_commands_to_ball) and math.isnan(result.std_commands_to_ball)


def test_a_truncated_episode_is_neither_a_success_nor_a_fall() -> None:
    env = gym.make(envs.ENV_ID, max_episode_steps=3)
    episode = run_episode(env, lambda obs: spec.LEFT_TURN, seed=1)  # ball out of sight
    assert episode == EpisodeResult(
        seed=1, success=False, commands_to_ball=None, length=3, episode_return=0.0, fell=False
    )


def test_success_in_a_continuing_episode_counts_its_first_command() -> None:
    # "continue": the episode runs on past the ball, the commands to it stay the first.
    result = evaluate_policy(
        greedy_policy, seeds=(102,), env_kwargs={"episode_ending": "continue",
                                                 "max_episode_steps": 25}
    )  # fmt: skip
    (episode,) = result.episodes
    assert episode.success and episode.length == 25 and episode.commands_to_ball == 10


HAND_MADE = (
    EpisodeResult(seed=1, success=True, commands_to_ball=10, length=10, episode_return=30.0, fell=False),
    EpisodeResult(seed=2, success=False, commands_to_ball=None, length=4, episode_return=0.5, fell=True),
    EpisodeResult(seed=3, success=True, commands_to_ball=20, length=20, episode_return=40.0, fell=False),
    EpisodeResult(seed=4, success=False, commands_to_ball=None, length=200, episode_return=1.5, fell=False),
)  # fmt: skip


def test_evaluation_result_figures_on_hand_made_episodes() -> None:
    result = EvaluationResult(HAND_MADE)
    assert result.success_rate == 0.5
    np.testing.assert_array_equal(result.commands_to_ball, [10.0, 20.0])
    assert result.mean_commands_to_ball == 15.0
    assert result.std_commands_to_ball == 5.0  # population standard deviation
    assert result.mean_return == 18.0
    assert result.falls == 1
    assert result.summary() == {
        "episodes": 4.0, "success_rate": 0.5, "mean_commands_to_ball": 15.0,
        "std_commands_to_ball": 5.0, "mean_return": 18.0, "falls": 1.0,
    }  # fmt: skip
    records = result.to_records()
    assert records[1] == {
        "seed": 2, "success": False, "commands_to_ball": None, "length": 4,
        "episode_return": 0.5, "fell": True,
    }  # fmt: skip
    assert [r["seed"] for r in records] == [1, 2, 3, 4]


def test_a_success_at_reset_takes_zero_commands() -> None:
    # Seed 11 starts with the ball in sight (70 px): with a 1-pixel goal it is reached at once.
    result = evaluate_policy(greedy_policy, seeds=(11,), env_kwargs={"goal_ball_pixels": 1})
    (episode,) = result.episodes
    assert episode.success and episode.commands_to_ball == 0 and episode.length == 1
    assert result.mean_commands_to_ball == 0.0


def test_evaluation_seeds_are_the_held_out_ones() -> None:
    assert evaluation_seeds(1) == [spec.EVAL_SEED_BASE]
    assert evaluation_seeds(3) == [
        spec.EVAL_SEED_BASE,
        spec.EVAL_SEED_BASE + 1,
        spec.EVAL_SEED_BASE + 2,
    ]
    assert len(evaluation_seeds()) == spec.EVAL_EPISODES
    with pytest.raises(ValueError, match="n_episodes must be >= 1, got 0"):
        evaluation_seeds(0)


def test_evaluate_policy_uses_the_held_out_seeds_by_default() -> None:
    result = evaluate_policy(lambda obs: spec.LEFT_TURN, n_episodes=2,
                             env_kwargs={"max_episode_steps": 1})  # fmt: skip
    assert [e.seed for e in result.episodes] == evaluation_seeds(2)
    assert [e.length for e in result.episodes] == [1, 1]


def test_mean_commands_with_failures_counts_a_failure_as_the_episode_limit() -> None:
    assert spec.MAX_EPISODE_STEPS == 200
    assert mean_commands_with_failures([20, None, 31]) == (20 + 200 + 31) / 3
    assert mean_commands_with_failures([25]) == 25.0
    assert mean_commands_with_failures([None, None]) == 200.0


def test_training_seeds_are_below_the_held_out_seeds_and_fixed_by_seed_and_key() -> None:
    draws = [training_seed(7, 3, k) for k in range(200)]
    assert all(0 <= s < EVAL_SEED_BASE for s in draws)
    assert draws == [training_seed(7, 3, k) for k in range(200)]
    assert len(set(draws)) == 200  # 200 draws from a million: no repeat for this seed
    assert training_seed(7, 3, 0) != training_seed(8, 3, 0) != training_seed(8, 2, 0)
    # The documented draw: the sequence's first 64-bit word, modulo EVAL_SEED_BASE, exactly
    # (13998879582043975642 for seed 7 and key (3, 0): a 32-bit word would give another).
    assert training_seed(7, 3, 0) == 13998879582043975642 % EVAL_SEED_BASE
