"""Directory locks (envs.locks) with real processes, and the commands that take them."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from envs.locks import LOCK_FILE, DirectoryLock, DirectoryLockedError, is_stale, read_holder

REPO = Path(__file__).resolve().parents[1]

HOLD = textwrap.dedent(
    """
    import os, sys, time
    from envs.locks import DirectoryLock, DirectoryLockedError
    if len(sys.argv) > 3:  # a start line: wait for the go file, so racers start together
        print("ready", flush=True)
        while not os.path.exists(sys.argv[3]):
            time.sleep(0.005)
    try:
        with DirectoryLock(sys.argv[1]):
            print("locked", flush=True)
            time.sleep(float(sys.argv[2]))
    except DirectoryLockedError:
        print("busy", flush=True)
    """
)


def hold(directory: Path, seconds: float, go: Path | None = None) -> subprocess.Popen[str]:
    """A process that takes the lock of ``directory`` and holds it for ``seconds``.

    With ``go``, it prints "ready" and waits for the file ``go`` before it tries.
    """
    return subprocess.Popen(
        [sys.executable, "-c", HOLD, str(directory), str(seconds), *([str(go)] if go else [])],
        stdout=subprocess.PIPE, text=True, cwd=REPO,
    )  # fmt: skip


def wait_locked(process: subprocess.Popen[str]) -> None:
    assert process.stdout is not None
    assert process.stdout.readline().strip() == "locked"


def dead_pid() -> int:
    """The pid of a process that has exited (and been reaped)."""
    process = subprocess.Popen([sys.executable, "-c", "pass"])
    process.wait()
    return process.pid


def write_stale_lock(directory: Path, pid: int, process_start: int | None = None) -> Path:
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / LOCK_FILE
    path.write_text(json.dumps({"pid": pid, "host": socket.gethostname(),
                                "started": "2026-12-16T00:00:00", "command": "old run",
                                "token": "stale", "process_start": process_start}))  # fmt: skip
    return path


def test_second_process_is_refused_naming_the_holder_and_a_killed_holder_is_recovered(
    tmp_path: Path,
) -> None:
    holder = hold(tmp_path / "run", 60)
    try:
        wait_locked(holder)
        with pytest.raises(DirectoryLockedError) as caught:
            DirectoryLock(tmp_path / "run", "run directory").acquire()
        message = str(caught.value)
        assert f"pid {holder.pid} on host {socket.gethostname()} since " in message
        assert "run directory" in message and str(tmp_path / "run") in message
        holder.send_signal(signal.SIGKILL)  # leaves its lock file behind
        holder.wait()
        assert (tmp_path / "run" / LOCK_FILE).exists()
        with DirectoryLock(tmp_path / "run") as lock:
            recorded = read_holder(lock.path)
            assert recorded is not None and recorded.pid == os.getpid()
        assert not (tmp_path / "run" / LOCK_FILE).exists()
    finally:
        holder.kill()
        holder.wait()


def test_a_stale_lock_is_recovered_by_exactly_one_of_many_racing_processes(
    tmp_path: Path,
) -> None:
    write_stale_lock(tmp_path / "run", dead_pid())
    go = tmp_path / "go"
    racers = [hold(tmp_path / "run", 5, go) for _ in range(6)]
    for racer in racers:
        assert racer.stdout is not None and racer.stdout.readline().strip() == "ready"
    go.write_text("")
    outputs = [racer.communicate(timeout=60)[0].split() for racer in racers]
    assert sorted(outputs) == [["busy"]] * 5 + [["locked"]]
    assert not (tmp_path / "run" / LOCK_FILE).exists()
    assert sorted(p.name for p in (tmp_path / "run").iterdir()) == []


def test_a_reused_pid_is_stale_and_a_live_holder_or_other_host_is_not(tmp_path: Path) -> None:
    path = write_stale_lock(tmp_path, os.getpid(), process_start=1)  # alive, but not us
    holder = read_holder(path)
    assert holder is not None and is_stale(holder)
    with DirectoryLock(tmp_path):
        live = read_holder(path)
        assert live is not None and not is_stale(live)
    other = json.loads(write_stale_lock(tmp_path, dead_pid()).read_text())
    path.write_text(json.dumps({**other, "host": "elsewhere"}))
    with pytest.raises(DirectoryLockedError, match="on host elsewhere"):
        DirectoryLock(tmp_path).acquire()


def test_lock_is_reentrant_and_never_removes_another_holding(tmp_path: Path) -> None:
    with DirectoryLock(tmp_path) as outer:
        with DirectoryLock(tmp_path):
            pass
        assert outer.path.exists()  # the inner release kept the outer holding
    assert not outer.path.exists()
    (tmp_path / "file").write_text("x")
    with pytest.raises(NotADirectoryError, match="is a file"):
        DirectoryLock(tmp_path / "file").acquire()
    with pytest.raises(DirectoryLockedError, match="not a lock file"):
        (tmp_path / LOCK_FILE).write_text("garbage")
        DirectoryLock(tmp_path).acquire()


def test_fuzzy_train_refuses_a_locked_run_dir_and_writes_nothing(tmp_path: Path) -> None:
    holder = hold(tmp_path / "run", 60)
    try:
        wait_locked(holder)
        second = subprocess.run(
            [sys.executable, "-m", "fuzzy_agent", "train", "--run-dir", str(tmp_path / "run"),
             "--population", "3", "--generations", "1", "--trials", "1", "--no-progress"],
            capture_output=True, text=True, cwd=REPO, timeout=120,
        )  # fmt: skip
        assert second.returncode == 2, second.stderr
        assert f"is in use by pid {holder.pid}" in second.stderr
        assert "Traceback" not in second.stderr
        assert [p.name for p in (tmp_path / "run").iterdir()] == [LOCK_FILE]
    finally:
        holder.kill()
        holder.wait()


def test_compare_refuses_a_locked_results_folder_and_writes_nothing(tmp_path: Path) -> None:
    holder = hold(tmp_path / "out", 60)
    try:
        wait_locked(holder)
        second = subprocess.run(
            [sys.executable, "-m", "baselines.compare", "--preset", "micro", "--agents",
             "random", "--output-dir", str(tmp_path / "out"), "--workers", "1"],
            capture_output=True, text=True, cwd=REPO, timeout=120,
        )  # fmt: skip
        assert second.returncode == 2, second.stderr
        assert f"results folder {tmp_path / 'out'} is in use by pid {holder.pid}" in second.stderr
        assert [p.name for p in (tmp_path / "out").iterdir()] == [LOCK_FILE]
    finally:
        holder.kill()
        holder.wait()


def test_two_concurrent_trainings_on_one_run_dir_never_both_run(tmp_path: Path) -> None:
    command = [sys.executable, "-m", "fuzzy_agent", "train", "--run-dir", str(tmp_path / "run"),
               "--population", "3", "--generations", "2", "--trials", "1", "--no-progress",
               "--budget-steps", "None", "--eval-every", "0"]  # fmt: skip
    runs = [subprocess.Popen(command, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True) for _ in range(2)]  # fmt: skip
    results = [(run.wait(timeout=300), run.stderr.read() if run.stderr else "") for run in runs]
    codes = sorted(code for code, _ in results)
    assert codes == [0, 2], results
    assert any("is in use by pid" in err for _, err in results)
    assert not (tmp_path / "run" / LOCK_FILE).exists()
