"""The grader's sandbox: a submission's code runs in a separate, confined process.

The grader never imports a submission. :class:`SubmissionProcess` starts
:mod:`course.server` (the submission server) in a child process and calls the
submission's functions through it, one JSON message per line over a pipe: the requests
carry data (observations, transitions, settings), the answers carry data (numbers, a
controller's JSON, a model file's bytes), which the grader validates like any other
untrusted input. The env and the locked evaluation stay in the grader's process.

**Sandboxes** (:data:`SANDBOXES`):

- ``"bubblewrap"`` (the default): Debian's ``bwrap`` (bubblewrap, the sandbox Flatpak
  is built on). The child gets new user, PID, network, IPC, UTS and cgroup namespaces
  (``--unshare-all``: no network, no other process visible), a new session (no
  terminal to inject into), an empty environment but for a few variables
  (``--clearenv``), read-only binds of the system libraries, the Python installation,
  the virtual environment, the project's packages and the submission folder (at
  ``/submission``), and one writable place, a size-limited tmpfs at ``/tmp`` (its
  home). Nothing else of the machine is in its file system: not the grader's output
  folder, not the seeds file, not the teacher's key, not the repository around the
  packages. It dies with the grader (``--die-with-parent``).
- ``"none"``: the same server in a plain child process with the same limits and pipe,
  but unconfined (it can read and write whatever the grader's user can). For a teacher
  grading their own reference solutions where bubblewrap cannot run; the grader prints a
  warning, and results files record it (the leaderboard refuses them).

**Limits**, enforced from outside (:class:`Limits`): CPU time, address space and file
size through ``prlimit`` (util-linux) before the sandbox starts, inherited by every
process in it; a wall-clock deadline per call, after which the grader kills the
child's whole process group (``SIGKILL``; with bubblewrap the PID namespace then goes
with it). What the child prints (standard output and error) is captured up to
:attr:`Limits.output_bytes`; it never holds a seed, since the child never has one.
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import select
import shutil
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any

__all__ = [
    "SANDBOXES",
    "Limits",
    "SandboxUnavailable",
    "SubmissionCrashed",
    "SubmissionError",
    "SubmissionProcess",
    "SubmissionTimeout",
    "bound_paths",
    "check_outside_sandbox",
    "require_sandbox",
]

SANDBOXES = ("bubblewrap", "none")
"""The sandbox kinds: bubblewrap (the default), or none (unconfined, never the default)."""
SUBMISSION_MOUNT = "/submission"
"""Where the submission folder appears (read-only) inside the sandbox."""
PROJECT_PACKAGES = ("aibo_common", "envs", "fuzzy_agent", "baselines", "assets", "course")
"""The project's packages the child imports (bound read-only, nothing else of their repo)."""
NUMBA_CACHE_MOUNT = "/tmp/numba"
"""The child's numba cache (in its tmpfs; the grader's compiled twin is bound in read-only)."""
MAX_ANSWER_BYTES = 64 * 2**20
"""Largest answer line the grader reads from the child (a model file travels base64)."""
_SYSTEM_PATHS = ("/usr", "/etc/ld.so.cache", "/etc/ld.so.conf", "/etc/ld.so.conf.d")
_UNSAFE_SUBMISSION_DIRS = ("/", "/usr", "/etc", "/root", "/home", "/tmp")


class SandboxUnavailable(RuntimeError):
    """No sandbox can run here (the message says why and how to fix it)."""


class SubmissionError(Exception):
    """The submission's function raised; ``kind`` is ``"todo"``, ``"exit"`` or ``"error"``."""

    def __init__(self, kind: str, message: str) -> None:
        super().__init__(message)
        self.kind = kind


class SubmissionCrashed(Exception):
    """The child ended, or broke the protocol, before answering."""


class SubmissionTimeout(Exception):
    """The child ran past its wall-clock deadline and was killed."""


@dataclass(frozen=True)
class Limits:
    """Resource limits of one sandboxed process.

    Attributes:
        wall_s: Wall-clock seconds for everything it does (its deadline).
        cpu_s: CPU seconds per process (``RLIMIT_CPU``); defaults to ``wall_s``.
        memory_bytes: Address space per process (``RLIMIT_AS``).
        file_bytes: Largest file it may write (``RLIMIT_FSIZE``).
        tmp_bytes: Size of its writable ``/tmp`` (bubblewrap only).
        output_bytes: What it prints that the grader keeps (the rest is counted, dropped).
    """

    wall_s: float
    cpu_s: float | None = None
    memory_bytes: int = 6 * 2**30
    file_bytes: int = 256 * 2**20
    tmp_bytes: int = 512 * 2**20
    output_bytes: int = 16 * 2**10

    def __post_init__(self) -> None:
        if not self.wall_s > 0:
            raise ValueError(f"wall_s must be > 0, got {self.wall_s!r}")


def bubblewrap() -> str | None:
    """The ``bwrap`` executable, or ``None`` when bubblewrap is not installed."""
    return shutil.which("bwrap")


def _probe_bubblewrap(binary: str) -> str | None:
    """Why ``binary`` cannot make a sandbox here (``None`` when it can)."""
    try:
        done = subprocess.run(
            [binary, "--ro-bind", "/", "/", "--unshare-all", "--die-with-parent", "true"],
            capture_output=True, text=True, timeout=30,
        )  # fmt: skip
    except (OSError, subprocess.TimeoutExpired) as error:
        return str(error)
    return None if done.returncode == 0 else (done.stderr.strip() or f"exit {done.returncode}")


def require_sandbox(kind: str) -> None:
    """Check that sandbox ``kind`` can run here.

    Args:
        kind: One of :data:`SANDBOXES`.

    Raises:
        SandboxUnavailable: With the reason and the fix (install bubblewrap, allow user
            namespaces, or ``--sandbox none`` for trusted code).
        ValueError: For an unknown kind.
    """
    if kind not in SANDBOXES:
        raise ValueError(f"unknown sandbox {kind!r}; choose one of {SANDBOXES}")
    if kind == "none":
        return
    binary = bubblewrap()
    if binary is None:
        raise SandboxUnavailable(
            "bubblewrap is not installed, and the grader runs submissions only in a sandbox: "
            "apt-get install bubblewrap (or --sandbox none to grade your own trusted code "
            "unconfined)"
        )
    if shutil.which("prlimit") is None:
        raise SandboxUnavailable(
            "prlimit (util-linux), which sets the sandbox's limits, is not installed: "
            "apt-get install util-linux (or --sandbox none to grade your own trusted code)"
        )
    reason = _probe_bubblewrap(binary)
    if reason is not None:
        raise SandboxUnavailable(
            f"bubblewrap cannot create a sandbox here ({reason.splitlines()[-1]}): allow "
            "unprivileged user namespaces (sysctl kernel.unprivileged_userns_clone=1) or run "
            "as root (or --sandbox none to grade your own trusted code unconfined)"
        )


def bound_paths() -> list[Path]:
    """What the child sees (read-only) besides its submission: Python and the packages.

    The interpreter's installation, the virtual environment (its ``site-packages``),
    and each of :data:`PROJECT_PACKAGES` as the grader imports it, not the folder
    around them: a seeds file or key beside the packages stays out of reach.
    """
    import importlib

    paths = {Path(sys.base_prefix).resolve(), Path(sys.prefix).resolve()}
    for name in PROJECT_PACKAGES:
        module = importlib.import_module(name)
        paths.add(Path(module.__file__ or "").resolve().parent)
    return sorted(paths)


def _package_roots() -> list[str]:
    """The folders holding the project's packages (the child's ``PYTHONPATH``)."""
    return sorted({str(p.parent) for p in bound_paths() if p.name in PROJECT_PACKAGES})


def check_outside_sandbox(path: str | os.PathLike[str], what: str) -> None:
    """Refuse a secret (seeds file, key) that the sandbox would let the child read.

    Args:
        path: The file.
        what: Names it in the message (``"the seeds file"``).

    Raises:
        ValueError: If ``path`` lies inside a folder bound into the sandbox.
    """
    resolved = Path(path).resolve()
    for bound in bound_paths():
        if resolved == bound or bound in resolved.parents:
            raise ValueError(
                f"{what} {str(path)!r} is inside {bound}, which submissions can read: move "
                "it elsewhere"
            )


def twin_cache() -> Path:
    """The grader's numba cache of the kinematic twin's kernel, compiled if it is not.

    The sandbox cannot write the package's ``__pycache__``, so the twin would compile
    (about 10 s) in every sandbox that makes one; instead the grader compiles it once
    into ``~/.cache/aibo-approach-ball/numba`` (in a process of its own, running only
    the project's code) and binds those files read-only into each sandbox's cache
    (:data:`NUMBA_CACHE_MOUNT`). A child can add files to its own copy, never change
    the grader's.
    """
    cache = Path.home() / ".cache" / "aibo-approach-ball" / "numba"
    cache.mkdir(parents=True, exist_ok=True)
    warm = (
        "import gymnasium as gym, envs; env = gym.make('AiboApproachBallKinematic-v0'); "
        "env.reset(seed=0); env.step(0)"
    )
    environment = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    subprocess.run(
        [sys.executable, "-c", warm], env=environment, check=True, capture_output=True, timeout=300
    )
    return cache


def _bubblewrap_command(
    binary: str, submission: Path, limits: Limits, numba_cache: Path | None = None
) -> list[str]:
    command = [binary, "--unshare-all", "--die-with-parent", "--new-session", "--clearenv"]
    for system in _SYSTEM_PATHS:
        if os.path.exists(system):
            command += ["--ro-bind", system, system]
    for link in ("bin", "lib", "lib64", "sbin"):  # merged-/usr systems: symlinks into /usr
        target = Path("/") / link
        if target.is_symlink():
            command += ["--symlink", os.readlink(target), str(target)]
        elif target.is_dir():
            command += ["--ro-bind", str(target), str(target)]
    # The writable /tmp first: binds that follow may lie under /tmp (a checkout and its
    # virtual environment in /tmp, as CI's can be) and must not be hidden by it.
    command += ["--size", str(limits.tmp_bytes), "--tmpfs", "/tmp"]
    for path in bound_paths():
        command += ["--ro-bind", str(path), str(path)]
    command += ["--ro-bind", str(submission), SUBMISSION_MOUNT]
    if numba_cache is not None:
        for file in sorted(p for p in numba_cache.rglob("*") if p.is_file() and not p.is_symlink()):
            inside = Path(NUMBA_CACHE_MOUNT) / file.relative_to(numba_cache)
            command += ["--ro-bind", str(file), str(inside)]
    command += ["--dev", "/dev", "--proc", "/proc", "--chdir", SUBMISSION_MOUNT]
    for key, value in _child_environment("/tmp").items():
        command += ["--setenv", key, value]
    return command


def _child_environment(home: str) -> dict[str, str]:
    """The child's whole environment: no variable of the grader's is passed on."""
    return {
        "PATH": "/usr/bin:/bin",
        "HOME": home,
        "TMPDIR": home,
        "USER": "student",
        "LOGNAME": "student",
        "LANG": "C.UTF-8",
        "PYTHONPATH": os.pathsep.join(_package_roots()),
        "PYTHONDONTWRITEBYTECODE": "1",
        "PYTHONUNBUFFERED": "1",
        "OMP_NUM_THREADS": "1",
        "MKL_NUM_THREADS": "1",
        "MPLBACKEND": "Agg",
        "MUJOCO_GL": "disable",
        "NUMBA_CACHE_DIR": NUMBA_CACHE_MOUNT,
    }


def _prlimit(limits: Limits) -> list[str]:
    cpu = int(limits.cpu_s if limits.cpu_s is not None else limits.wall_s) + 1
    return [
        "prlimit",
        f"--cpu={cpu}:{cpu + 5}",
        f"--as={limits.memory_bytes}",
        f"--fsize={limits.file_bytes}",
        "--core=0",
        "--",
    ]


class _OutputSink(threading.Thread):
    """Drains a pipe into a bounded buffer (what the child prints)."""

    def __init__(self, stream: Any, limit: int) -> None:
        super().__init__(daemon=True)
        self._stream, self._limit = stream, limit
        self.kept = bytearray()
        self.dropped = 0

    def run(self) -> None:
        while chunk := self._stream.read1(65536):
            room = self._limit - len(self.kept)
            self.kept += chunk[: max(room, 0)]
            self.dropped += max(len(chunk) - max(room, 0), 0)

    def text(self) -> str:
        text = self.kept.decode("utf-8", "replace").strip()
        if self.dropped:
            text += f"\n... ({self.dropped} more bytes of output dropped)"
        return text


def _refuse_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a number the grader accepts")


def parse_answer(line: bytes) -> Any:
    """Parse one answer line: JSON without NaN or infinities.

    Raises:
        ValueError: If it is not such JSON.
    """
    try:
        return json.loads(line, parse_constant=_refuse_constant)
    except RecursionError:
        raise ValueError("an answer nested too deeply") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        raise ValueError(f"not JSON ({error})") from None


class SubmissionProcess:
    """A submission server in its own sandboxed process, for one check.

    Use it as a context manager: on exit the child's process group is killed and
    :attr:`output` holds what it printed.

    Args:
        submission_dir: The submission folder (read-only to the child).
        limits: Its limits; :attr:`Limits.wall_s` is the deadline of everything it does.
        sandbox: One of :data:`SANDBOXES` (check it first with :func:`require_sandbox`).
        numba_cache: A grader-owned numba cache to bind read-only (:func:`twin_cache`).

    Raises:
        ValueError: For a submission folder the sandbox cannot bind safely (``/``, ...).
    """

    def __init__(
        self,
        submission_dir: Path,
        limits: Limits,
        sandbox: str = "bubblewrap",
        numba_cache: Path | None = None,
    ) -> None:
        if sandbox not in SANDBOXES:
            raise ValueError(f"unknown sandbox {sandbox!r}; choose one of {SANDBOXES}")
        self.submission_dir = Path(submission_dir).resolve()
        if str(self.submission_dir) in _UNSAFE_SUBMISSION_DIRS:
            raise ValueError(f"{self.submission_dir} cannot be a submission folder")
        self.limits = limits
        self.sandbox = sandbox
        self.numba_cache = numba_cache
        self.output = ""
        self._process: subprocess.Popen[bytes] | None = None
        self._sink: _OutputSink | None = None
        self._deadline = 0.0
        self._buffer = b""
        self._calls = 0
        self.exit_status: int | None = None

    def _command(self) -> list[str]:
        # -c, then drop sys.path[0] (the working directory, the submission): a student's
        # folder named like a package of the project must not replace the server.
        server = [
            sys.executable,
            "-c",
            "import sys; del sys.path[0]; import course.server as s; s.main()",
        ]
        if self.sandbox == "none":
            return _prlimit(self.limits) + server
        binary = bubblewrap()
        if binary is None:
            raise SandboxUnavailable("bubblewrap is not installed (apt-get install bubblewrap)")
        sandboxed = _bubblewrap_command(binary, self.submission_dir, self.limits, self.numba_cache)
        return _prlimit(self.limits) + sandboxed + server

    def __enter__(self) -> SubmissionProcess:
        # bwrap itself starts with the child's environment too: no variable of the grader's
        # (the seeds, the key file) is in any process of the sandbox, /proc/1/environ included.
        environment = _child_environment("/tmp")
        environment["PATH"] = os.environ.get("PATH", "/usr/bin:/bin")
        cwd = None
        if self.sandbox == "none":
            environment["HOME"] = environment["TMPDIR"] = os.environ.get("TMPDIR", "/tmp")
            environment["AIBO_SUBMISSION_DIR"] = str(self.submission_dir)
            environment.pop("NUMBA_CACHE_DIR")
            cwd = self.submission_dir
        self._deadline = time.monotonic() + self.limits.wall_s
        self._process = subprocess.Popen(
            self._command(), stdin=subprocess.PIPE, stdout=subprocess.PIPE,
            stderr=subprocess.PIPE, env=environment, cwd=cwd, start_new_session=True,
        )  # fmt: skip
        self._sink = _OutputSink(self._process.stderr, self.limits.output_bytes)
        self._sink.start()
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()

    def close(self) -> None:
        """Kill the child's process group and collect what it printed."""
        process = self._process
        if process is None:
            return
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(process.pid, signal.SIGKILL)
        self.exit_status = process.wait()
        for stream in (process.stdin, process.stdout):
            if stream is not None:
                with contextlib.suppress(OSError):
                    stream.close()
        if self._sink is not None:
            self._sink.join(timeout=5)
            self.output = self._sink.text()
        self._process = None

    @property
    def seconds_left(self) -> float:
        """Wall-clock seconds before the deadline."""
        return self._deadline - time.monotonic()

    def call(self, operation: str, **params: Any) -> Any:
        """Run ``operation`` of :mod:`course.server` on ``params``; return its (JSON) answer.

        Raises:
            SubmissionError: The submission's code raised (a TODO, an exception, an exit).
            SubmissionTimeout: Past the deadline (the child is killed).
            SubmissionCrashed: The child ended or sent something that is not an answer.
        """
        process = self._process
        if process is None or process.stdin is None or process.stdout is None:
            raise RuntimeError("call() outside the with block")
        self._calls += 1
        request = json.dumps({"id": self._calls, "op": operation, "params": params}) + "\n"
        try:
            process.stdin.write(request.encode())
            process.stdin.flush()
        except (BrokenPipeError, OSError):
            raise SubmissionCrashed(self._ended()) from None
        answer = self._read_answer(process)
        if not isinstance(answer, dict) or answer.get("id") != self._calls:
            raise SubmissionCrashed("the submission's process sent a malformed answer")
        if answer.get("ok") is True:
            return answer.get("value")
        error = answer.get("error")
        if not isinstance(error, dict):
            raise SubmissionCrashed("the submission's process sent a malformed error")
        kind, message = str(error.get("kind", "error")), str(error.get("message", ""))[:2000]
        raise SubmissionError(kind, message)

    def _read_answer(self, process: subprocess.Popen[bytes]) -> Any:
        assert process.stdout is not None
        descriptor = process.stdout.fileno()
        while b"\n" not in self._buffer:
            left = self.seconds_left
            if left <= 0:
                self.close()
                raise SubmissionTimeout(f"time limit of {self.limits.wall_s:g} s exceeded")
            ready, _, _ = select.select([descriptor], [], [], min(left, 1.0))
            if not ready:
                continue
            chunk = os.read(descriptor, 1 << 20)
            if not chunk:
                raise SubmissionCrashed(self._ended())
            self._buffer += chunk
            if len(self._buffer) > MAX_ANSWER_BYTES:
                self.close()
                raise SubmissionCrashed(
                    f"the submission's answer is over {MAX_ANSWER_BYTES // 2**20} MiB"
                )
        line, _, self._buffer = self._buffer.partition(b"\n")
        try:
            return parse_answer(line)
        except ValueError as error:
            raise SubmissionCrashed(f"the submission's process sent {error}") from None

    def _ended(self) -> str:
        process = self._process
        status = None
        if process is not None:
            with contextlib.suppress(subprocess.TimeoutExpired):
                status = process.wait(timeout=5)
        reason = _status_text(status)
        return f"the submission's process ended ({reason}) before answering"


def _status_text(status: int | None) -> str:
    if status is None:
        return "still running"
    if status < 0:
        signum = -status
    elif status > 128:
        signum = status - 128
    else:
        return f"exit status {status}"
    name = signal.Signals(signum).name if signum in signal.valid_signals() else str(signum)
    hint = {"SIGXCPU": ": CPU time limit", "SIGKILL": ": killed, e.g. out of CPU time"}.get(
        name, ""
    )
    return f"signal {name}{hint}"


def decode_bytes(value: Any, what: str, limit: int) -> bytes:
    """The bytes of a base64 string from the child, refusing anything else or too much.

    Raises:
        ValueError: Naming ``what``.
    """
    if not isinstance(value, str) or len(value) > limit * 4 // 3 + 4:
        raise ValueError(f"{what}: expected at most {limit} bytes as base64")
    try:
        return base64.b64decode(value, validate=True)
    except ValueError:
        raise ValueError(f"{what}: not base64") from None
