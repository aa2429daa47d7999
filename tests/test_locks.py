"""Directory locks (aibo_common.locks) with real processes, and the commands that take them."""

from __future__ import annotations

import json
import os
import re
import signal
import socket
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from aibo_common import locks
from aibo_common.locks import LOCK_FILE, DirectoryLock, DirectoryLockedError, is_stale, read_holder

REPO = Path(__file__).resolve().parents[1]

HOLD = textwrap.dedent(
    """
    import os, sys, time
    from aibo_common.locks import DirectoryLock, DirectoryLockedError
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


@pytest.mark.slow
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


# --- the pieces, one at a time (in-process) ----------------------------------------------


def _lock_dir_names(directory: Path) -> list[str]:
    return sorted(path.name for path in directory.iterdir())


def test_without_hard_links_the_exclusive_create_fallback_locks_the_same_way(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def no_links(source: object, target: object) -> None:
        raise PermissionError(1, "hard links not supported here")

    monkeypatch.setattr(locks.os, "link", no_links)
    with DirectoryLock(tmp_path / "run") as lock:
        recorded = read_holder(lock.path)
        assert recorded is not None and recorded.pid == os.getpid()
        assert recorded.token == locks._HELD[lock.path.resolve()][0]
        assert _lock_dir_names(tmp_path / "run") == [LOCK_FILE]  # no temporary left
    assert not (tmp_path / "run").exists()  # created by the lock, empty: removed
    # A live holder's lock (this pid under another token) is refused, through the fallback.
    write_stale_lock(tmp_path / "busy", os.getpid(), locks._process_start(os.getpid()))
    with pytest.raises(DirectoryLockedError, match=f"in use by pid {os.getpid()} on host"):
        DirectoryLock(tmp_path / "busy").acquire()
    assert _lock_dir_names(tmp_path / "busy") == [LOCK_FILE]
    assert json.loads((tmp_path / "busy" / LOCK_FILE).read_text())["token"] == "stale"


def test_create_makes_the_file_once_with_its_text(tmp_path: Path) -> None:
    path = tmp_path / LOCK_FILE
    assert locks._create(path, "first\n") is True
    assert locks._create(path, "second\n") is False
    assert path.read_text() == "first\n"
    assert _lock_dir_names(tmp_path) == [LOCK_FILE]


def test_recover_removes_the_stale_lock_but_puts_a_fresh_one_back(tmp_path: Path) -> None:
    path = write_stale_lock(tmp_path, dead_pid())
    stale = read_holder(path)
    assert stale is not None
    locks._recover(path, stale)
    assert _lock_dir_names(tmp_path) == []
    locks._recover(path, stale)  # already gone (another recoverer won): nothing happens
    fresh = json.loads(write_stale_lock(tmp_path, os.getpid()).read_text())
    path.write_text(json.dumps({**fresh, "token": "fresh"}))
    locks._recover(path, stale)  # judged stale, but what is there now is a fresh lock
    assert json.loads(path.read_text())["token"] == "fresh"
    assert _lock_dir_names(tmp_path) == [LOCK_FILE]  # the claimed copy is removed
    path.write_text("not json")  # unreadable when renamed: removed, nothing put back
    locks._recover(path, stale)
    assert _lock_dir_names(tmp_path) == []


def test_process_start_and_liveness_of_real_pids() -> None:
    fields = Path("/proc/self/stat").read_text().rsplit(")", 1)[1].split()
    assert locks._process_start(os.getpid()) == int(fields[19])  # starttime, field 22
    gone = dead_pid()
    assert locks._process_start(gone) is None
    assert locks._pid_alive(os.getpid()) and not locks._pid_alive(gone)


def test_read_holder_of_a_missing_or_foreign_file(tmp_path: Path) -> None:
    assert read_holder(tmp_path / LOCK_FILE) is None
    (tmp_path / LOCK_FILE).write_text('{"pid": 1}')
    with pytest.raises(DirectoryLockedError) as caught:
        read_holder(tmp_path / LOCK_FILE)
    message = str(caught.value)
    assert message.startswith(f"{tmp_path / LOCK_FILE} is not a lock file this code wrote (")
    assert message.endswith(f"); if no process uses {tmp_path}, remove {tmp_path / LOCK_FILE}")


def test_a_lock_of_an_existing_or_non_empty_folder_keeps_the_folder(tmp_path: Path) -> None:
    with DirectoryLock(tmp_path / "made") as lock:
        (tmp_path / "made" / "result.json").write_text("{}")
        assert lock.path == tmp_path / "made" / LOCK_FILE
    assert _lock_dir_names(tmp_path / "made") == ["result.json"]  # wrote something: kept
    (tmp_path / "there").mkdir()
    with DirectoryLock(tmp_path / "there"):
        pass
    assert (tmp_path / "there").is_dir()  # existed before: kept, even empty


def test_release_without_acquire_and_a_vanished_lock_file_are_harmless(tmp_path: Path) -> None:
    DirectoryLock(tmp_path).release()  # never acquired: nothing to do
    with DirectoryLock(tmp_path) as lock:
        lock.path.unlink()  # someone removed it
    assert _lock_dir_names(tmp_path) == []
    with DirectoryLock(tmp_path) as lock:
        lock.path.write_text("garbage")  # someone overwrote it: left alone
    assert (tmp_path / LOCK_FILE).read_text() == "garbage"
    assert lock.path.resolve() not in locks._HELD


def test_a_lock_that_keeps_changing_hands_is_reported_as_contended(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    attempts: list[Path] = []

    def never(path: Path, text: str) -> bool:
        attempts.append(path)
        return False

    monkeypatch.setattr(locks, "_create", never)
    monkeypatch.setattr(locks, "read_holder", lambda path: None)  # gone again each time
    with pytest.raises(DirectoryLockedError) as caught:
        DirectoryLock(tmp_path, "results folder").acquire()
    assert str(caught.value) == f"could not lock results folder {tmp_path}: contended"
    assert len(attempts) == 10


def test_the_holder_record_describes_this_process(tmp_path: Path) -> None:
    with DirectoryLock(tmp_path) as lock:
        recorded = read_holder(lock.path)
    assert recorded is not None
    assert (recorded.pid, recorded.host) == (os.getpid(), socket.gethostname())
    assert recorded.process_start == locks._process_start(os.getpid())
    assert recorded.command.startswith(Path(sys.executable).name + " ")
    assert len(recorded.token) == 32 and recorded.started[:2] == "20"
    assert recorded.describe() == (
        f"pid {recorded.pid} on host {recorded.host} since {recorded.started} ({recorded.command})"
    )


def test_lock_details_nested_folder_start_time_depth_and_the_fallbacks_mode(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import re

    with DirectoryLock(tmp_path / "a" / "b" / "run") as lock:  # parents created
        recorded = read_holder(lock.path)
        assert recorded is not None
        assert re.fullmatch(r"20\d\d-[01]\d-[0-3]\dT[0-2]\d:[0-5]\d:[0-5]\d", recorded.started)
        with DirectoryLock(tmp_path / "a" / "b" / "run"):
            with DirectoryLock(tmp_path / "a" / "b" / "run"):
                pass
            assert lock.path.exists()  # depth 3 -> 2 -> 1: still held
        assert lock.path.exists()
    assert not lock.path.exists()

    def no_links(source: object, target: object) -> None:
        raise PermissionError(1, "hard links not supported here")

    monkeypatch.setattr(locks.os, "link", no_links)
    old = os.umask(0o022)
    try:
        assert locks._create(tmp_path / "x.lock", "held\n")
    finally:
        os.umask(old)
    assert (tmp_path / "x.lock").stat().st_mode & 0o777 == 0o644


def test_liveness_probe_sends_no_signal_and_the_start_time_survives_a_paren_in_the_name() -> None:
    # A child with SIGHUP at its default action (a nohup'd parent passes it on ignored):
    # a probe that sent a real signal would end it. Then it renames itself "x) 1 2 (y",
    # which /proc/PID/stat shows inside the parentheses of field 2.
    child = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent("""
            import ctypes, signal, sys, time
            signal.signal(signal.SIGHUP, signal.SIG_DFL)
            print("ready", flush=True)
            sys.stdin.readline()
            ctypes.CDLL(None).prctl(15, b"x) 1 2 (y", 0, 0, 0)  # PR_SET_NAME
            print("renamed", flush=True)
            time.sleep(30)
        """)],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        assert child.stdout is not None and child.stdin is not None
        assert child.stdout.readline() == "ready\n"
        started = locks._process_start(child.pid)
        assert started is not None
        assert locks._pid_alive(child.pid)
        child.stdin.write("\n")
        child.stdin.flush()
        assert child.stdout.readline() == "renamed\n"
        assert "(x) 1 2 (y)" in Path(f"/proc/{child.pid}/stat").read_text()
        assert locks._process_start(child.pid) == started
        assert child.poll() is None  # the probe did not signal it
    finally:
        child.kill()
        child.wait()


def test_messages_name_a_directory_by_default(tmp_path: Path) -> None:
    (tmp_path / "file").write_text("")
    with pytest.raises(NotADirectoryError) as caught:
        DirectoryLock(tmp_path / "file").acquire()
    assert str(caught.value) == f"directory {tmp_path / 'file'} is a file, not a directory"


def test_recover_leaves_a_third_processs_lock_taken_while_putting_one_back(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = write_stale_lock(tmp_path, dead_pid())
    stale = read_holder(path)
    assert stale is not None
    fresh = json.loads(path.read_text())
    path.write_text(json.dumps({**fresh, "token": "fresh"}))  # a fresh lock, judged stale
    rename = os.rename

    def rename_then_third_locks(source: Path, target: Path) -> None:
        rename(source, target)
        path.write_text(json.dumps({**fresh, "token": "third"}))  # the name is taken again

    monkeypatch.setattr(locks.os, "rename", rename_then_third_locks)
    locks._recover(path, stale)  # the put-back finds the name taken: the third's stays
    assert json.loads(path.read_text())["token"] == "third"
    assert _lock_dir_names(tmp_path) == [LOCK_FILE]


def _live_record(**changes: object) -> str:
    record = {"pid": os.getpid(), "host": socket.gethostname(), "started": "2026-01-01T00:00:00",
              "command": "python -m x", "token": "t", "process_start": None, **changes}  # fmt: skip
    return json.dumps(record)


@pytest.mark.parametrize(
    ("content", "reason"),
    [
        (_live_record(pid="1234"), "'pid' must be an integer in [1, 2147483647], got '1234'"),
        (_live_record(pid=2**70), "'pid' must be an integer in [1, 2147483647], got 1180591"),
        (_live_record(pid=-1), "'pid' must be an integer in [1, 2147483647], got -1"),
        (_live_record(pid=True), "'pid' must be an integer"),
        (_live_record(host=5), "'host' must be a string, got 5"),
        (_live_record(process_start="x"), "'process_start' must be an integer >= 0 or null"),
        (_live_record()[:-1] + ', "pid": 999999}', "the file has the key 'pid' twice"),
        ("[" * 100_000 + "]" * 100_000, "the file nests deeper than 32 levels"),
        (b"\xff\xfe\x00\x01", "the file is not UTF-8 text"),
        (None, "the file is a FIFO, not a file"),
    ],
)
def test_a_damaged_lock_is_refused_in_one_line_never_taken_over(
    tmp_path: Path, content: str | bytes | None, reason: str
) -> None:
    path = tmp_path / LOCK_FILE
    if content is None:
        os.mkfifo(path)  # read without blocking
    elif isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    with pytest.raises(DirectoryLockedError) as caught:
        DirectoryLock(tmp_path).acquire()
    message = str(caught.value)
    assert message.startswith(f"{path} is not a lock file this code wrote ({reason}")
    assert "\n" not in message and path.exists()


def test_fuzzy_train_on_a_lock_with_a_string_pid_exits_2_in_one_line(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / LOCK_FILE).write_text(_live_record(pid="1234"))
    done = subprocess.run(
        [sys.executable, "-m", "fuzzy_agent", "train", "--population", "3", "--trials", "1",
         "--generations", "1", "--no-progress", "--run-dir", str(run_dir)],
        capture_output=True, text=True, cwd=REPO, timeout=300,
    )  # fmt: skip
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert done.stderr.startswith(
        f"error: {run_dir / LOCK_FILE} is not a lock file this code wrote"
    )
    assert done.stderr.count("\n") == 1
    assert sorted(p.name for p in run_dir.iterdir()) == [LOCK_FILE]


def test_a_release_that_cannot_remove_the_lock_warns_and_keeps_the_real_error(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """A folder made read-only mid-run: the run's own error is what the user sees."""
    real_unlink = Path.unlink

    def unlink(self: Path, missing_ok: bool = False) -> None:
        if self.name == LOCK_FILE:
            raise PermissionError(13, "Permission denied", str(self))
        real_unlink(self, missing_ok=missing_ok)

    monkeypatch.setattr(Path, "unlink", unlink)
    with pytest.raises(PermissionError, match="summary.md"), DirectoryLock(tmp_path):
        raise PermissionError(13, "Permission denied", str(tmp_path / "summary.md"))
    assert capsys.readouterr().err == (
        f"warning: could not remove the lock {tmp_path / LOCK_FILE} (Permission denied); "
        "the next run takes it over\n"
    )


def test_a_folder_that_cannot_be_written_is_named(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("a file where a folder's parent should be")
    with pytest.raises(
        OSError, match=re.escape(f"cannot write in run directory {blocker / 'run'} ")
    ):
        DirectoryLock(blocker / "run", "run directory").acquire()
