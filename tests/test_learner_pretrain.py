"""Training on the kinematic twin (``env_id``), and pre-training on it before MuJoCo."""

from __future__ import annotations

import csv
import json
import os
import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from aibo_common import spec
from aibo_common.locks import LOCK_FILE, read_holder
from envs import KINEMATIC_ENV_ID
from fuzzy_agent import FuzzyActor
from fuzzy_agent import io as fio
from fuzzy_agent.cli import main
from fuzzy_agent.learner import (
    ADDED_FIELDS,
    PRETRAIN_DIR,
    CheckpointError,
    LearnerConfig,
    PretrainedOutcome,
    handcrafted_critic,
    train,
    train_with_pretraining,
)

TINY = LearnerConfig(
    population=3,
    trials=1,
    generations=2,
    budget_steps=None,
    final_candidates=2,
    validation_episodes=3,
    seed=4,
)
"""Random generation 0: its individuals walk differently on the two envs."""
ONE_GENERATION = TINY.generation_worst_case
"""A budget that fits exactly one generation (the stop rule's worst case)."""
PRETRAINED = replace(TINY, generations=4, budget_steps=2 * ONE_GENERATION)
"""Phase 2: budget-limited; with ``pretrain_steps=2 * ONE_GENERATION`` phase 1 too."""


class Stop(Exception):
    """Stands in for Ctrl-C inside a callback."""


def without_wall_time(rows: Any) -> list[dict[str, Any]]:
    return [{k: v for k, v in row.items() if k != "wall_time"} for row in rows]


def comparable(run_dir: Path) -> dict[str, Any]:
    """A run folder's files, without the wall times, ``workers`` and the folder's own path."""
    files: dict[str, Any] = {}
    for path in sorted(run_dir.rglob("*")):
        name = str(path.relative_to(run_dir))
        if path.suffix == ".png" or path.is_dir():
            continue
        if path.suffix == ".csv":
            with path.open() as stream:
                files[name] = without_wall_time(csv.DictReader(stream))
            continue
        data = json.loads(path.read_text())
        data.pop("wall_time", None)
        data.pop("checksum", None)  # it covers the wall time (and is checked on reading)
        if "rows" in data:
            data["rows"] = without_wall_time(data["rows"])
        for config in (data, data.get("config", {})):
            config.pop("workers", None)  # the result does not depend on it
            if str(config.get("init", "")).startswith(str(run_dir)):
                config["init"] = str(Path(config["init"]).relative_to(run_dir))
        files[name] = data
    return files


def pretrain(run_dir: Path, **kwargs: Any) -> PretrainedOutcome:
    return train_with_pretraining(
        PRETRAINED,
        run_dir,
        pretrain_env=KINEMATIC_ENV_ID,
        pretrain_steps=2 * ONE_GENERATION,
        **kwargs,
    )


@pytest.fixture(scope="module")
def twin_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    run_dir = tmp_path_factory.mktemp("twin") / "run"
    train(replace(TINY, env_id=KINEMATIC_ENV_ID), run_dir)
    return run_dir


@dataclass(frozen=True)
class Pretrained:
    run_dir: Path
    outcome: PretrainedOutcome
    lock_holders: list[tuple[int | None, ...]]
    """Pids holding the run folder's and phase 1's folder's locks, at each phase-1 generation."""


@pytest.fixture(scope="module")
def pretrained(tmp_path_factory: pytest.TempPathFactory) -> Pretrained:
    run_dir = tmp_path_factory.mktemp("pretrained") / "run"
    holders: list[tuple[int | None, ...]] = []

    def record_locks(row: dict[str, Any], best: FuzzyActor) -> None:
        locks = [read_holder(d / LOCK_FILE) for d in (run_dir, run_dir / PRETRAIN_DIR)]
        holders.append(tuple(lock.pid if lock else None for lock in locks))

    return Pretrained(run_dir, pretrain(run_dir, pretrain_callback=record_locks), holders)


def test_training_on_the_twin_differs_from_mujoco_and_is_recorded(
    twin_run: Path, tmp_path: Path
) -> None:
    mujoco = train(TINY, tmp_path / "mujoco")
    twin_rows = json.loads((twin_run / "checkpoint.json").read_text())["rows"]
    assert without_wall_time(twin_rows) != without_wall_time(mujoco.rows)
    for run_dir, env_id in ((twin_run, KINEMATIC_ENV_ID), (tmp_path / "mujoco", spec.ENV_ID)):
        assert json.loads((run_dir / "config.json").read_text())["env_id"] == env_id
        assert json.loads((run_dir / "result.json").read_text())["env_id"] == env_id
    # the worker processes make the twin too: same run, bit for bit
    two = train(replace(TINY, env_id=KINEMATIC_ENV_ID, workers=2), tmp_path / "workers")
    assert without_wall_time(two.rows) == without_wall_time(twin_rows)
    assert comparable(tmp_path / "workers") == comparable(twin_run)


def test_a_bad_env_id_is_named(tmp_path: Path) -> None:
    allowed = re.escape(f"('{spec.ENV_ID}', '{KINEMATIC_ENV_ID}', ")  # then the suite's
    with pytest.raises(ValueError, match=rf"env_id must be one of {allowed}.*got 'CartPole-v1'"):
        LearnerConfig(env_id="CartPole-v1")
    for kwargs, message in (
        ({"pretrain_env": "CartPole-v1"}, "pretrain_env must be one of"),
        ({"pretrain_env": spec.ENV_ID}, "pretrain_env must differ from the run's env_id"),
        ({"pretrain_steps": 0}, "pretrain_steps must be >= 1, got 0"),
        ({"pretrain_steps": True}, "pretrain_steps must be an integer >= 1, got True"),
        ({"pretrain_steps": 100}, "pretrain_steps=100 cannot fit one generation"),
    ):
        arguments = {"pretrain_env": KINEMATIC_ENV_ID, "pretrain_steps": 1000, **kwargs}
        with pytest.raises(ValueError, match=message):
            train_with_pretraining(TINY, tmp_path / "never_made", **arguments)
    assert not (tmp_path / "never_made").exists()


def test_pretraining_starts_mujoco_from_the_twins_best_actor(
    pretrained: Pretrained,
) -> None:
    run_dir, outcome = pretrained.run_dir, pretrained.outcome
    twin = outcome.pretrain
    assert twin.env_id == KINEMATIC_ENV_ID and outcome.outcome.env_id == spec.ENV_ID
    assert twin.run_dir == run_dir / PRETRAIN_DIR and outcome.outcome.run_dir == run_dir
    config = json.loads((run_dir / "config.json").read_text())
    assert config["init"] == str(run_dir / PRETRAIN_DIR / "actor.json")
    # generation 0 on MuJoCo: the twin's best actor first, then mutated copies of it
    archive = json.loads((run_dir / "checkpoint.json").read_text())["archive"]
    first = np.array(archive[0]["genes"])
    assert np.allclose(first, twin.best_actor.parameters, atol=1e-9)
    # with the critic phase 1 learned
    checkpoint = json.loads((run_dir / "checkpoint.json").read_text())
    assert checkpoint["initial_critic"] == json.loads((twin.run_dir / "critic.json").read_text())
    assert checkpoint["initial_critic"] != fio.to_dict(handcrafted_critic())
    # then mutated copies (a few genes off; random actors differ in most, as phase 1's did)
    changed = [np.count_nonzero(np.array(entry["genes"]) != first) for entry in archive[1:]]
    assert 0 < min(changed) <= first.size // 4
    twin_archive = json.loads((run_dir / PRETRAIN_DIR / "checkpoint.json").read_text())["archive"]
    twin_first = np.array(twin_archive[0]["genes"])
    assert np.count_nonzero(np.array(twin_archive[1]["genes"]) != twin_first) > first.size // 4


def test_the_run_folder_stays_locked_through_both_phases(pretrained: Pretrained) -> None:
    assert pretrained.lock_holders  # phase 1 ran generations: each saw both folders locked
    assert set(pretrained.lock_holders) == {(os.getpid(), os.getpid())}
    assert not list(pretrained.run_dir.rglob(LOCK_FILE))  # and both were released


def test_the_two_envs_steps_are_separate_and_within_budget(
    pretrained: Pretrained,
) -> None:
    run_dir, outcome = pretrained.run_dir, pretrained.outcome
    twin, mujoco = outcome.pretrain, outcome.outcome
    assert twin.validation is not None and mujoco.validation is not None
    assert 0 < twin.env_steps <= 2 * ONE_GENERATION and twin.stop_reason == "budget"
    assert 0 < mujoco.env_steps <= PRETRAINED.budget_steps  # type: ignore[operator]
    assert outcome.pretrain_env_steps == twin.env_steps + twin.validation.env_steps
    assert outcome.env_steps == mujoco.env_steps + mujoco.validation.env_steps
    # MuJoCo's count starts at 0: generation 0's steps are one generation's, not more
    assert mujoco.rows[0]["env_steps"] <= ONE_GENERATION
    result = json.loads((run_dir / "result.json").read_text())
    assert result["env_steps_by_env"] == {
        KINEMATIC_ENV_ID: outcome.pretrain_env_steps,
        spec.ENV_ID: outcome.env_steps,
    }
    assert result["env_steps"] == mujoco.env_steps and result["env_id"] == spec.ENV_ID
    twin_result = json.loads((run_dir / PRETRAIN_DIR / "result.json").read_text())
    assert (twin_result["env_id"], twin_result["env_steps"]) == (KINEMATIC_ENV_ID, twin.env_steps)


def test_same_seeds_same_pretrained_run(pretrained: Pretrained, tmp_path: Path) -> None:
    run_dir, outcome = pretrained.run_dir, pretrained.outcome
    again = pretrain(tmp_path / "again")
    assert comparable(tmp_path / "again") == comparable(run_dir)
    assert again.outcome.best_actor == outcome.outcome.best_actor
    assert (again.pretrain_env_steps, again.env_steps) == (
        outcome.pretrain_env_steps,
        outcome.env_steps,
    )
    other = train_with_pretraining(
        replace(PRETRAINED, seed=5),
        tmp_path / "other",
        pretrain_env=KINEMATIC_ENV_ID,
        pretrain_steps=2 * ONE_GENERATION,
    )
    assert without_wall_time(other.pretrain.rows) != without_wall_time(outcome.pretrain.rows)


def test_resume_reuses_a_finished_pretraining(pretrained: Pretrained, tmp_path: Path) -> None:
    run_dir = pretrained.run_dir

    # (a) interrupted in MuJoCo's first generation: phase 1 is done and stays untouched
    def stop(row: dict[str, Any], best: FuzzyActor) -> None:
        raise Stop

    killed = tmp_path / "killed"
    with pytest.raises(Stop):
        pretrain(killed, callback=stop)
    phase_one = {
        p: (p.stat().st_mtime_ns, p.read_bytes()) for p in (killed / PRETRAIN_DIR).iterdir()
    }
    with pytest.raises(CheckpointError, match="already holds a run"):
        pretrain(killed)  # without resume
    resumed = pretrain(killed, resume=True, pretrain_callback=stop)  # phase 1 never trains
    assert {
        p: (p.stat().st_mtime_ns, p.read_bytes()) for p in (killed / PRETRAIN_DIR).iterdir()
    } == phase_one
    assert comparable(killed) == comparable(run_dir)
    assert (
        resumed.pretrain_env_steps
        == json.loads((run_dir / "result.json").read_text())["env_steps_by_env"][KINEMATIC_ENV_ID]
    )

    # (b) interrupted during phase 1: it resumes, then MuJoCo starts from its actor
    def stop_in_phase_one(row: dict[str, Any], best: FuzzyActor) -> None:
        if row["generation"] == 0:
            raise Stop

    early = tmp_path / "early"
    with pytest.raises(Stop):
        pretrain(early, pretrain_callback=stop_in_phase_one)
    assert not (early / "checkpoint.json").exists()
    pretrain(early, resume=True)
    assert comparable(early) == comparable(run_dir)
    # (c) once MuJoCo has started, phase 1 stays as it stopped: more generations are
    # MuJoCo's, another pretrain_steps is refused
    grown, short = tmp_path / "grown", replace(PRETRAINED, generations=1)
    steps = {"pretrain_env": KINEMATIC_ENV_ID, "pretrain_steps": 2 * ONE_GENERATION}
    before = train_with_pretraining(short, grown, **steps)
    assert before.pretrain.stop_reason == "generations"
    longer = train_with_pretraining(replace(short, generations=2), grown, **steps, resume=True)
    assert longer.pretrain.rows == before.pretrain.rows  # wall times too: not re-run
    assert (len(before.outcome.rows), len(longer.outcome.rows)) == (1, 2)
    with pytest.raises(CheckpointError, match="pretrain_steps=2400 differs from the 1200"):
        train_with_pretraining(
            short, grown, **{**steps, "pretrain_steps": 4 * ONE_GENERATION}, resume=True
        )


def test_a_checkpoint_without_env_id_resumes_on_mujoco(tmp_path: Path) -> None:
    """Checkpoints written before ``env_id`` existed trained on MuJoCo (ADDED_FIELDS)."""
    assert ADDED_FIELDS["env_id"] == spec.ENV_ID
    old = tmp_path / "old"
    train(replace(TINY, generations=1, final_candidates=0), old)
    path = old / "checkpoint.json"
    data = json.loads(path.read_text())
    del data["config"]["env_id"]
    del data["checksum"]  # such checkpoints had none either
    path.write_text(json.dumps(data))
    resumed = train(replace(TINY, final_candidates=0), old, resume=True)
    fresh = train(replace(TINY, final_candidates=0), tmp_path / "fresh")
    assert without_wall_time(resumed.rows) == without_wall_time(fresh.rows)
    path.write_text(json.dumps(data))
    with pytest.raises(CheckpointError, match=f"env_id: checkpoint '{spec.ENV_ID}' vs now"):
        train(replace(TINY, final_candidates=0, env_id=KINEMATIC_ENV_ID), old, resume=True)


@dataclass(frozen=True)
class Ran:
    status: int
    stdout: str
    stderr: str


def cli(capsys: pytest.CaptureFixture[str], *args: str) -> Ran:
    """``python -m fuzzy_agent ARGS`` in this process (its ``main``)."""
    status = main(list(args))
    return Ran(status, *capsys.readouterr())


def test_the_cli_pretrains_resumes_and_refuses_one_flag(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    flags = ["--population", "3", "--trials", "1", "--generations", "4", "--seed", "4"]
    flags += ["--final-candidates", "2", "--validation-episodes", "3", "--no-progress"]
    flags += ["--run-dir", "run"]
    twin = ["--pretrain-env", KINEMATIC_ENV_ID, "--pretrain-steps", str(2 * ONE_GENERATION)]
    first = cli(capsys, "train", *flags, *twin, "--budget-steps", str(ONE_GENERATION))
    assert first.status == 0, first.stderr
    run_dir = tmp_path / "run"
    steps = json.loads((run_dir / "result.json").read_text())["env_steps_by_env"]
    assert f"pre-training on {KINEMATIC_ENV_ID}, budget:" in first.stdout
    assert f"training on {spec.ENV_ID}, budget: 1 generations" in first.stdout
    assert (
        f"{steps[KINEMATIC_ENV_ID]} on {KINEMATIC_ENV_ID} (pre-training), "
        f"{steps[spec.ENV_ID]} on {spec.ENV_ID}"
    ) in first.stdout
    phase_one = (run_dir / PRETRAIN_DIR / "checkpoint.json").read_bytes()
    # a larger MuJoCo budget: phase 1 is reused, phase 2 continues to the API's run
    budget = ["--budget-steps", str(2 * ONE_GENERATION)]
    again = cli(capsys, "train", *flags, *twin, *budget, "--resume")
    assert again.status == 0, again.stderr
    assert (run_dir / PRETRAIN_DIR / "checkpoint.json").read_bytes() == phase_one
    api = pretrain(tmp_path / "api")
    cli_rows = json.loads((run_dir / "checkpoint.json").read_text())["rows"]
    assert without_wall_time(cli_rows) == without_wall_time(api.outcome.rows)
    # resuming it without the pre-training flags is refused, naming them
    bad = cli(capsys, "train", *flags, *budget, "--resume")
    assert bad.status == 2 and "--pretrain-env and --pretrain-steps" in bad.stderr
    for given, missing, value in (
        ("--pretrain-env", "--pretrain-steps", KINEMATIC_ENV_ID),
        ("--pretrain-steps", "--pretrain-env", "1000"),
    ):
        bad = cli(capsys, "train", given, value, "--run-dir", "lonely")
        assert bad.status == 2 and f"{given} needs {missing}" in bad.stderr, bad.stderr
    bad = cli(capsys, "train", "--env-id", "CartPole-v1", "--run-dir", "lonely")
    assert bad.status == 2 and "env_id must be one of" in bad.stderr
    assert not (tmp_path / "lonely").exists()
