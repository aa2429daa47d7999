"""``aibo_common.files`` (atomic writers) and ``aibo_common.processes`` (workers die with their parent).

The harness tests (``test_workers.py``, ``test_baselines_experiment.py``) use both through
the comparison; these check each mechanism on its own, so that breaking one of two
redundant mechanisms (the kernel's parent-death signal, the watchdog thread) is noticed.
"""

from __future__ import annotations

import os
import signal
import stat
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from aibo_common import files, processes

REPO = Path(__file__).resolve().parents[1]
linux_only = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="Linux prctl")


def _files_in(folder: Path) -> list[str]:
    return sorted(path.name for path in folder.iterdir())


def test_writers_write_exactly_and_leave_no_temporary_file(tmp_path: Path) -> None:
    target = tmp_path / "new" / "deeper" / "a.txt"  # parent folders are created
    assert files.write_text_atomic(target, "héllo\n") == target
    assert target.read_bytes() == "héllo\n".encode()
    assert files.write_bytes_atomic(tmp_path / "b.bin", b"\x00\x01") == tmp_path / "b.bin"
    assert (tmp_path / "b.bin").read_bytes() == b"\x00\x01"
    files.write_atomic(tmp_path / "c.bin", lambda stream: stream.write(b"xyz"), fsync=False)
    assert (tmp_path / "c.bin").read_bytes() == b"xyz"
    rows = [{"a": 1, "b": "x"}, {"a": 2}]
    assert files.write_csv_atomic(tmp_path / "d.csv", rows, ["a", "b"]) == tmp_path / "d.csv"
    assert (tmp_path / "d.csv").read_bytes() == b"a,b\n1,x\n2,\n"  # "\n" line ends, not "\r\n"
    assert _files_in(tmp_path) == ["b.bin", "c.bin", "d.csv", "new"]
    assert _files_in(target.parent) == ["a.txt"]


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path: Path) -> None:
    target = tmp_path / "keep.txt"
    target.write_text("old")

    def broken(stream: object) -> None:
        raise RuntimeError("disk on fire")

    with pytest.raises(RuntimeError, match="disk on fire"):
        files.write_atomic(target, broken)
    with pytest.raises(ValueError, match="fields not in fieldnames: 'c'"):
        files.write_csv_atomic(target, [{"c": 1}], ["a"])
    with pytest.raises(KeyboardInterrupt), files.atomic_path(target) as temporary:
        temporary.write_text("half")
        raise KeyboardInterrupt  # BaseException too: a Ctrl-C mid-write
    assert target.read_text() == "old"
    assert _files_in(tmp_path) == ["keep.txt"]


def test_a_folder_that_cannot_be_written_names_the_file_wanted(tmp_path: Path) -> None:
    """Not the temporary name: the file the caller asked for, its folder and the reason."""
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    target = blocker / "summary.md"
    with pytest.raises(OSError) as caught:
        files.write_text_atomic(target, "x")
    assert f"] cannot write {target} in the folder {blocker} (File exists)" in str(caught.value)
    assert isinstance(caught.value, FileExistsError) and blocker.read_text() == "not a folder"


def test_atomic_path_keeps_the_suffix_and_gives_normal_permissions(tmp_path: Path) -> None:
    with files.atomic_path(tmp_path / "model.zip") as temporary:
        assert temporary.suffix == ".zip" and temporary.parent == tmp_path
        assert temporary.name.startswith(".model.zip.")
        temporary.write_bytes(b"z")
    old = os.umask(0o027)
    try:
        files.write_text_atomic(tmp_path / "perm.txt", "p")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "perm.txt").stat().st_mode) == 0o640  # 0666 less 027
    assert stat.S_IMODE((tmp_path / "model.zip").stat().st_mode) == 0o666 & ~old
    assert os.umask(old) == old  # reading the umask left it as it was


def test_save_figure_atomic_writes_the_format_of_the_suffix(tmp_path: Path) -> None:
    from matplotlib.figure import Figure

    figure = Figure(figsize=(1, 1))
    figure.add_subplot().plot([0, 1])
    files.save_figure_atomic(figure, tmp_path / "f.png", dpi=20)
    files.save_figure_atomic(figure, tmp_path / "f.svg")
    assert (tmp_path / "f.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"<svg" in (tmp_path / "f.svg").read_bytes()[:400]
    assert _files_in(tmp_path) == ["f.png", "f.svg"]


def _python(code: str, *, timeout: float = 60) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                          text=True, timeout=timeout, env=env)  # fmt: skip


@linux_only
def test_the_parent_death_signal_is_sigkill() -> None:
    result = _python("""
        import ctypes, signal
        from aibo_common import processes
        libc = ctypes.CDLL(None, use_errno=True)
        value = ctypes.c_int(-1)
        libc.prctl(2, ctypes.byref(value), 0, 0, 0)  # PR_GET_PDEATHSIG
        print(value.value)
        processes._set_parent_death_signal()
        libc.prctl(2, ctypes.byref(value), 0, 0, 0)
        print(value.value)
    """)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["0", str(int(signal.SIGKILL))]


def _worker_of_a_dying_parent(tmp_path: Path, *, kernel_signal: bool) -> tuple[float, int]:
    """Start parent -> worker, kill the parent; seconds until the worker is gone, its pid."""
    pid_file = tmp_path / "worker.pid"
    worker = f"""
        import os, sys, time
        from aibo_common import processes
        if not {kernel_signal}:
            processes._set_parent_death_signal = lambda: None  # the watchdog alone
        processes.become_worker(int(sys.argv[1]))
        open({str(pid_file)!r}, "w").write(str(os.getpid()))
        time.sleep(60)
    """
    parent = f"""
        import os, subprocess, sys, time
        subprocess.Popen([sys.executable, "-c", {textwrap.dedent(worker)!r}, str(os.getpid())])
        time.sleep(60)
    """
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    process = subprocess.Popen([sys.executable, "-c", textwrap.dedent(parent)], env=env)
    try:
        deadline = time.monotonic() + 60
        while not pid_file.exists() or not pid_file.read_text():
            assert time.monotonic() < deadline, "the worker never started"
            time.sleep(0.05)
        worker_pid = int(pid_file.read_text())
        os.kill(process.pid, signal.SIGKILL)
        process.wait()
        killed = time.monotonic()
        while Path(f"/proc/{worker_pid}").exists() and _state(worker_pid) != "Z":
            assert time.monotonic() - killed < 30, "the worker outlived its parent by 30 s"
            time.sleep(0.02)
        return time.monotonic() - killed, worker_pid
    finally:
        if process.poll() is None:
            process.kill()


def _state(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return "gone"


@linux_only
@pytest.mark.parametrize("kernel_signal", [True, False], ids=["prctl", "watchdog"])
def test_a_worker_exits_when_its_parent_is_killed(tmp_path: Path, kernel_signal: bool) -> None:
    seconds, _ = _worker_of_a_dying_parent(tmp_path, kernel_signal=kernel_signal)
    assert seconds < 20  # the watchdog polls every 0.25 s; a loaded machine is slow


def test_a_worker_whose_parent_is_already_gone_exits_at_once() -> None:
    # A pid that is not the parent: as if the parent died before become_worker ran.
    result = _python("""
        import os, time
        from aibo_common import processes
        processes.become_worker(os.getppid() + 123456)
        time.sleep(30)
        print("still running")
    """)
    assert result.returncode == 1 and "still running" not in result.stdout


def test_a_worker_ignores_ctrl_c_unless_told_not_to() -> None:
    code = """
        import os, signal, time
        from aibo_common import processes
        # Python's own handler, whatever this process inherited (nohup and background
        # jobs start with SIGINT ignored).
        signal.signal(signal.SIGINT, signal.default_int_handler)
        processes.become_worker(os.getppid(), ignore_interrupt={flag})
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.5)
        print("survived")
    """
    ignored = _python(code.format(flag=True))
    assert ignored.returncode == 0 and "survived" in ignored.stdout
    stopped = _python(code.format(flag=False))
    assert stopped.returncode != 0 and "KeyboardInterrupt" in stopped.stderr


def test_the_watchdog_polls_often() -> None:
    assert 0 < processes.PARENT_POLL_S <= 0.5
    assert 128 + int(signal.SIGINT) == processes.INTERRUPTED_EXIT_STATUS


@linux_only
def test_the_mechanisms_in_this_process_and_their_restoration(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # In-process (mutation testing maps a function to the tests that run it in-process);
    # the watchdog thread is recorded, not started: it would end this test process.
    import ctypes

    started: list[dict[str, object]] = []

    class RecordedThread:
        def __init__(self, **kwargs: object) -> None:
            self.kwargs = kwargs

        def start(self) -> None:
            started.append(self.kwargs)

    monkeypatch.setattr(processes.threading, "Thread", RecordedThread)
    libc = ctypes.CDLL(None, use_errno=True)
    value = ctypes.c_int(-1)
    libc.prctl(2, ctypes.byref(value), 0, 0, 0)
    before_signal, before_handler = value.value, signal.getsignal(signal.SIGINT)
    try:
        processes.become_worker(os.getppid(), ignore_interrupt=True)
        libc.prctl(2, ctypes.byref(value), 0, 0, 0)
        assert value.value == int(signal.SIGKILL)
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
        assert started == [{"target": processes._watch, "args": (os.getppid(),),
                            "name": "parent-watchdog", "daemon": True}]  # fmt: skip
        signal.signal(signal.SIGINT, before_handler)
        processes.become_worker(os.getppid(), ignore_interrupt=False)
        assert signal.getsignal(signal.SIGINT) is before_handler and len(started) == 2
        signal.signal(signal.SIGINT, signal.default_int_handler)  # whatever was inherited
        processes.become_worker(os.getppid())  # by default a worker leaves Ctrl-C to its parent
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
        signal.signal(signal.SIGINT, before_handler)

        # A parent already gone: exit status 1 at once, no watchdog started.
        class Exited(Exception):
            pass

        def record_exit(status: int) -> None:
            raise Exited(status)

        monkeypatch.setattr(processes.os, "_exit", record_exit)
        with pytest.raises(Exited) as exited:
            processes.become_worker(os.getppid() + 123456)
        assert exited.value.args == (1,) and len(started) == 3

        # The watchdog's loop: exit 1 once re-parented, else poll every PARENT_POLL_S.
        with pytest.raises(Exited) as exited:
            processes._watch(os.getppid() + 123456)
        assert exited.value.args == (1,)
        sleeps: list[float] = []

        def one_poll(seconds: float) -> None:
            sleeps.append(seconds)
            raise Exited("polled")

        monkeypatch.setattr(processes.time, "sleep", one_poll)
        with pytest.raises(Exited):
            processes._watch(os.getppid())
        assert sleeps == [processes.PARENT_POLL_S]
    finally:
        libc.prctl(1, before_signal, 0, 0, 0)  # PR_SET_PDEATHSIG back as it was
        signal.signal(signal.SIGINT, before_handler)
