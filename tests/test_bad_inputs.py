"""Bad inputs get one-line errors, never tracebacks: controllers, evaluate, compare, results."""

from __future__ import annotations

import csv
import io
import json
import os
import shutil
import subprocess
import sys
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pytest

from baselines.harness.jobs import (
    Job,
    JobContext,
    JobOutput,
    evaluate_into,
    job_dir,
    job_fingerprint,
    load_finished,
)
from baselines.harness.local import LocalBackend
from baselines.harness.run import run_jobs
from fuzzy_agent import (
    FuzzyActor,
    FuzzyCritic,
    handcrafted_actor,
    handcrafted_critic,
    load_policy,
    save,
)
from fuzzy_agent.learner import LearnerConfig, initial_population, train
from fuzzy_agent.outputs import SingletonOutput
from fuzzy_agent.variables import InputVariable

REPO = Path(__file__).resolve().parents[1]


def cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True,
                          cwd=REPO, timeout=300)  # fmt: skip


def swapped_actor() -> FuzzyActor:
    """The handcrafted controller with its inputs in the wrong order (d first)."""
    h = handcrafted_actor()
    return FuzzyActor((h.inputs[1], h.inputs[0]), h.output, h.rules)


def swapped_critic() -> FuzzyCritic:
    """The handcrafted critic with its inputs in the wrong order (d first)."""
    c = handcrafted_critic(handcrafted_actor())
    return FuzzyCritic((c.inputs[1], c.inputs[0]), c.consequents)


def theta_too_wide() -> FuzzyActor:
    h = handcrafted_actor()
    theta = h.inputs[0]
    wide = InputVariable("theta", -3.2, 3.2, theta.set_names, theta.quadruples * 2)
    return FuzzyActor((wide, h.inputs[1]), h.output, h.rules)


@pytest.mark.parametrize(
    ("actor", "message"),
    [
        (swapped_actor, "has inputs ['d', 'theta']; the env's observation is ['theta', 'd']"),
        (theta_too_wide, "input 'theta' has range [-3.2, 3.2], outside the observation's [-1.6,"),
    ],
)
def test_a_controller_that_does_not_read_the_observation_is_refused(
    tmp_path: Path, actor: object, message: str
) -> None:
    path = save(actor(), tmp_path / "bad.json")  # type: ignore[operator]
    with pytest.raises(ValueError, match="bad.json") as caught:
        load_policy(path)
    assert message in str(caught.value)
    with pytest.raises(ValueError, match="init actor") as caught:
        initial_population(LearnerConfig(population=3, init=str(path)))
    assert message in str(caught.value)
    evaluated = cli("fuzzy_agent", "evaluate", str(path), "--episodes", "1")
    assert evaluated.returncode == 2 and message in evaluated.stderr
    assert "Traceback" not in evaluated.stderr


def test_evaluate_bad_inputs_exit_2_with_one_line(tmp_path: Path) -> None:
    nested = tmp_path / "nested.json"
    nested.write_text("[" * 100_000 + "]" * 100_000)
    binary = tmp_path / "model.zip"
    binary.write_bytes(b"PK\x03\x04\xff\xfe\x00")
    cases = [
        (tmp_path, "is a directory, not a file"),
        (nested, "nests deeper than 32 levels"),
        (binary, "is not UTF-8 text"),
        (tmp_path / "missing.json", "missing.json"),
    ]
    for path, message in cases:
        result = cli("fuzzy_agent", "evaluate", str(path), "--episodes", "1")
        assert result.returncode == 2, (path, result.stderr)
        assert message in result.stderr and "Traceback" not in result.stderr
        assert len(result.stderr.strip().splitlines()) == 1
    result = cli("fuzzy_agent", "evaluate", str(save(handcrafted_actor(), tmp_path / "h.json")),
                 "--episodes", "0")  # fmt: skip
    assert result.returncode == 2 and "--episodes must be >= 1, got 0" in result.stderr


def test_compare_into_a_file_fails_clearly(tmp_path: Path) -> None:
    a_file = tmp_path / "file"
    a_file.write_text("not a folder")
    result = cli("baselines.compare", "--preset", "micro", "--agents", "random",
                 "--output-dir", str(a_file), "--workers", "1")  # fmt: skip
    assert result.returncode == 2 and f"{a_file} is a file, not a directory" in result.stderr
    assert "Traceback" not in result.stderr


def test_a_binary_or_wrong_typed_result_json_reruns_that_job_only(tmp_path: Path) -> None:
    from test_baselines_experiment import calls, make_job

    jobs = [make_job(1), make_job(2), make_job(3)]
    run_jobs(jobs, tmp_path, verbose=0)
    assert len(calls(tmp_path)) == 3
    (job_dir(tmp_path, jobs[0]) / "result.json").write_bytes(b"\x89PNG\r\n\x1a\n\xff\x00")
    wrong = {"fingerprint": job_fingerprint(jobs[1]), "status": "ok", "evaluation": "high",
             "env_steps": "many", "wall_time_s": 1.0}  # fmt: skip
    (job_dir(tmp_path, jobs[1]) / "result.json").write_text(json.dumps(wrong))
    again = run_jobs(jobs, tmp_path, verbose=0)
    assert [r["status"] for r in again.records] == ["ok", "ok", "ok"]
    assert again.reused == ("job3",)
    assert calls(tmp_path)[3:] == ["1 resume=True", "2 resume=True"]


# --- a job whose files disagree is rerun, never reported (issue 29) ----------------------------


def episodes_runner(config: Mapping[str, Any], context: JobContext) -> JobOutput:
    """Two held-out episodes of the handcrafted controller or of a seeded random policy."""
    with (context.job_dir.parent.parent / "calls.txt").open("a") as stream:
        stream.write(f"{config['policy']}\n")
    if config["policy"] == "random":
        from baselines.agents import load_random_policy

        policy = load_random_policy(context.job_dir, 0)
    else:
        policy = load_policy_of(handcrafted_actor())
    evaluation = evaluate_into(policy, context.job_dir, 2)
    curve = context.job_dir / "learning_curve.csv"
    curve.write_text("env_steps,success_rate,mean_return\n0,0.0,1.0\n")
    return JobOutput(evaluation=evaluation, learning_curve=curve.name)


def load_policy_of(actor: FuzzyActor) -> Any:
    from fuzzy_agent import as_policy

    return as_policy(actor)


def _swap(a: Path, b: Path) -> None:
    text_a, text_b = a.read_bytes(), b.read_bytes()
    a.write_bytes(text_b)
    b.write_bytes(text_a)


def _edit_result(path: Path, edit: Any) -> None:
    path.write_text(json.dumps(edit(json.loads(path.read_text()))))


DISAGREEMENTS = {
    "episodes.csv truncated": lambda d, o: (d / "episodes.csv").write_text(
        "".join((d / "episodes.csv").read_text().splitlines(keepends=True)[:-1])),
    "episodes.csv swapped with the other job's": lambda d, o: _swap(d / "episodes.csv",
                                                                    o / "episodes.csv"),
    "an episode's outcome flipped": lambda d, o: (d / "episodes.csv").write_text(
        (d / "episodes.csv").read_text().replace("True", "False", 1)),
    "result.json edited, its checksum kept": lambda d, o: _edit_result(
        d / "result.json", lambda r: {**r, "evaluation": {**r["evaluation"], "success_rate": 0.5}}),
    "result.json written before checksums": lambda d, o: _edit_result(
        d / "result.json", lambda r: {k: v for k, v in r.items() if k != "checksum"}),
    "result.json with a duplicate key": lambda d, o: (d / "result.json").write_text(
        (d / "result.json").read_text().rstrip()[:-1] + ', "env_steps": 5}'),
    "the learning curve edited": lambda d, o: (d / "learning_curve.csv").write_text(
        "env_steps,success_rate,mean_return\n0,1.0,1.0\n"),
    "job.json removed": lambda d, o: (d / "job.json").unlink(),
}  # fmt: skip


@pytest.mark.parametrize("damage", list(DISAGREEMENTS))
def test_a_job_whose_files_disagree_reruns_and_the_record_is_the_honest_one(
    tmp_path: Path, damage: str
) -> None:
    from test_baselines_experiment import calls

    jobs = [Job(name=name, group=name, label=name, seed=0, title=name, runner=episodes_runner,
                config={"policy": name}) for name in ("handcrafted", "random")]  # fmt: skip
    backend = LocalBackend(in_process=True)
    first = run_jobs(jobs, tmp_path, backend, verbose=0)
    hand, rand = (job_dir(tmp_path, job) for job in jobs)
    DISAGREEMENTS[damage](hand, rand)
    again = run_jobs(jobs, tmp_path, backend, verbose=0)
    reran = calls(tmp_path)[2:]
    assert "handcrafted" in reran and again.reused == (() if "swapped" in damage else ("random",))
    for before, after in zip(first.records, again.records, strict=True):  # NaN equal to NaN
        assert json.dumps(after["evaluation"]) == json.dumps(before["evaluation"])
    assert load_finished(hand, job_fingerprint(jobs[0])) == again.records[0]


@pytest.mark.slow
def test_compare_reruns_swapped_episodes_and_reports_what_the_first_run_did(
    tmp_path: Path,
) -> None:
    """The issue's case: the random agent's episodes swapped with the handcrafted one's."""
    out = tmp_path / "out"
    args = ("baselines.compare", "--preset", "micro", "--agents", "random", "handcrafted",
            "--workers", "1", "--output-dir", str(out))  # fmt: skip
    assert cli(*args).returncode == 0
    report = {name: (out / name).read_text() for name in ("episodes.csv", "runs.csv")}
    folders = sorted((out / "runs").iterdir())
    _swap(folders[0] / "episodes.csv", folders[1] / "episodes.csv")
    again = cli(*args)
    assert again.returncode == 0 and "Traceback" not in again.stderr
    assert "finished before" not in again.stdout + again.stderr  # both jobs reran
    assert (out / "episodes.csv").read_text() == report["episodes.csv"]
    runs = [{k: v for k, v in row.items() if k != "wall_time_s"}
            for row in csv.DictReader(io.StringIO((out / "runs.csv").read_text()))]  # fmt: skip
    before = [{k: v for k, v in row.items() if k != "wall_time_s"}
              for row in csv.DictReader(io.StringIO(report["runs.csv"]))]  # fmt: skip
    assert runs == before


# --- the learner's inputs: files that cannot drive the env are refused ---------------------------


def reversed_singletons() -> FuzzyActor:
    """The handcrafted controller with its output singletons listed backwards."""
    h = handcrafted_actor()
    output = SingletonOutput(h.output.name, h.output.names[::-1], h.output.values[::-1])
    rules = (len(h.output.names) - 1) - h.rules.consequents  # the same rules, renumbered
    return FuzzyActor(h.inputs, output, rules)


def test_reversed_singletons_are_refused_wherever_an_actor_drives_the_env(tmp_path: Path) -> None:
    path = save(reversed_singletons(), tmp_path / "reversed.json")
    message = "has output singletons ['right_turn', 'left_turn', 'right_forward', 'left_forward',"
    with pytest.raises(ValueError, match="reversed.json") as caught:
        load_policy(path)
    assert message in str(caught.value)
    with pytest.raises(ValueError, match="init actor"):
        initial_population(LearnerConfig(population=3, init=str(path)))
    with pytest.raises(ValueError, match="template actor has output singletons"):
        train(LearnerConfig(population=3, trials=1, generations=1), tmp_path / "run",
              template=reversed_singletons())  # fmt: skip
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize(
    ("actor", "option", "message"),
    [
        (swapped_actor, "--template", "has inputs ['d', 'theta']; the env's observation is"),
        (reversed_singletons, "--template", "has output singletons ['right_turn'"),
        (swapped_critic, "--critic", "has inputs ['d', 'theta']; the env's observation is"),
    ],
)
def test_train_refuses_a_template_that_cannot_drive_the_env_and_writes_nothing(
    tmp_path: Path, actor: Any, option: str, message: str
) -> None:
    path = save(actor(), tmp_path / "template.json")
    run_dir = tmp_path / "run"
    done = cli("fuzzy_agent", "train", option, str(path), "--population", "3", "--trials", "1",
               "--generations", "1", "--no-progress", "--run-dir", str(run_dir))  # fmt: skip
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert done.stderr.startswith(f"error: {option} {path} {message}")
    assert done.stderr.count("\n") == 1 and not run_dir.exists()


def test_a_fifo_as_a_controller_is_refused_at_once(tmp_path: Path) -> None:
    fifo = tmp_path / "actor.json"
    os.mkfifo(fifo)
    for args in (("evaluate", str(fifo), "--episodes", "1"),
                 ("train", "--template", str(fifo), "--run-dir", str(tmp_path / "r")),
                 ("train", "--critic", str(fifo), "--run-dir", str(tmp_path / "r"))):  # fmt: skip
        done = cli("fuzzy_agent", *args)  # would block for ever if the FIFO were opened to read
        assert done.returncode == 2 and done.stderr == f"error: {fifo}: is a FIFO, not a file\n"


def test_baselines_train_into_a_file_fails_clearly(tmp_path: Path) -> None:
    a_file = tmp_path / "file"
    a_file.write_text("not a folder")
    for option in ("--run-dir", "--output-dir"):
        done = cli("baselines.train", "--algo", "dqn", "--timesteps", "64", option, str(a_file))
        assert done.returncode == 2 and "Traceback" not in done.stderr
        assert done.stderr == (
            f"python -m baselines.train: error: {option} {a_file} is a file, not a directory\n"
        )
    assert a_file.read_text() == "not a folder"


# --- read-only folders: the real cause, no traceback from a worker -------------------------------


def unwritable_runner(config: Mapping[str, Any], context: JobContext) -> JobOutput:
    """Its folder turns into a file (what a read-only folder is to root): nothing can be written."""
    shutil.rmtree(context.job_dir)
    context.job_dir.write_text("a file now")
    (context.job_dir / "episodes.csv").write_text("never")  # raises NotADirectoryError
    raise AssertionError("unreachable")


def test_a_job_that_cannot_write_its_folder_fails_without_a_worker_traceback(
    tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    job = Job(name="j", group="g", label="G", seed=0, title="j", runner=unwritable_runner)
    summary = run_jobs([job], tmp_path, LocalBackend(workers=1), verbose=0)
    (record,) = summary.records
    assert record["status"] == "failed" and record.get("attempts") is None  # no worker died
    assert record["error"].startswith("NotADirectoryError: ")
    assert "(and error.txt could not be written: " in record["error"]
    assert "Traceback" not in capfd.readouterr().err


@pytest.mark.skipif(os.geteuid() == 0 and shutil.which("setpriv") is None, reason="needs setpriv")
def test_a_run_folder_made_read_only_mid_run_names_the_file_not_the_lock(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    command = [sys.executable, "-m", "fuzzy_agent", "train", "--population", "3", "--trials", "1",
               "--generations", "5", "--budget-steps", "None", "--init", "handcrafted",
               "--final-candidates", "0", "--no-progress", "--run-dir", str(run_dir)]  # fmt: skip
    if os.geteuid() == 0:  # root writes anywhere: drop the capability that lets it
        command = ["setpriv", "--bounding-set=-dac_override,-dac_read_search", "--", *command]
    process = subprocess.Popen(command, cwd=REPO, stderr=subprocess.PIPE, text=True)
    try:
        while not (run_dir / "checkpoint.json").exists() and process.poll() is None:
            time.sleep(0.02)
        run_dir.chmod(0o555)
        _, err = process.communicate(timeout=300)
    finally:
        run_dir.chmod(0o755)
    assert process.returncode == 2 and "Traceback" not in err
    error = [line for line in err.splitlines() if line.startswith("error:")]
    assert len(error) == 1 and "Permission denied" in error[0] and ".lock" not in error[0]
    assert f"in the folder {run_dir} (Permission denied)" in error[0]  # the file it could not write


def test_an_interrupted_fuzzy_job_that_cannot_be_continued_starts_over(tmp_path: Path) -> None:
    """Its checkpoint damaged (re-signed, so only the consistency checks see it): the job
    starts over and ends as the undamaged run did, instead of failing on the file."""
    from aibo_common.reading import with_checksum
    from baselines.agents import train_fuzzy_ahc
    from baselines.harness.contract import TrainRequest

    settings = {"init": "handcrafted", "trials": 1, "population": 3, "final_candidates": 0}

    def request(run_dir: Path, resume: bool) -> TrainRequest:
        return TrainRequest(seed=0, budget=1500, run_dir=run_dir, eval_freq=1000,
                            eval_episodes=1, verbose=0, resume=resume)  # fmt: skip

    honest = train_fuzzy_ahc(settings, request(tmp_path / "honest", False))
    run_dir = tmp_path / "damaged"
    shutil.copytree(tmp_path / "honest", run_dir)
    path = run_dir / "learner" / "checkpoint.json"
    data = json.loads(path.read_text())
    genes = data["best_genes"]
    data["best_genes"] = [*genes[:2], genes[3] + 0.25, genes[2], *genes[4:]]  # no partition
    path.write_text(json.dumps(with_checksum({**data, "stop_reason": None})))
    again = train_fuzzy_ahc(settings, request(run_dir, True))
    assert again.env_steps == honest.env_steps
    assert (run_dir / "actor.json").read_bytes() == (
        tmp_path / "honest" / "actor.json"
    ).read_bytes()

    def curve(folder: Path) -> list[dict[str, str]]:
        rows = csv.DictReader(io.StringIO((folder / "learning_curve.csv").read_text()))
        return [{k: v for k, v in row.items() if k != "wall_time_s"} for row in rows]

    assert curve(run_dir) == curve(tmp_path / "honest")
