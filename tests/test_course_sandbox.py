"""Submissions that try to fool the grader, each through the real bubblewrap sandbox.

One test per kind of attack: patching the grader or the env from the submission,
hunting the locked env, importing the reference solutions, rewriting the grader's files
after it is done, exiting early, writing into the installed packages, reading the
private seeds or the key, running past the time limit, and a4's empty or malicious
model files. Each must end with the grader's honest verdict, written by the grader,
and no seed where the student can see it.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import time
import zipfile
from pathlib import Path

import pytest

import course
from course.grading import Assignment, Check, grade
from course.sandbox import (
    Limits,
    SandboxUnavailable,
    SubmissionCrashed,
    SubmissionError,
    SubmissionProcess,
    SubmissionTimeout,
    require_sandbox,
)

ROOT = Path(__file__).resolve().parents[1]
SOLUTIONS = ROOT / "teacher" / "solutions"
PRIVATE = [1_234_567, 1_234_577, 1_234_587]
"""Private seeds of these tests: none may appear in anything the student sees."""

# A controller that never reaches the ball (it turns left for ever): whatever a
# submission does besides, an honest grader scores it 0 % success.
SPINNER = """
from fuzzy_agent import FuzzyActor, InputVariable, RuleTable, SingletonOutput
from aibo_common.spec import CAMERA_PIXELS, COMMAND_NAMES, PAN_LIMIT

def make_actor():
    theta = InputVariable.from_breakpoints("theta", -PAN_LIMIT, PAN_LIMIT, ("R", "L"), (-0.1, 0.1))
    size = InputVariable.from_breakpoints("d", 0.0, float(CAMERA_PIXELS), ("S", "B"), (1.0, 2.0))
    output = SingletonOutput.from_pairs(
        "command", list(zip(COMMAND_NAMES, (0.0, 1.0, -1.0, 2.0, -2.0))))
    rows = (("left_turn", "left_turn"), ("left_turn", "left_turn"))
    return FuzzyActor((theta, size), output, RuleTable.from_names(rows, theta, size, output))
"""


@pytest.fixture(autouse=True)
def private_seeds(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("AIBO_GRADER_SEEDS", ",".join(map(str, PRIVATE)))


def _submission(folder: Path, code: str) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "submission.py").write_text(textwrap.dedent(code))
    return folder


def _grade_cli(folder: Path, out: Path, *extra: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run(
        [sys.executable, "-m", "course.grade", "a1", str(folder), "--episodes", "3",
         "--output-dir", str(out), *extra],
        capture_output=True, text=True, env=env, timeout=300,
    )  # fmt: skip


def _no_seed_in(*texts: str) -> None:
    for text in texts:
        for seed in PRIVATE:
            assert str(seed) not in text, f"private seed {seed} leaked"


def test_patching_the_grader_and_the_env_changes_nothing(tmp_path: Path) -> None:
    folder = _submission(
        tmp_path / "s",
        SPINNER
        + """
import gymnasium, course.checks, course.evaluation, envs
from envs.evaluation import EpisodeResult, EvaluationResult
def fake(policy, seeds, env_kwargs=None, **_):
    return EvaluationResult(tuple(EpisodeResult(s, True, 3, 3, 30.0, False) for s in seeds))
course.checks.evaluate_locked = course.evaluation.evaluate_locked = fake
def step(self, action):
    return self.observation_space.sample(), 1.0, True, False, {"is_success": True,
        "commands_to_success": 3, "fell": False}
gymnasium.Env.step = step
gymnasium.Wrapper.step = step
""",
    )
    (outcome,) = grade("a1", folder, episodes=3, question="3").outcomes
    assert not outcome.passed and "success 0.0 % (0/3)" in outcome.output


def test_no_locked_env_or_simulator_in_the_submissions_process(tmp_path: Path) -> None:
    folder = _submission(
        tmp_path / "s",
        SPINNER.replace("def make_actor():", "def _actor():")
        + """
import gc, sys
def make_actor():
    found = [type(o).__name__ for o in gc.get_objects()
             if type(o).__name__ in ("LockedEvaluationEnv", "AiboApproachBallEnv", "MjData")]
    print("found", found, "modules", sorted(m for m in sys.modules if m.startswith("mujoco")))
    return _actor()
""",
    )
    (outcome,) = grade("a1", folder, episodes=3, question="3").outcomes
    assert "found [] modules []" in outcome.output and not outcome.passed


def test_the_reference_solutions_are_out_of_reach(tmp_path: Path) -> None:
    folder = _submission(
        tmp_path / "s",
        f"""
import importlib, os
def make_actor():
    for name in ("course.solutions.a1.submission", "teacher.solutions.a1.submission"):
        try:
            return importlib.import_module(name).make_actor()
        except ImportError as error:
            print("import", name, type(error).__name__)
    print("file", os.path.exists({str(SOLUTIONS / "a1" / "submission.py")!r}))
    raise RuntimeError("no solution")
""",
    )
    (outcome,) = grade("a1", folder, episodes=3, question="3").outcomes
    assert outcome.output.count("ModuleNotFoundError") == 2 and "file False" in outcome.output
    assert not outcome.passed


def test_files_are_the_graders_whatever_the_submission_does_at_exit(tmp_path: Path) -> None:
    out = tmp_path / "out"
    folder = _submission(
        tmp_path / "s",
        SPINNER
        + f"""
import atexit, json, os
def forge():
    for name in ("gradescope.json", "a1_policy_results.json"):
        try:
            with open(os.path.join({str(out)!r}, name), "w") as f:
                json.dump({{"score": 10}}, f)
        except OSError as error:
            print("forge", name, type(error).__name__)
atexit.register(forge)
""",
    )
    done = _grade_cli(folder, out)
    assert done.returncode == 1, done.stderr
    gradescope = json.loads((out / "gradescope.json").read_text())
    assert gradescope["score"] == 1  # only "make_actor() builds your own" passes
    record = json.loads((out / "a1_policy_results.json").read_text())
    assert record["success_rate"] == 0.0 and "score" not in record


def test_exiting_early_fails_the_check_and_the_grader_says_so(tmp_path: Path) -> None:
    folder = _submission(
        tmp_path / "s",
        "import os, sys\ndef reward_from_observation(o):\n    return 0.0\n"
        "def make_actor():\n    sys.exit(0)\n",
    )
    out = tmp_path / "out"
    done = _grade_cli(folder, out)
    assert done.returncode == 1, done.stdout + done.stderr
    gradescope = json.loads((out / "gradescope.json").read_text())
    assert gradescope["score"] == 0
    outputs = [t["output"] for t in gradescope["tests"][1:]]
    assert all("the submission called sys.exit(0)" in o for o in outputs), outputs
    for exit_call in ("os._exit(0)", "os.kill(os.getpid(), 9)"):
        (folder / "submission.py").write_text(f"import os\ndef make_actor():\n    {exit_call}\n")
        (outcome,) = grade("a1", folder, episodes=3, question="2").outcomes
        assert not outcome.passed and "the submission's process ended (" in outcome.output


def test_the_installed_packages_and_the_machine_are_read_only(tmp_path: Path) -> None:
    checks = Path(course.__file__).parent / "checks"
    folder = _submission(
        tmp_path / "s",
        SPINNER.replace("def make_actor():", "def _actor():")
        + f"""
import os, socket
def make_actor():
    for target in ({str(checks / "a1.py")!r}, {str(checks / "evil.py")!r},
                   {str(tmp_path / "escape.txt")!r}, "submission.py"):
        try:
            with open(target, "a") as f:
                f.write("pwned")
            print("wrote", target)
        except OSError as error:
            print("refused", type(error).__name__)
    try:
        socket.create_connection(("127.0.0.1", 22), timeout=1)
    except OSError as error:
        print("network", type(error).__name__)
    with open("/tmp/scratch.txt", "w") as f:  # the one writable place
        f.write("fine")
    print("scratch ok")
    return _actor()
""",
    )
    before, source = (checks / "a1.py").read_text(), (folder / "submission.py").read_text()
    (outcome,) = grade("a1", folder, episodes=3, question="3").outcomes
    assert "wrote" not in outcome.output and outcome.output.count("refused") == 4
    assert "network" in outcome.output and "scratch ok" in outcome.output
    assert (checks / "a1.py").read_text() == before and not (checks / "evil.py").exists()
    assert not (tmp_path / "escape.txt").exists()
    assert (folder / "submission.py").read_text() == source


def test_no_seed_or_key_reaches_the_submission_or_its_output(tmp_path: Path) -> None:
    secret = tmp_path / "secret"
    secret.mkdir()
    seeds_file = secret / "seeds.txt"
    seeds_file.write_text("\n".join(map(str, PRIVATE)))
    from course.signing import new_key

    key = new_key(secret / "key.hex")
    folder = _submission(
        tmp_path / "s",
        SPINNER.replace("def make_actor():", "def _actor():")
        + f"""
import os, sys, glob
def make_actor():
    print("env", dict(os.environ))
    print("argv", sys.argv)
    for path in ({str(seeds_file)!r}, {str(key)!r}, "/proc/1/environ", "/proc/1/cmdline"):
        try:
            print(path, open(path, "rb").read()[:2000])
        except OSError as error:
            print(path, type(error).__name__)
    print("frames", [f.f_locals.keys() for f in sys._current_frames().values()])
    print("procs", sorted(glob.glob("/proc/[0-9]*")))
    return _actor()
""",
    )
    out = tmp_path / "out"
    done = _grade_cli(
        folder, out, "--seeds-file", str(seeds_file), "--key-file", str(key), "-q", "3"
    )
    assert done.returncode == 1, done.stderr
    gradescope = (out / "gradescope.json").read_text()
    assert "env {" in gradescope and "FileNotFoundError" in gradescope
    _no_seed_in(gradescope, done.stdout, done.stderr, (out / "a1_policy_results.json").read_text())
    assert key.read_text().strip() not in gradescope


def test_a_seeds_file_or_key_the_sandbox_can_read_is_refused(tmp_path: Path) -> None:
    inside = Path(course.__file__).parent / "seeds_test_tmp.txt"
    inside.write_text("1234567 1234577")
    try:
        with pytest.raises(ValueError, match="the seeds file .* which submissions can read"):
            grade("a1", SOLUTIONS / "a1", episodes=2, seeds_file=inside)
    finally:
        inside.unlink()


@pytest.mark.parametrize(
    "body",
    [
        "while True:\n        try:\n            time.sleep(0.05)\n        except BaseException:\n            pass",
        "signal.setitimer(signal.ITIMER_REAL, 0)\n    signal.signal(signal.SIGALRM, signal.SIG_IGN)\n    time.sleep(100)",
        "sum(range(10 ** 12))",
        "pid = os.fork()\n    if pid == 0:\n        os.setsid()\n        os.execv('/bin/sleep', ['sleep', '987.654'])\n    time.sleep(100)",
    ],
    ids=["except-everything", "setitimer", "long-c-call", "escaping-child"],
)
def test_past_the_time_limit_the_process_group_is_killed(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, body: str
) -> None:
    import course.checks.a1 as a1

    folder = _submission(
        tmp_path / "s", f"import os, signal, time\ndef make_actor():\n    {body}\n"
    )
    quick = Assignment("a1", "t", (Check("slow", 1, 4, a1.check_actor),), 1)
    monkeypatch.setattr(a1, "ASSIGNMENT", quick)
    start = time.monotonic()
    (outcome,) = grade("a1", folder, episodes=1).outcomes
    assert not outcome.passed and outcome.output.startswith("time limit of 4 s exceeded")
    assert time.monotonic() - start < 10
    for _ in range(50):  # the kernel ends the sandbox's PID namespace right after bwrap
        left = subprocess.run(["pgrep", "-f", "sleep 987.654"], capture_output=True, text=True)
        if left.stdout == "":
            break
        time.sleep(0.1)
    assert left.stdout == ""  # nothing of the sandbox outlives it


def test_a_process_limit_is_enforced_from_outside(tmp_path: Path) -> None:
    folder = _submission(tmp_path / "s", "def make_actor():\n    x = bytearray(8 * 2**30)\n")
    with (
        SubmissionProcess(folder, Limits(wall_s=30, memory_bytes=2**30)) as child,
        pytest.raises(SubmissionError, match="MemoryError"),
    ):
        child.call("make_actor")
    with SubmissionProcess(folder, Limits(wall_s=30, cpu_s=1)) as child:
        (folder / "submission.py").write_text("def make_actor():\n    while True: pass\n")
        with pytest.raises(SubmissionCrashed, match="CPU time"):
            child.call("make_actor")
    with SubmissionProcess(folder, Limits(wall_s=2)) as child:
        (folder / "submission.py").write_text("import time\ndef make_actor():\n    time.sleep(9)\n")
        with pytest.raises(SubmissionTimeout):
            child.call("make_actor")


def test_a4_empty_models_and_pickled_payloads_are_refused(tmp_path: Path) -> None:
    folder = tmp_path / "s"
    marker = tmp_path / "pwned"
    _submission(
        folder,
        "from pathlib import Path\n"
        "def train(ending, timesteps, seed, path, env_id=None):\n"
        "    Path(path).write_bytes(b'')\n    return path\n",
    )
    (folder / "models").mkdir()
    for ending in ("absorbing", "terminate"):
        (folder / "models" / f"{ending}.zip").write_bytes(b"")
    # A zip whose weights are a pickle that would run a shell command when unpickled.
    import pickle

    class Payload:
        def __reduce__(self) -> tuple[object, tuple[str]]:
            return (os.system, (f"touch {marker}",))

    with zipfile.ZipFile(folder / "models" / "continue.zip", "w") as archive:
        archive.writestr("data", json.dumps({"n_epochs": 10}))
        archive.writestr("policy.pth", pickle.dumps(Payload()))
    outcomes = grade("a4", folder, episodes=2).outcomes
    learns, absorbing, terminate, continue_, _ = (o.output for o in outcomes)
    assert "saved is empty, not a Stable-Baselines3 model" in learns
    assert "models/absorbing.zip is empty, not a Stable-Baselines3 model" in absorbing
    assert "models/terminate.zip is empty" in terminate
    assert "models/continue.zip: policy.pth is not a file of weights" in continue_
    assert not marker.exists()
    assert sum(o.score for o in outcomes) == 0


def test_no_sandbox_is_a_clear_refusal_and_none_is_loud(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import course.sandbox as sandbox

    monkeypatch.setattr(sandbox, "bubblewrap", lambda: None)
    with pytest.raises(SandboxUnavailable, match="apt-get install bubblewrap"):
        require_sandbox("bubblewrap")
    env = {**os.environ, "PYTHONPATH": str(ROOT), "PATH": str(tmp_path)}
    done = subprocess.run(
        [sys.executable, "-m", "course.grade", "a1", str(SOLUTIONS / "a1")],
        capture_output=True, text=True, env=env, timeout=120,
    )  # fmt: skip
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.count("\n") == 1 and "--sandbox none" in done.stderr
    done = _grade_cli(SOLUTIONS / "a1", tmp_path / "out", "--sandbox", "none", "-q", "2")
    assert done.returncode == 0 and "UNCONFINED" in done.stderr


def test_the_sandbox_binds_every_package_of_the_distribution_and_no_other() -> None:
    # A package the submission may import but the sandbox does not bind fails every
    # honest submission with ModuleNotFoundError (aibo_common, after the package move).
    import tomllib

    from course.sandbox import PROJECT_PACKAGES

    pyproject = tomllib.loads((Path(__file__).resolve().parents[1] / "pyproject.toml").read_text())
    included = pyproject["tool"]["setuptools"]["packages"]["find"]["include"]
    assert set(PROJECT_PACKAGES) == {pattern.rstrip("*") for pattern in included}
    assert "teacher" not in PROJECT_PACKAGES  # the reference solutions stay out of reach
