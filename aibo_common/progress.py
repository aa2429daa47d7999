"""Progress that moves: env steps reported where they happen, and a bar a log can hold.

**Reporting.** Code that steps an env (the held-out evaluation, the SB3 trainers, the
fuzzy learner) calls :func:`report_steps` with what the steps were for (``"train"`` or
``"eval"``), the env id and the number. Nothing happens unless a sink is installed
(:func:`reporting_to`): the experiment harness installs a :class:`ProgressFile` per job,
which a comparison's bar in the parent process polls; a command line installs its bar.
A report costs a dict update, so it can sit in loops of 1 ms steps.

**The bar.** :class:`ProgressBar` shows the share done, the elapsed and the remaining
time (from the average rate since the start) and a caller's note (e.g. env steps and
jobs). On a terminal it is a tqdm bar redrawn every :data:`TTY_REFRESH_S` seconds, so the
elapsed time moves even when no work is reported; in a file or a pipe it writes one plain
line every :data:`LOG_INTERVAL_S` seconds (and a last one when it closes), with no
carriage returns. Standard library only (tqdm is imported for a terminal bar).
"""

from __future__ import annotations

import json
import sys
import threading
import time
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any, Literal, Protocol

from aibo_common.files import write_text_atomic

StepKind = Literal["train", "eval"]
"""What reported env steps were for: learning (trials, rollouts, validation) or measuring."""

TTY_REFRESH_S = 1.0
"""Seconds between two redraws of a terminal bar."""
LOG_INTERVAL_S = 30.0
"""Seconds between two lines of a bar written to a file or a pipe."""
FILE_INTERVAL_S = 1.0
"""Seconds between two writes of a :class:`ProgressFile`."""


class StepSink(Protocol):
    """Receives :func:`report_steps` calls."""

    def add(self, kind: StepKind, env_id: str, steps: int) -> None:
        """Count ``steps`` env steps of ``env_id`` done for ``kind``."""
        ...


_SINKS: list[StepSink] = []
_SINKS_LOCK = threading.Lock()


def step_key(kind: StepKind, env_id: str) -> str:
    """The counter name of ``kind`` steps on ``env_id``: ``"train/AiboApproachBall-v0"``."""
    return f"{kind}/{env_id}"


def report_steps(kind: StepKind, env_id: str, steps: int) -> None:
    """Tell the installed sinks (if any) that ``steps`` env steps of ``env_id`` were done.

    Args:
        kind: ``"train"`` (a learner's own episodes) or ``"eval"`` (held-out or
            validation episodes of a finished or intermediate policy).
        env_id: The env's Gymnasium id.
        steps: Env steps (commands) since the last report.
    """
    if steps <= 0 or not _SINKS:
        return
    for sink in tuple(_SINKS):
        sink.add(kind, env_id, int(steps))


@contextmanager
def reporting_to(sink: StepSink) -> Iterator[StepSink]:
    """Install ``sink`` for the block: every :func:`report_steps` reaches it."""
    with _SINKS_LOCK:
        _SINKS.append(sink)
    try:
        yield sink
    finally:
        with _SINKS_LOCK:
            _SINKS.remove(sink)


class StepCounter:
    """A sink that only counts, by :func:`step_key`; ``on_add`` is called after each report.

    Args:
        on_add: Called with the sink after every report (e.g. to update a bar).
    """

    def __init__(self, on_add: Callable[[StepCounter], None] | None = None) -> None:
        self.counts: dict[str, int] = {}
        self._on_add = on_add

    @property
    def total(self) -> int:
        """All steps counted."""
        return sum(self.counts.values())

    def add(self, kind: StepKind, env_id: str, steps: int) -> None:
        """Count the steps."""
        key = step_key(kind, env_id)
        self.counts[key] = self.counts.get(key, 0) + steps
        if self._on_add is not None:
            self._on_add(self)


class ProgressFile(StepCounter):
    """A sink that writes its counts to a small JSON file, at most every ``interval_s``.

    The file (written atomically) is ``{"steps": {"train/ENV": n, "eval/ENV": m}}``;
    :func:`read_progress` reads it. :meth:`close` writes the last counts.

    Args:
        path: The file.
        interval_s: Seconds between two writes.
    """

    def __init__(self, path: str | Path, interval_s: float = FILE_INTERVAL_S) -> None:
        super().__init__()
        self.path = Path(path)
        self.interval_s = interval_s
        self._written: float | None = None  # monotonic time of the last write (None: none yet)

    def add(self, kind: StepKind, env_id: str, steps: int) -> None:
        """Count the steps; write the file if the last write is ``interval_s`` old."""
        super().add(kind, env_id, steps)
        # The first report is written at once (monotonic time starts near boot, not at 0).
        if self._written is None or time.monotonic() - self._written >= self.interval_s:
            self.flush()

    def flush(self) -> None:
        """Write the counts now (nothing if nothing was reported)."""
        if self.counts:
            write_text_atomic(self.path, json.dumps({"steps": self.counts}) + "\n")
            self._written = time.monotonic()

    def close(self) -> None:
        """Write the last counts."""
        self.flush()


@contextmanager
def progress_file(path: str | Path) -> Iterator[ProgressFile]:
    """Report to a :class:`ProgressFile` at ``path`` for the block (written at the end too)."""
    sink = ProgressFile(path)
    try:
        with reporting_to(sink):
            yield sink
    finally:
        sink.close()


def read_progress(path: str | Path, since: float | None = None) -> dict[str, int]:
    """The counts of a :class:`ProgressFile` (empty if missing, unreadable or older than ``since``).

    Args:
        path: The file.
        since: A ``time.time()``; a file last written before it counts as absent (it
            is left over from an earlier run).
    """
    path = Path(path)
    try:
        if since is not None and path.stat().st_mtime < since:
            return {}
        data = json.loads(path.read_text(encoding="utf-8"))
        steps = data["steps"]
        return {str(k): int(v) for k, v in steps.items() if isinstance(v, int) and v >= 0}
    except (OSError, ValueError, TypeError, KeyError, AttributeError):
        return {}


def format_duration(seconds: float | None) -> str:
    """``m:ss`` or ``h:mm:ss`` (``"?"`` for None)."""
    if seconds is None:
        return "?"
    whole = max(0, round(seconds))
    hours, rest = divmod(whole, 3600)
    minutes, secs = divmod(rest, 60)
    return f"{hours}:{minutes:02d}:{secs:02d}" if hours else f"{minutes:02d}:{secs:02d}"


def remaining_time(done: float, total: float, elapsed_s: float) -> float | None:
    """Seconds left at the average rate so far (None before anything is done)."""
    if done <= 0 or elapsed_s <= 0:
        return None
    return max(0.0, total - done) * elapsed_s / done


class ProgressBar:
    """Share done, elapsed and remaining time, and a note; a tqdm bar or plain log lines.

    Thread-safe: :meth:`set`, :meth:`update`, :meth:`set_total`, :meth:`set_note` and
    :meth:`write` may be called from any thread.

    Args:
        total: The work to do, in any unit (> 0); the share done is ``done / total``.
        description: The bar's name, first on every line.
        note: Text after the times (e.g. ``"1,234 env steps"``); see :meth:`set_note`.
        stream: Where the bar goes (default: standard error).
        terminal: Draw a terminal bar (default: whether ``stream`` is a terminal).
        interval_s: Seconds between two log lines (default :data:`LOG_INTERVAL_S`,
            read when the bar starts).
    """

    def __init__(
        self,
        total: float,
        description: str,
        *,
        note: str = "",
        stream: IO[str] | None = None,
        terminal: bool | None = None,
        interval_s: float | None = None,
    ) -> None:
        self.description = description
        self.stream: IO[str] = stream if stream is not None else sys.stderr
        self.terminal = self._isatty(self.stream) if terminal is None else terminal
        self.interval_s = LOG_INTERVAL_S if interval_s is None else interval_s
        self._total = max(float(total), 1e-9)
        self._done = 0.0
        self._note = note
        self._start = time.monotonic()
        self._lock = threading.RLock()
        self._closed = threading.Event()
        self._tqdm: Any = None
        if self.terminal:
            from tqdm import tqdm

            self._tqdm = tqdm(
                total=self._total,
                desc=description,
                file=self.stream,
                bar_format="{desc} {percentage:3.0f}%|{bar}| {elapsed} elapsed{postfix}",
                dynamic_ncols=True,
                smoothing=0,
            )
            self._render_tqdm()
        period = TTY_REFRESH_S if self.terminal else self.interval_s
        self._thread = threading.Thread(
            target=self._tick, args=(period,), name="progress-bar", daemon=True
        )
        self._thread.start()

    @staticmethod
    def _isatty(stream: IO[str]) -> bool:
        try:
            return bool(stream.isatty())
        except (AttributeError, ValueError):
            return False

    @property
    def done(self) -> float:
        """The work done so far."""
        return self._done

    @property
    def total(self) -> float:
        """The work to do."""
        return self._total

    def elapsed_s(self) -> float:
        """Seconds since the bar started."""
        return time.monotonic() - self._start

    def remaining_s(self) -> float | None:
        """Estimated seconds left (None before any work is done)."""
        with self._lock:
            return remaining_time(self._done, self._total, self.elapsed_s())

    def set(self, done: float) -> None:
        """Set the work done (clipped to ``[0, total]``)."""
        with self._lock:
            self._done = min(max(float(done), 0.0), self._total)

    def update(self, amount: float) -> None:
        """Add ``amount`` to the work done."""
        with self._lock:
            self.set(self._done + amount)

    def set_total(self, total: float) -> None:
        """Change the work to do (e.g. when a plan's estimate is replaced by what happened)."""
        with self._lock:
            self._total = max(float(total), 1e-9)
            self._done = min(self._done, self._total)

    def set_note(self, note: str) -> None:
        """Replace the note shown after the times."""
        with self._lock:
            self._note = note

    def line(self) -> str:
        """The bar as one plain line (what a log gets)."""
        with self._lock:
            share = 100.0 * self._done / self._total
            text = (
                f"{self.description}: {share:3.0f}% | {format_duration(self.elapsed_s())} "
                f"elapsed, {format_duration(self.remaining_s())} remaining"
            )
            return text + (f" | {self._note}" if self._note else "")

    def write(self, text: str) -> None:
        """Print a result line on standard output, above a terminal bar (as tqdm does).

        The bar goes to its ``stream`` (standard error), the results to standard output,
        so ``> log`` keeps the results and the terminal shows both.
        """
        with self._lock:
            if self._tqdm is not None:
                self._tqdm.write(text, file=sys.stdout)
            else:
                print(text, file=sys.stdout, flush=True)

    def _render_tqdm(self) -> None:
        remaining = format_duration(self.remaining_s())
        self._tqdm.n = self._done
        self._tqdm.total = self._total
        self._tqdm.set_postfix_str(
            f"{remaining} remaining" + (f" | {self._note}" if self._note else ""), refresh=False
        )
        self._tqdm.refresh()

    def refresh(self) -> None:
        """Redraw a terminal bar now, or print a log line now."""
        with self._lock:
            if self._tqdm is not None:
                self._render_tqdm()
            else:
                print(self.line(), file=self.stream, flush=True)

    def _tick(self, period: float) -> None:
        while not self._closed.wait(period):
            self.refresh()

    def close(self) -> None:
        """Stop redrawing; draw the final state (a log gets a last line)."""
        if self._closed.is_set():
            return
        self._closed.set()
        self._thread.join(timeout=5.0)
        with self._lock:
            if self._tqdm is not None:
                self._render_tqdm()
                self._tqdm.close()
            else:
                print(self.line(), file=self.stream, flush=True)

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def steps_note(counts: Mapping[str, int]) -> str:
    """``"12,345 env steps"`` for a sink's counts."""
    return f"{sum(counts.values()):,} env steps"
