"""The autograder: solutions pass, untouched templates fail with clear messages."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from course.grading import ASSIGNMENTS, grade
from course.results import load_results

ROOT = Path(__file__).resolve().parents[1]
COURSE = ROOT / "course"
# Small budgets: few evaluation episodes, a one-rollout PPO for assignment 4's training check.
EPISODES = {"a1": 5, "a2": 4, "a3": 5, "a4": 3}
OPTIONS = {"a4": {"timesteps": 512}}


@pytest.mark.parametrize("assignment", ASSIGNMENTS)
def test_reference_solution_gets_full_marks(assignment: str, tmp_path: Path) -> None:
    report = grade(
        assignment, COURSE / "solutions" / assignment, episodes=EPISODES[assignment],
        output_dir=tmp_path, options=OPTIONS.get(assignment),
    )  # fmt: skip
    assert report.passed, report.summary()
    assert report.score == report.max_score == 10
    # Every assignment but the critic's evaluates a policy, and leaves its results file.
    assert bool(report.results_files) == (assignment != "a2")
    for path in report.results_files:
        record = load_results(path)
        assert record["assignment"] == assignment
        assert record["n_evaluation_episodes"] == EPISODES[assignment]


@pytest.mark.parametrize("assignment", ASSIGNMENTS)
def test_untouched_template_fails_saying_what_is_missing(assignment: str, tmp_path: Path) -> None:
    template = tmp_path / "submission"
    shutil.copytree(COURSE / "assignments" / assignment, template)
    report = grade(assignment, template, episodes=2, output_dir=tmp_path / "out")
    assert report.score == 0 and not report.passed
    for outcome in report.outcomes:
        assert "Traceback" not in outcome.output
        # A TODO's message, or the file the template does not have yet.
        assert "TODO" in outcome.output or "is missing from the submission" in outcome.output


def test_a_broken_submission_is_reported_where_it_broke(tmp_path: Path) -> None:
    (tmp_path / "submission.py").write_text(
        "def reward_from_observation(observation):\n    return observation[5]\n"
        "def make_actor():\n    return 42\n"
    )
    report = grade("a1", tmp_path, episodes=2, output_dir=tmp_path / "out")
    reward, actor, success = (o.output for o in report.outcomes)
    assert "IndexError" in reward and "submission.py, line 2" in reward
    assert "make_actor() must be a fuzzy_agent.FuzzyActor, got int" in actor


def test_a_check_past_its_time_limit_fails(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import course.checks.a1 as a1
    from course.grading import Assignment, Check

    slow = tmp_path / "submission.py"
    slow.write_text("import time\ndef make_actor():\n    time.sleep(5)\n")
    quick = Assignment("a1", "t", (Check("slow", 1, 0.2, a1.check_actor),), 1)
    monkeypatch.setattr(a1, "ASSIGNMENT", quick)
    (outcome,) = grade("a1", tmp_path, output_dir=tmp_path / "out").outcomes
    assert not outcome.passed and outcome.output == "time limit of 0.2 s exceeded"
    assert outcome.seconds < 2


def test_command_line_writes_gradescope_and_results_files(tmp_path: Path) -> None:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "AIBO_GRADER_SEEDS": "1000005,1000006,1000007"}
    command = [sys.executable, "-m", "course.grade", "a1", str(COURSE / "solutions" / "a1")]
    done = subprocess.run(
        [*command, "--episodes", "3", "--output-dir", str(tmp_path), "--name", "alice"],
        capture_output=True, text=True, env=env, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "Total: 10/10 points" in done.stdout
    gradescope = json.loads((tmp_path / "gradescope.json").read_text())
    assert gradescope["score"] == 10 and len(gradescope["tests"]) == 3
    assert {t["status"] for t in gradescope["tests"]} == {"passed"}
    assert {"name", "score", "max_score", "status", "output"} <= set(gradescope["tests"][0])
    assert gradescope["leaderboard"][0]["name"] == "success rate"
    record = load_results(tmp_path / "a1_policy_results.json")
    assert record["name"] == "alice" and record["n_evaluation_episodes"] == 3
    from course.evaluation import seeds_hash

    assert record["seeds_sha256"] == seeds_hash([1000005, 1000006, 1000007])

    template = subprocess.run(
        [sys.executable, "-m", "course.grade", "a1", str(COURSE / "assignments" / "a1"),
         "--episodes", "1", "--output-dir", str(tmp_path / "t")],
        capture_output=True, text=True, env=env, timeout=300,
    )  # fmt: skip
    assert template.returncode == 1 and "Traceback" not in template.stdout + template.stderr
    assert "Total: 0/10 points" in template.stdout and "TODO(1a)" in template.stdout


def test_bad_arguments_exit_2_with_a_message(tmp_path: Path) -> None:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run(
        [sys.executable, "-m", "course.grade", "a1", str(tmp_path / "nowhere")],
        capture_output=True, text=True, env=env, timeout=120,
    )  # fmt: skip
    assert done.returncode == 2 and "does not exist" in done.stderr


def test_a3_command_line_tunes_and_writes_the_actor(tmp_path: Path) -> None:
    import importlib.util

    from course.checks.a3 import tune_main
    from fuzzy_agent import handcrafted_actor, load_actor

    path = COURSE / "solutions" / "a3" / "submission.py"
    spec = importlib.util.spec_from_file_location("a3_solution", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    output = tmp_path / "actor.json"
    argv = ["--tune", "--generations", "1", "--population", "2", "--episodes", "1"]
    assert (
        tune_main(str(path), module.tune, module.speed_fitness, [*argv, "--output", str(output)])
        == 0
    )
    tuned = load_actor(output)
    assert tuned.rules == handcrafted_actor().rules
