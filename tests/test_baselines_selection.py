"""Tests of baselines.sb3.selection: the best-snapshot selection on validation episodes."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env

import envs
from aibo_common.spec import EVAL_SEED_BASE, MAX_EPISODE_STEPS
from baselines.sb3 import training as train_module
from baselines.sb3.policy import load_policy, make_policy
from baselines.sb3.selection import (
    KeepBestOnValidation,
    ValidationPoint,
    validation_score,
    validation_seeds,
)
from baselines.sb3.training import make_callbacks
from baselines.sb3.wrappers import ScaleObservation
from envs.evaluation import EpisodeResult, EvaluationResult, evaluation_seeds, run_episodes


def _episode(commands: int | None) -> EpisodeResult:
    length = MAX_EPISODE_STEPS if commands is None else commands
    return EpisodeResult(seed=0, success=commands is not None, commands_to_ball=commands,
                         length=length, episode_return=0.0, fell=False)  # fmt: skip


def test_the_score_counts_a_failure_as_the_episode_limit() -> None:
    result = EvaluationResult((_episode(20), _episode(None), _episode(31)))
    assert MAX_EPISODE_STEPS == 200
    assert validation_score(result) == pytest.approx((20 + 200 + 31) / 3)
    assert validation_score(EvaluationResult((_episode(25),))) == 25.0


def test_validation_seeds_are_training_seeds_distinct_and_fixed_by_the_run_seed() -> None:
    seeds = validation_seeds(7, 40)
    assert len(seeds) == len(set(seeds)) == 40
    assert all(0 <= s < EVAL_SEED_BASE for s in seeds)
    assert not set(seeds) & set(evaluation_seeds(1000))
    assert validation_seeds(7, 40) == seeds
    assert validation_seeds(7, 10) == seeds[:10]  # a longer list extends a shorter one
    assert not set(validation_seeds(8, 40)) & set(seeds)
    # The fuzzy GA's derivation, so the two learners validate alike: seed k is spawn key
    # (3, k), k = 0, 1, 2, ... (none repeats here).
    expected = [np.random.SeedSequence(7, spawn_key=(3, k)).generate_state(1, np.uint64)[0]
                for k in range(5)]  # fmt: skip
    assert seeds[:5] == [int(state) % EVAL_SEED_BASE for state in expected]


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"eval_freq": 0}, ValueError, "^eval_freq must be in 1..inf, got 0$"),
        ({"n_episodes": 0}, ValueError, "^n_episodes must be in 1..inf, got 0$"),
        ({"start_fraction": 1.5}, ValueError, r"^start_fraction must be in \[0, 1\], got 1.5$"),
        ({"start_fraction": -0.1}, ValueError, r"^start_fraction must be in \[0, 1\], got -0.1$"),
        ({"n_episodes": 2.0}, TypeError, "^n_episodes must be an integer, got 2.0 "),
    ],
)
def test_bad_settings_name_the_setting(kwargs: dict[str, float], error: type, message: str) -> None:
    with pytest.raises(error, match=message):
        KeepBestOnValidation(**kwargs)  # type: ignore[arg-type]


def test_the_documented_defaults_and_the_smallest_settings() -> None:
    default = KeepBestOnValidation()
    assert (default.eval_freq, default.n_episodes, default.start_fraction) == (2000, 30, 0.5)
    assert default.seed is None and default.summary() == {
        "chosen_env_steps": None, "validation_env_steps": 0, "seeds": [], "points": []}  # fmt: skip
    smallest = KeepBestOnValidation(eval_freq=1, n_episodes=1, start_fraction=0.0, seed=9)
    assert (smallest.eval_freq, smallest.n_episodes, smallest.seed) == (1, 1, 9)


def test_make_callbacks_reads_the_rl_zoo_forms_and_refuses_other_classes() -> None:
    entry = [{"baselines.sb3.selection.KeepBestOnValidation": {"eval_freq": 500, "n_episodes": 3}}]
    (callback,) = make_callbacks(entry)
    assert isinstance(callback, KeepBestOnValidation)
    assert (callback.eval_freq, callback.n_episodes, callback.start_fraction) == (500, 3, 0.5)
    assert make_callbacks(None) == []
    with pytest.raises(ValueError, match="must be SB3 callbacks"):
        make_callbacks("baselines.sb3.wrappers.ScaleObservation")
    with pytest.raises(ValueError, match="callback entries are dotted class paths"):
        make_callbacks([42])


def _twin_ppo(n_steps: int, seed: int | None, *, env_seed: int | None = None,
              env_kwargs: dict[str, object] | None = None, **ppo_kwargs: object) -> PPO:  # fmt: skip
    """PPO on one scaled kinematic twin (fast), the env seeded ``env_seed`` (default ``seed``)."""
    venv = make_vec_env(envs.KINEMATIC_ENV_ID, n_envs=1, seed=seed if env_seed is None else env_seed,
                        env_kwargs=env_kwargs, wrapper_class=ScaleObservation)  # fmt: skip
    return PPO("MlpPolicy", venv, n_steps=n_steps, batch_size=64, seed=seed, device="cpu",
               **ppo_kwargs)  # type: ignore[arg-type]  # fmt: skip


def _validate_again(model: PPO, seeds: list[int]) -> float:
    env = gym.make(envs.KINEMATIC_ENV_ID)
    result = run_episodes(env, make_policy(model), seeds)
    env.close()
    return validation_score(result)


def test_training_ends_with_the_best_validated_snapshot_not_the_last() -> None:
    # PPO on the twin (fast): 12 rollouts of 256 steps, validated after each one.
    model = _twin_ppo(256, 5, learning_rate=3e-3)
    selection = KeepBestOnValidation(eval_freq=256, n_episodes=6, start_fraction=0.0)
    model.learn(total_timesteps=12 * 256, callback=selection)
    points = selection.points
    assert [p.env_steps for p in points] == [256 * k for k in range(13)]
    assert selection.best is not None
    assert selection.best.score == min(p.score for p in points)
    # The case that matters: a later snapshot was worse, and the model is not the last one.
    assert selection.best.score < points[-1].score
    assert _validate_again(model, selection.summary()["seeds"]) == selection.best.score
    # Every validation episode's env steps are counted.
    assert selection.env_steps == sum(p.validation_env_steps for p in points) >= 6 * len(points)


def test_the_best_is_the_lowest_score_and_a_tie_keeps_the_later_snapshot() -> None:
    selection = KeepBestOnValidation()

    def point(steps: int, score: float) -> ValidationPoint:
        return ValidationPoint(env_steps=steps, score=score, success_rate=1.0,
                               validation_env_steps=10)  # fmt: skip

    assert selection.consider(point(0, 200.0))
    assert selection.consider(point(2000, 31.5))
    assert not selection.consider(point(4000, 40.0))
    assert selection.consider(point(6000, 31.5))  # a tie: the later, trained longer
    assert not selection.consider(point(8000, 31.6))
    assert selection.best == point(6000, 31.5)
    assert len(selection.points) == 5
    assert selection.env_steps == 50
    assert selection.summary()["chosen_env_steps"] == 6000


def test_train_saves_the_selected_snapshot_and_counts_its_steps(tmp_path: Path) -> None:
    entry = yaml.safe_load((Path(train_module.__file__).parent / "ppo.yml").read_text())
    entry[envs.ENV_ID]["callback"] = [
        {
            "baselines.sb3.selection.KeepBestOnValidation": {
                "eval_freq": 512,
                "n_episodes": 2,
                "start_fraction": 0.0,
            }
        }  # fmt: skip
    ]
    conf = tmp_path / "ppo.yml"
    conf.write_text(yaml.safe_dump(entry))
    args = train_module.Args(
        algo="ppo", conf_file=str(conf), timesteps=1024, seed=2, run_dir=str(tmp_path / "run"),
        eval_freq=0, eval_episodes=1, final_eval_episodes=0, tensorboard=False, verbose=0,
    )  # fmt: skip
    result = train_module.train(args)
    info = json.loads((result.run_dir / "run.json").read_text())
    selection = info["selection"]
    assert [p["env_steps"] for p in selection["points"]] == [0, 512, 1024]
    assert result.validation_env_steps == info["validation_env_steps"] > 0
    assert info["validation_env_steps"] == sum(
        p["validation_env_steps"] for p in selection["points"]
    )
    assert info["env_steps"] == 1024  # training steps only; validation apart
    chosen = min(selection["points"], key=lambda p: (p["score"], -p["env_steps"]))
    assert selection["chosen_env_steps"] == chosen["env_steps"]
    policy = load_policy(result.run_dir)
    env = gym.make(envs.ENV_ID)
    replay = run_episodes(env, policy, selection["seeds"])
    env.close()
    assert validation_score(replay) == chosen["score"]


def test_validation_uses_the_training_envs_kwargs_the_model_seed_and_this_learn_calls_steps(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from baselines.sb3 import selection as selection_module

    validated_kwargs: list[dict[str, object]] = []

    def run_recording(env: gym.Env, policy: object, seeds: list[int]) -> EvaluationResult:  # type: ignore[type-arg]
        validated_kwargs.append(dict(env.spec.kwargs))  # type: ignore[union-attr]  # the env made
        return run_episodes(env, policy, seeds)  # type: ignore[arg-type]

    monkeypatch.setattr(selection_module, "run_episodes", run_recording)
    kwargs = {"ball_distance_range": (0.5, 1.0)}
    model = _twin_ppo(128, 3, env_kwargs=kwargs)
    model.learn(total_timesteps=256)  # a first learn() call: 256 steps before the next one
    selection = KeepBestOnValidation(eval_freq=128, n_episodes=2, start_fraction=0.5)
    model.learn(total_timesteps=512, callback=selection, reset_num_timesteps=False)
    assert selection.summary()["seeds"] == validation_seeds(3, 2)  # the model's seed
    assert selection._env_kwargs["ball_distance_range"] == (0.5, 1.0)  # validated like training
    assert validated_kwargs and all(
        k["ball_distance_range"] == (0.5, 1.0) for k in validated_kwargs
    )
    # This call's 512 steps (counted from its start), validated over their second half.
    assert [p.env_steps for p in selection.points] == [256, 384, 512]


def test_a_verbose_validation_prints_its_line_and_training_end_closes_its_env(
    capsys: pytest.CaptureFixture[str],
) -> None:
    model = _twin_ppo(128, 4)
    selection = KeepBestOnValidation(eval_freq=128, n_episodes=3, start_fraction=0.0, verbose=1)
    model.learn(total_timesteps=256, callback=selection)
    lines = [line for line in capsys.readouterr().out.splitlines() if "[validation]" in line]
    assert len(lines) == len(selection.points) == 3
    best_so_far = None
    for line, point in zip(lines, selection.points, strict=True):
        if best_so_far is None or point.score <= best_so_far.score:
            best_so_far = point
        head = (f"[validation] steps {point.env_steps:>7d}  success {point.success_rate:6.1%}"
                f"  score {point.score:6.2f}  best at {best_so_far.env_steps}  (")  # fmt: skip
        assert line.startswith(head), line
        seconds = float(line[len(head) :].removesuffix(" s)"))
        assert 0.0 <= seconds < 600.0  # the validation's own wall time, not a clock reading
    # The model ends with the best snapshot: re-validating it gives that point's numbers.
    env = gym.make(envs.KINEMATIC_ENV_ID)
    again = run_episodes(env, make_policy(model), selection.summary()["seeds"])
    env.close()
    assert selection.best is not None
    assert (validation_score(again), again.success_rate) == (
        selection.best.score,
        selection.best.success_rate,
    )
    assert selection._env is None  # the validation env is closed and dropped


def test_a_quiet_selection_prints_nothing(capsys: pytest.CaptureFixture[str]) -> None:
    model = _twin_ppo(128, 4)
    model.learn(total_timesteps=128, callback=KeepBestOnValidation(eval_freq=128, n_episodes=1))
    assert "[validation]" not in capsys.readouterr().out


def test_validation_seeds_come_from_the_callbacks_seed_else_the_models_else_0() -> None:
    for model_seed, callback_seed, expected in ((3, 11, 11), (None, None, 0), (0, None, 0)):
        model = _twin_ppo(64, model_seed, env_seed=1)
        selection = KeepBestOnValidation(eval_freq=64, n_episodes=2, start_fraction=1.0,
                                         seed=callback_seed)  # fmt: skip
        model.learn(total_timesteps=64, callback=selection)
        assert selection.summary()["seeds"] == validation_seeds(expected, 2), (
            model_seed,
            callback_seed,
        )
        assert [p.env_steps for p in selection.points] == [64]  # start_fraction 1: the end only
