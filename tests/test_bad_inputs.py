"""Bad inputs get one-line errors, never tracebacks: controllers, evaluate, compare, results."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from baselines.harness.jobs import job_dir, job_fingerprint
from baselines.harness.run import run_jobs
from fuzzy_agent import FuzzyActor, handcrafted_actor, load_policy, save
from fuzzy_agent.learner import LearnerConfig, initial_population
from fuzzy_agent.variables import InputVariable

REPO = Path(__file__).resolve().parents[1]


def cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True,
                          cwd=REPO, timeout=300)  # fmt: skip


def swapped_actor() -> FuzzyActor:
    """The handcrafted controller with its inputs in the wrong order (d first)."""
    h = handcrafted_actor()
    return FuzzyActor((h.inputs[1], h.inputs[0]), h.output, h.rules)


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
        (tmp_path, "is a directory, not a controller JSON file"),
        (nested, "JSON nested too deeply"),
        (binary, "not a text file"),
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
