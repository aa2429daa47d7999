"""The task suite: registered variants, their twins, suite presets and their jobs."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import envs
from aibo_common.spec import ENV_ID
from baselines.compare import PRESETS, load_presets, main, make_jobs
from baselines.sb3.training import hyperparams_env_id
from envs.tasks import KINEMATIC_ENV_ID, TASKS, task_variant
from fuzzy_agent.learner.config import TRAINING_ENV_IDS, LearnerConfig

VARIANTS = [t for t in TASKS.values() if t.env_id != ENV_ID]


def test_the_frozen_ids_keep_no_kwargs_and_the_suite_starts_with_them() -> None:
    assert list(TASKS)[0] == ENV_ID and TASKS[ENV_ID].twin_id == KINEMATIC_ENV_ID
    assert gym.spec(ENV_ID).kwargs == {} and gym.spec(KINEMATIC_ENV_ID).kwargs == {}
    assert len(TASKS) >= 4 and len({t.twin_id for t in TASKS.values()}) == len(TASKS)
    with pytest.raises(KeyError, match="unknown task 'AiboApproachBallMoon-v0'"):
        task_variant("AiboApproachBallMoon-v0")


@pytest.mark.parametrize("task", VARIANTS, ids=lambda t: t.env_id)
def test_a_variant_is_v0_with_its_kwargs_under_a_new_id(task: envs.tasks.TaskVariant) -> None:
    assert task.env_id.endswith("-v0") and task.env_id != ENV_ID
    assert gym.spec(task.env_id).kwargs == dict(task.kwargs)
    assert gym.spec(task.twin_id).kwargs == dict(task.kwargs)
    variant, plain = gym.make(task.env_id), gym.make(ENV_ID, **task.kwargs)
    try:
        (a, info_a), (b, info_b) = variant.reset(seed=1_000_007), plain.reset(seed=1_000_007)
        np.testing.assert_array_equal(a, b)
        assert info_a["ball_distance"] == info_b["ball_distance"]
        for command in (3, 3, 0, 1):
            np.testing.assert_array_equal(variant.step(command)[0], plain.step(command)[0])
    finally:
        variant.close()
        plain.close()
    twin = gym.make(task.twin_id)
    try:
        _, info = twin.reset(seed=1_000_007)
        # The same placement (MuJoCo's robot settles a fraction of a millimetre first).
        assert info["ball_distance"] == pytest.approx(info_a["ball_distance"], abs=1e-3)
    finally:
        twin.close()


def test_each_variant_changes_what_it_says() -> None:
    far = gym.make("AiboApproachBallFar-v0")
    try:
        distances = [far.reset(seed=1_000_000 + i)[1]["ball_distance"] for i in range(8)]
    finally:
        far.close()
    assert min(distances) > 2.2  # drawn in 2.5-3.5 m from the torso (the head is ahead of it)
    assert gym.make("AiboApproachBallObstacles-v0").unwrapped._num_obstacles == 2
    assert gym.make("AiboApproachBallRandomDynamics-v0").unwrapped._randomize_dynamics is True


def test_learners_accept_the_variants() -> None:
    for task in TASKS.values():
        assert task.env_id in TRAINING_ENV_IDS and task.twin_id in TRAINING_ENV_IDS
        assert hyperparams_env_id(task.env_id) == ENV_ID
    assert LearnerConfig(env_id="AiboApproachBallObstacles-v0").env_id.endswith("Obstacles-v0")
    assert hyperparams_env_id(KINEMATIC_ENV_ID) == KINEMATIC_ENV_ID


def test_suite_jobs_name_their_task_and_the_default_task_keeps_its_configs() -> None:
    suite = PRESETS["suite_micro"]
    assert suite.is_suite and not PRESETS["micro"].is_suite
    jobs = make_jobs(suite)
    by_task: dict[str, list[str]] = {}
    for job in jobs:
        task = job.config.get("env_id", ENV_ID)
        assert job.name.startswith(f"{task}__")
        by_task.setdefault(task, []).append(job.group)
    assert list(by_task) == list(suite.tasks)
    assert all(groups == list(suite.agents) for groups in by_task.values())
    # The default task's jobs are those of a one-task preset: the same names and configs.
    default = [j for j in jobs if "env_id" not in j.config]
    plain = make_jobs(type(suite)(name="x", description="", agents=suite.agents, seeds=suite.seeds,
                                  budgets=suite.budgets, eval_freq=suite.eval_freq,
                                  eval_episodes=suite.eval_episodes,
                                  final_eval_episodes=suite.final_eval_episodes))  # fmt: skip
    assert [(j.name, j.config) for j in default] == [(j.name, j.config) for j in plain]
    assert "on AiboApproachBallObstacles-v0" in jobs[-1].title


def test_a_preset_naming_an_unknown_task_is_refused(tmp_path) -> None:  # type: ignore[no-untyped-def]
    bad = tmp_path / "presets.yml"
    bad.write_text("x:\n  description: d\n  seeds: [0]\n  agents: [random]\n  tasks: [Nope-v0]\n")
    with pytest.raises(ValueError, match=r"preset 'x' names unknown tasks \['Nope-v0'\]"):
        load_presets(bad)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--suite", "quick"], "unknown suite 'quick'; suites: suite, suite_micro"),
        (["--preset", "micro", "--reference", "nobody"], "--reference 'nobody' is not an agent"),
    ],
)
def test_bad_suite_and_reference_are_one_line_errors(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 2
    assert message in capsys.readouterr().err
