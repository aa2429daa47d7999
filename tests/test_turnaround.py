"""The comparison's turnaround: progress that moves, the twin as training env, the schedule,
fresh job processes without fresh imports, and speed-ups that change no number."""

from __future__ import annotations

import csv
import re
import threading
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import envs
from aibo_common import progress
from aibo_common.progress import StepCounter, report_steps, reporting_to
from aibo_common.spec import ENV_ID
from baselines.compare import Preset, load_presets, make_jobs, run_comparison
from baselines.harness import run as run_module
from baselines.harness.contract import eval_points, next_eval_point
from baselines.harness.jobs import Job, JobContext, JobOutput
from baselines.harness.local import LocalBackend
from baselines.harness.run import run_jobs

TWIN = envs.KINEMATIC_ENV_ID
SUMMARY = {"episodes": 1.0, "success_rate": 1.0, "mean_commands_to_ball": 25.0,
           "std_commands_to_ball": 0.0, "mean_return": 28.9, "falls": 0.0}  # fmt: skip
BAR_LINE = re.compile(r"(\d+)% \| .* elapsed, .* remaining \| ([\d,]+) env steps, (\d+)/(\d+) jobs")


def read_rows(path: Path) -> list[dict[str, str]]:
    with path.open() as stream:
        return list(csv.DictReader(stream))


def bar_lines(text: str) -> list[tuple[int, int, int]]:
    """(percent, env steps, jobs done) of every bar line of a log."""
    return [(int(m[1]), int(m[2].replace(",", "")), int(m[3])) for m in BAR_LINE.finditer(text)]


@pytest.fixture
def fast_bar(monkeypatch: pytest.MonkeyPatch) -> None:
    """A log line every 0.05 s and the jobs' progress read every 0.05 s."""
    monkeypatch.setattr(progress, "LOG_INTERVAL_S", 0.05)
    monkeypatch.setattr(run_module, "POLL_S", 0.05)


# --- progress that moves ---------------------------------------------------------------


def waiting_runner(config: Mapping[str, Any], context: JobContext) -> JobOutput:
    """Reports env steps, then waits until the test has seen them on the bar."""
    report_steps("eval", ENV_ID, config["steps"])
    release = context.job_dir.parent.parent / "release"
    deadline = time.monotonic() + 120
    while not release.exists():
        if time.monotonic() > deadline:
            raise RuntimeError("the bar never showed the running job's steps")
        time.sleep(0.02)
    return JobOutput(evaluation=SUMMARY, env_steps=config["steps"])


def test_the_bar_counts_a_running_jobs_steps_before_it_ends(
    tmp_path: Path, fast_bar: None, capsys: pytest.CaptureFixture[str]
) -> None:
    job = Job(name="j", group="g", label="G", seed=0, title="j", runner=waiting_runner,
              config={"steps": 1234}, cost=2.0,
              step_costs={f"eval/{ENV_ID}": 0.001})  # fmt: skip
    thread = threading.Thread(target=run_jobs, args=([job], tmp_path, LocalBackend(1)))
    thread.start()
    seen = ""
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        seen += capsys.readouterr().err
        if (62, 1234, 0) in bar_lines(seen):  # 1.234 of 2.0 s of work, no job done yet
            break
        time.sleep(0.02)
    (tmp_path / "release").touch()
    thread.join(timeout=120)
    seen += capsys.readouterr().err
    assert (62, 1234, 0) in bar_lines(seen), seen[-2000:]
    assert bar_lines(seen)[-1] == (100, 1234, 1)
    assert "\r" not in seen  # a log, not a terminal: plain lines


def test_a_comparisons_bar_advances_before_its_first_job_ends(
    tmp_path: Path, fast_bar: None, capsys: pytest.CaptureFixture[str]
) -> None:
    """A real job (the random policy's held-out episodes on MuJoCo) moves the bar."""
    preset = Preset(name="bar", description="a progress test", agents=("random",), seeds=(0,),
                    final_eval_episodes=8)  # fmt: skip
    run_comparison(preset, tmp_path, workers=1)
    err = capsys.readouterr().err
    lines = bar_lines(err)
    before_end = [steps for _, steps, done in lines if done == 0]
    assert before_end and max(before_end) > 0, err[-2000:]  # counted while it ran
    assert any(0 < share < 100 for share, _, done in lines if done == 0)
    episodes = read_rows(tmp_path / "episodes.csv")
    assert lines[-1][1:] == (sum(int(e["length"]) for e in episodes), 1)  # every step counted


def test_the_fuzzy_learners_bar_counts_its_budget_and_validation_in_env_steps(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from fuzzy_agent.learner import LearnerConfig, train

    monkeypatch.setattr(progress, "LOG_INTERVAL_S", 0.01)
    config = LearnerConfig(population=4, trials=2, budget_steps=4000, final_candidates=2,
                           validation_episodes=3, env_id=TWIN)  # fmt: skip
    result = train(config, tmp_path / "run", progress=True)
    err = capsys.readouterr().err
    assert "\r" not in err
    lines = [line for line in err.splitlines() if line.startswith("fuzzy learner:")]
    counts = [int(re.search(r"\| ([\d,]+) env steps", line)[1].replace(",", ""))  # type: ignore[index]
              for line in lines]  # fmt: skip
    assert counts == sorted(counts)  # it only moves forward
    assert lines[-1].startswith("fuzzy learner: 100% | ")
    assert counts[-1] == result.env_steps_with_validation > result.env_steps  # validation in
    assert result.env_steps <= 4000 and "(budget 4,000 + validation)" in err


# --- training on the twin, measured on MuJoCo ---------------------------------------------


def test_sb3_on_the_twin_trains_there_and_measures_on_mujoco_at_doubling_points(
    tmp_path: Path,
) -> None:
    from baselines.sb3.training import Args, train

    counter = StepCounter()
    with reporting_to(counter):
        result = train(Args(algo="ppo", timesteps=2048, seed=0, run_dir=str(tmp_path / "run"),
                            train_env=TWIN, eval_freq=256, eval_schedule="doubling",
                            eval_episodes=1, final_eval_episodes=1, tensorboard=False,
                            verbose=0))  # fmt: skip
    # Scheduled at 256, 512, 1024 and the end; PPO acts on whole rollouts (512 steps).
    assert [int(r["env_steps"]) for r in read_rows(result.learning_curve_path)] == [
        0, 512, 1024, 2048]  # fmt: skip
    assert counter.counts[f"train/{TWIN}"] == 2048 == result.env_steps  # trained on the twin
    assert f"train/{ENV_ID}" not in counter.counts
    assert counter.counts[f"eval/{ENV_ID}"] > 0  # the curve and the final one: MuJoCo
    assert counter.counts[f"eval/{TWIN}"] == result.validation_env_steps > 0  # its selection
    assert (tmp_path / "run" / "monitor").is_dir() and not (tmp_path / "run" / "tb").exists()


def test_eval_points_linear_and_doubling() -> None:
    assert eval_points(10_000, 2500) == [0, 2500, 5000, 7500, 10_000]
    assert eval_points(10_000, 1000, "doubling") == [0, 1000, 2000, 4000, 8000, 10_000]
    assert eval_points(8000, 1000, "doubling") == [0, 1000, 2000, 4000, 8000]
    assert eval_points(5000, 0) == [0, 5000]
    assert next_eval_point(2000, 1000, "doubling") == 4000
    assert next_eval_point(2000, 1000) == 3000
    with pytest.raises(ValueError, match="eval schedule must be one of"):
        next_eval_point(0, 1000, "weekly")  # type: ignore[arg-type]


def test_presets_choose_the_training_env_schedule_and_episodes(tmp_path: Path) -> None:
    presets = load_presets()
    quick, full = presets["quick"], presets["full"]
    assert quick.train_env == full.train_env == TWIN
    jobs = {job.name: job for job in make_jobs(full)}
    ppo = jobs[f"{ENV_ID}__ppo__0"]
    assert ppo.config["train_env"] == TWIN and ppo.title == "ppo seed 0, 30k twin steps"
    assert ppo.config["final_eval_episodes"] == 200
    assert jobs[f"{ENV_ID}__random__0"].config["final_eval_episodes"] == 100
    assert ppo.cost > jobs[f"{ENV_ID}__handcrafted__0"].cost > 0
    # An agent that pre-trains on the twin is what it is: it then trains on MuJoCo.
    twin_pretrained = Preset(name="t", description="", agents=("ppo_twin",), seeds=(0,),
                             train_env=TWIN)  # fmt: skip
    job = make_jobs(twin_pretrained)[0]
    assert job.config["train_env"] == ENV_ID and "twin steps" not in job.title
    for entry, message in (
        ("train_env: Pendulum-v1", "train_env must be one of"),
        ("eval_schedule: weekly", "eval_schedule must be one of"),
        ("final_eval_episodes: {random: 10}", "with a 'default'"),
        ("final_eval_episodes: {default: 10, nobody: 3}", "final_eval_episodes must be"),
        ("final_eval_episodes: 0", "final_eval_episodes must be"),
    ):
        path = tmp_path / "presets.yml"
        path.write_text(f"bad:\n  description: x\n  agents: [random]\n  seeds: [0]\n  {entry}\n")
        with pytest.raises(ValueError, match=message) as caught:
            load_presets(path)
        assert "preset 'bad'" in str(caught.value) and str(path) in str(caught.value)


# --- fresh processes without fresh imports: the same results --------------------------


@pytest.mark.parametrize("start_method", ["spawn", "in_process"])
@pytest.mark.slow
def test_forked_spawned_and_in_process_jobs_give_the_same_results(
    tmp_path: Path, start_method: str
) -> None:
    preset = Preset(name="same", description="", agents=("ppo", "fuzzy_ga_speed"), seeds=(1,),
                    budgets={"sb3": 512, "fuzzy": 2400}, eval_freq=256, eval_episodes=1,
                    final_eval_episodes=2, train_env=TWIN, eval_schedule="doubling")  # fmt: skip
    forked = tmp_path / "forked"
    run_comparison(preset, forked, verbose=0,
                   backend=LocalBackend(2, start_method="forkserver"))  # fmt: skip
    other = tmp_path / start_method
    backend = (LocalBackend(1, in_process=True) if start_method == "in_process"
               else LocalBackend(1, start_method="spawn"))  # fmt: skip
    run_comparison(preset, other, verbose=0, backend=backend)
    for name in ("episodes.csv", "learning_curves.csv"):
        rows = read_rows(forked / name)
        assert rows and rows == read_rows(other / name)
    columns = ("success_rate", "mean_commands_to_ball", "mean_return", "env_steps")
    assert [[r[c] for c in columns] for r in read_rows(forked / "runs.csv")] == [
        [r[c] for c in columns] for r in read_rows(other / "runs.csv")
    ]


# --- speed-ups that change no number ---------------------------------------------------


def test_the_info_list_vec_env_steps_as_sb3s_dummy_vec_env() -> None:
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv

    from baselines.sb3.training import InfoListVecEnv

    def make(cls: type) -> Any:
        return make_vec_env(TWIN, n_envs=2, seed=3, vec_env_cls=cls)

    ours, sb3 = make(InfoListVecEnv), make(DummyVecEnv)
    assert np.array_equal(ours.reset(), sb3.reset())
    actions = np.random.default_rng(0).integers(0, 5, size=(600, 2))
    dones = 0
    for action in actions:
        ours.step_async(action)
        sb3.step_async(action)
        (obs_a, rew_a, done_a, info_a), (obs_b, rew_b, done_b, info_b) = (
            ours.step_wait(), sb3.step_wait())  # fmt: skip
        assert np.array_equal(obs_a, obs_b) and np.array_equal(rew_a, rew_b)
        assert np.array_equal(done_a, done_b)
        for a, b in zip(info_a, info_b, strict=True):
            assert a.keys() == b.keys()
            for key in a:
                if key == "episode":  # the Monitor's: its wall time "t" differs, of course
                    assert (a[key]["r"], a[key]["l"]) == (b[key]["r"], b[key]["l"])
                else:
                    assert np.array_equal(a[key], b[key]), key
        dones += int(done_a.sum())
    assert dones > 0  # episodes ended and were reset on the way


@pytest.mark.parametrize("algo", ["ppo", "dqn"])
def test_the_state_policy_chooses_as_sb3s_predict(algo: str) -> None:
    from stable_baselines3.common.env_util import make_vec_env

    from baselines.sb3.algos import algo_class
    from baselines.sb3.policy import make_policy
    from baselines.sb3.wrappers import ScaleObservation, scale_observation

    model = algo_class(algo)("MlpPolicy", make_vec_env(TWIN, wrapper_class=ScaleObservation),
                             seed=0, device="cpu")  # fmt: skip
    model.learn(300)
    policy = make_policy(model)
    rng = np.random.default_rng(1)
    observations = np.stack([rng.uniform(-1.7, 1.7, 2000),
                             rng.choice([0.0, *rng.uniform(0, 5300, 9)], 2000)],
                            axis=1).astype(np.float32)  # fmt: skip
    chosen = [policy(o) for o in observations]
    expected = [
        int(model.predict(scale_observation(o), deterministic=True)[0]) for o in observations
    ]
    assert chosen == expected and len(set(chosen)) > 1


def test_one_scaled_observation_has_the_bits_of_the_batch() -> None:
    from baselines.sb3.wrappers import scale_observation

    rng = np.random.default_rng(2)
    batch = np.stack([rng.uniform(-2.0, 2.0, 5000),
                      np.concatenate([[0.0, 1.0, 5280.0, 6000.0, -3.0], rng.uniform(-5, 6000, 4995)])],
                     axis=1).astype(np.float32)  # fmt: skip
    together = scale_observation(batch)
    one_by_one = np.stack([scale_observation(o) for o in batch])
    assert together.tobytes() == one_by_one.tobytes()
