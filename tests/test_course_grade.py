"""The autograder: solutions pass, untouched templates fail with clear messages (in the sandbox)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from course.evaluation import seeds_hash
from course.grade import write_outputs
from course.grading import ASSIGNMENTS, grade
from course.results import load_results
from course.signing import new_key, verify

ROOT = Path(__file__).resolve().parents[1]
COURSE = ROOT / "course"
SOLUTIONS = ROOT / "teacher" / "solutions"
# Small budgets: few evaluation episodes (a4's twin run keeps its default: it must learn).
EPISODES = {"a1": 5, "a2": 4, "a3": 5, "a4": 3}


@pytest.mark.parametrize("assignment", ASSIGNMENTS)
def test_reference_solution_gets_full_marks(assignment: str, tmp_path: Path) -> None:
    report = grade(assignment, SOLUTIONS / assignment, episodes=EPISODES[assignment])
    assert report.passed, report.summary()
    assert report.score == report.max_score == 10
    key = new_key(tmp_path / "key.hex").read_text().strip()
    written = write_outputs(report, tmp_path / "out", name="ref", key=bytes.fromhex(key))
    results = [p for p in written if p.name.endswith("_results.json")]
    # Every assignment but the critic's evaluates a policy, and leaves its results file.
    assert bool(results) == (assignment != "a2")
    assert len(results) == {"a1": 1, "a2": 0, "a3": 1, "a4": 3}[assignment]
    for path in results:
        record = load_results(path)
        assert record["assignment"] == assignment and record["sandbox"] == "bubblewrap"
        assert record["n_evaluation_episodes"] == EPISODES[assignment]
        assert verify(record, bytes.fromhex(key))


@pytest.mark.parametrize("assignment", ASSIGNMENTS)
def test_untouched_template_fails_saying_what_is_missing(assignment: str, tmp_path: Path) -> None:
    template = tmp_path / "submission"
    shutil.copytree(COURSE / "assignments" / assignment, template)
    report = grade(assignment, template, episodes=2)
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
    report = grade("a1", tmp_path, episodes=2)
    reward, actor, success = (o.output for o in report.outcomes)
    assert "IndexError" in reward and "submission.py, line 2" in reward
    assert "make_actor() must be a fuzzy_agent.FuzzyActor, got int" in actor
    (tmp_path / "submission.py").write_text("def make_actor(:\n")
    (outcome,) = grade("a1", tmp_path, episodes=2, question="2").outcomes
    assert "importing submission.py failed: SyntaxError" in outcome.output


def test_one_check_at_a_time(tmp_path: Path) -> None:
    report = grade("a1", SOLUTIONS / "a1", episodes=2, question="2")
    assert [o.name for o in report.outcomes] == ["make_actor() builds your own fuzzy controller"]
    assert report.passed and report.max_score == 1
    by_name = grade("a1", SOLUTIONS / "a1", episodes=2, question="reward from the observation")
    assert [o.max_score for o in by_name.outcomes] == [2]
    with pytest.raises(ValueError, match=r"a1 has no check '9'; its checks: 1 \(reward"):
        grade("a1", SOLUTIONS / "a1", question="9")


def test_command_line_writes_signed_gradescope_and_results_files(tmp_path: Path) -> None:
    key = new_key(tmp_path / "secret" / "key.hex")
    env = {**os.environ, "PYTHONPATH": str(ROOT), "AIBO_GRADER_SEEDS": "1000005,1000006,1000007"}
    command = [sys.executable, "-m", "course.grade", "a1", str(SOLUTIONS / "a1")]
    done = subprocess.run(
        [*command, "--episodes", "3", "--output-dir", str(tmp_path), "--name", "alice",
         "--key-file", str(key)],
        capture_output=True, text=True, env=env, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "Total: 10/10 points" in done.stdout
    gradescope = json.loads((tmp_path / "gradescope.json").read_text())
    assert gradescope["score"] == 10 and len(gradescope["tests"]) == 3
    assert gradescope["stdout_visibility"] == "hidden"
    assert {t["status"] for t in gradescope["tests"]} == {"passed"}
    assert {"name", "score", "max_score", "status", "output"} <= set(gradescope["tests"][0])
    assert gradescope["leaderboard"][0]["name"] == "success rate"
    record = load_results(tmp_path / "a1_policy_results.json")
    assert record["name"] == "alice" and record["n_evaluation_episodes"] == 3
    assert record["seeds_sha256"] == seeds_hash([1000005, 1000006, 1000007])
    assert verify(record, bytes.fromhex(key.read_text().strip()))

    template = subprocess.run(
        [sys.executable, "-m", "course.grade", "a1", str(COURSE / "assignments" / "a1"),
         "--episodes", "1", "--output-dir", str(tmp_path / "t")],
        capture_output=True, text=True, env=env, timeout=300,
    )  # fmt: skip
    assert template.returncode == 1 and "Traceback" not in template.stdout + template.stderr
    assert "Total: 0/10 points" in template.stdout and "TODO(1a)" in template.stdout


def test_a_class_folder_gets_a_file_per_student_and_a_roster(tmp_path: Path) -> None:
    submissions = tmp_path / "class"
    shutil.copytree(SOLUTIONS / "a1", submissions / "alice")
    shutil.copytree(COURSE / "assignments" / "a1", submissions / "bob")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run(
        [sys.executable, "-m", "course.grade", "a1", str(submissions), "--class", "--episodes",
         "2", "--output-dir", str(tmp_path / "out")],
        capture_output=True, text=True, env=env, timeout=300,
    )  # fmt: skip
    assert done.returncode == 1, done.stderr  # bob's template fails
    out = tmp_path / "out"
    assert (out / "students.txt").read_text() == "alice\nbob\n"
    rows = (out / "class.csv").read_text().splitlines()
    assert rows[1].startswith("alice,10,10,True") and rows[2].startswith("bob,0,10,False")
    assert load_results(out / "alice_a1_policy_results.json")["name"] == "alice"
    assert not (out / "bob_a1_policy_results.json").exists()
    assert json.loads((out / "bob_gradescope.json").read_text())["score"] == 0


def test_bad_arguments_exit_2_with_a_message(tmp_path: Path) -> None:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run(
        [sys.executable, "-m", "course.grade", "a1", str(tmp_path / "nowhere")],
        capture_output=True, text=True, env=env, timeout=120,
    )  # fmt: skip
    assert done.returncode == 2 and "does not exist" in done.stderr
    training = tmp_path / "seeds.txt"
    training.write_text("7 8 9")
    done = subprocess.run(
        [sys.executable, "-m", "course.grade", "a1", str(SOLUTIONS / "a1"), "--episodes", "2",
         "--seeds-file", str(training)],
        capture_output=True, text=True, env=env, timeout=120,
    )  # fmt: skip
    assert done.returncode == 2 and "seed 7 is a training seed of the assignments" in done.stderr


def test_a3_command_line_tunes_and_writes_the_actor(tmp_path: Path) -> None:
    import importlib.util

    from course.checks.a3 import tune_main
    from fuzzy_agent import handcrafted_actor, load_actor

    path = SOLUTIONS / "a3" / "submission.py"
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
