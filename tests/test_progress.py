"""Tests of aibo_common.progress: step reports, progress files, and a bar a log can hold."""

from __future__ import annotations

import io
import json
import os
import time
from pathlib import Path

import pytest

from aibo_common import progress
from aibo_common.progress import (
    ProgressBar,
    ProgressFile,
    StepCounter,
    format_duration,
    progress_file,
    read_progress,
    remaining_time,
    report_steps,
    reporting_to,
    step_key,
)


def test_reports_reach_only_the_installed_sinks_by_kind_and_env() -> None:
    report_steps("eval", "A-v0", 5)  # no sink: nothing happens, nothing fails
    outer, inner = StepCounter(), StepCounter()
    with reporting_to(outer):
        report_steps("train", "A-v0", 3)
        with reporting_to(inner):
            report_steps("eval", "A-v0", 4)
            report_steps("train", "B-v0", 0)  # nothing done: not counted
        report_steps("train", "A-v0", 2)
    report_steps("train", "A-v0", 100)  # after the block: nobody listens
    assert outer.counts == {"train/A-v0": 5, "eval/A-v0": 4} and outer.total == 9
    assert inner.counts == {step_key("eval", "A-v0"): 4}


def test_a_progress_file_is_written_at_once_then_at_most_every_interval(tmp_path: Path) -> None:
    path = tmp_path / "progress.json"
    sink = ProgressFile(path, interval_s=3600.0)
    sink.add("train", "A-v0", 7)  # the first report is written at once
    assert read_progress(path) == {"train/A-v0": 7}
    sink.add("eval", "A-v0", 2)  # within the interval: counted, not yet written
    assert read_progress(path) == {"train/A-v0": 7}
    sink.close()
    assert json.loads(path.read_text()) == {"steps": {"train/A-v0": 7, "eval/A-v0": 2}}
    with progress_file(tmp_path / "empty.json"):
        pass
    assert not (tmp_path / "empty.json").exists()  # nothing reported: no file


def test_read_progress_ignores_missing_broken_and_stale_files(tmp_path: Path) -> None:
    path = tmp_path / "progress.json"
    assert read_progress(path) == {}
    path.write_text("{not json")
    assert read_progress(path) == {}
    path.write_text(json.dumps({"steps": {"eval/A-v0": 3, "bad": -1, "worse": "x"}}))
    assert read_progress(path) == {"eval/A-v0": 3}
    old = time.time() - 100
    os.utime(path, (old, old))
    assert read_progress(path, since=time.time() - 10) == {}  # an earlier run's file
    assert read_progress(path, since=old - 10) == {"eval/A-v0": 3}


def test_remaining_time_is_the_average_rate_so_far() -> None:
    assert remaining_time(0, 100, 10.0) is None
    assert remaining_time(25, 100, 10.0) == pytest.approx(30.0)
    assert remaining_time(100, 100, 10.0) == 0.0
    assert format_duration(None) == "?"
    assert format_duration(75.4) == "01:15"
    assert format_duration(3725) == "1:02:05"


def test_in_a_log_the_bar_is_plain_lines_every_interval_and_a_last_one(
    capsys: pytest.CaptureFixture[str],
) -> None:
    stream = io.StringIO()
    bar = ProgressBar(200, "job", note="0 env steps", stream=stream, interval_s=0.05)
    assert not bar.terminal  # a StringIO is no terminal
    bar.set(50)
    bar.set_note("50 env steps")
    deadline = time.monotonic() + 30
    while "50 env steps" not in stream.getvalue() and time.monotonic() < deadline:
        time.sleep(0.01)  # the bar writes by itself, with no update coming
    bar.write("a job line")
    bar.update(150)
    bar.close()
    text = stream.getvalue()
    assert "\r" not in text
    lines = text.splitlines()
    assert any(line.startswith("job:  25% | ") and line.endswith("| 50 env steps")
               for line in lines)  # fmt: skip
    # A result line goes to standard output, the bar to its stream (standard error).
    assert "a job line" not in lines and capsys.readouterr().out == "a job line\n"
    assert lines[-1].startswith("job: 100% | ") and "00:00 remaining" in lines[-1]
    bar.close()  # twice: nothing more
    assert stream.getvalue() == text


def test_the_bar_clips_to_its_total_and_a_new_total_rescales_it() -> None:
    bar = ProgressBar(10, "x", stream=io.StringIO(), interval_s=3600)
    bar.set(25)
    assert bar.done == 10
    bar.set_total(40)
    bar.set(20)
    assert "x:  50% | " in bar.line()
    bar.set_total(5)
    assert bar.done == 5 and "x: 100% | " in bar.line()
    bar.close()


def test_on_a_terminal_it_is_a_tqdm_bar_with_the_remaining_time() -> None:
    stream = io.StringIO()
    bar = ProgressBar(100, "run", note="3 env steps", stream=stream, terminal=True)
    bar.set(40)
    bar.refresh()
    bar.close()
    text = stream.getvalue()
    assert "run  40%|" in text and "remaining | 3 env steps" in text and "elapsed" in text


def test_the_log_interval_is_read_when_a_bar_starts(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(progress, "LOG_INTERVAL_S", 0.25)
    bar = ProgressBar(1, "x", stream=io.StringIO())
    assert bar.interval_s == 0.25
    bar.close()
