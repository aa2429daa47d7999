"""Tests of baselines.harness.report on a tiny hand-made set of jobs (no training)."""

from __future__ import annotations

import csv
import re
import stat
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from aibo_common.files import write_csv_atomic
from baselines.harness.jobs import EPISODE_FIELDS, Job, JobContext, JobOutput, job_dir
from baselines.harness.report import ReportInfo, write_report

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def never_run(config: Mapping[str, Any], context: JobContext) -> JobOutput:
    raise AssertionError("the report runs nothing")


def add_run(
    out: Path, group: str, seed: int, successes: list[int | None], curve: list[tuple[int, float]]
) -> tuple[Job, dict[str, Any]]:
    """A finished job whose episodes have these commands to the ball (None: failed)."""
    job = Job(name=f"{group}__{seed}", group=group, label=group.upper(), seed=seed,
              title=f"{group} seed {seed}", runner=never_run)  # fmt: skip
    folder = job_dir(out, job)
    episodes = [
        {"seed": 1_000_000 + i, "success": c is not None, "commands_to_ball": c,
         "length": c or 200, "episode_return": 40.0 if c else 1.0, "fell": False}
        for i, c in enumerate(successes)
    ]  # fmt: skip
    write_csv_atomic(folder / "episodes.csv", episodes, EPISODE_FIELDS)
    hits = [c for c in successes if c is not None]
    record: dict[str, Any] = {
        "status": "ok",
        "evaluation": {
            "episodes": float(len(successes)), "success_rate": len(hits) / len(successes),
            "mean_commands_to_ball": sum(hits) / len(hits) if hits else float("nan"),
            "std_commands_to_ball": 0.0, "mean_return": sum(e["episode_return"]
            for e in episodes) / len(episodes), "falls": 0.0,
        },
        "env_steps": curve[-1][0] if curve else 0,
        "learning_curve": "curve.csv" if curve else None,
        "wall_time_s": 60.0,
    }  # fmt: skip
    if curve:
        rows = [{"env_steps": s, "success_rate": r, "mean_return": 10 * r,
                 "mean_commands_to_ball": 30.0} for s, r in curve]  # fmt: skip
        write_csv_atomic(folder / "curve.csv", rows, list(rows[0]))
    return job, record


def tiny_report(tmp_path: Path) -> list[Any]:
    """The tiny set's report: fixed, learner (2 seeds), poor (2 seeds) and a failed job."""
    runs = [
        add_run(tmp_path, "fixed", 0, [20, 30, 25, 25], []),
        # A learner whose seeds share no evaluation step; seed 0 reaches 90 % then drops.
        add_run(tmp_path, "learner", 0, [30, None, None, 40], [(1000, 0.2), (3000, 0.95), (5000, 0.5)]),
        add_run(tmp_path, "learner", 1, [30, 30, 30, 30], [(2000, 0.4), (4000, 1.0)]),
        # A poor learner: one success in 8 episodes.
        add_run(tmp_path, "poor", 0, [26, None, None, None], [(1000, 0.0), (5000, 0.25)]),
        add_run(tmp_path, "poor", 1, [None] * 4, [(1000, 0.0), (5000, 0.0)]),
    ]  # fmt: skip
    failed_job = Job(name="broken__0", group="broken", label="BROKEN", seed=0, title="broken",
                     runner=never_run)  # fmt: skip
    jobs = [job for job, _ in runs] + [failed_job]
    records = [record for _, record in runs] + [
        {"status": "failed", "error": "RuntimeError: boom", "wall_time_s": 2.0}
    ]
    info = ReportInfo(title="Tiny", description="A tiny set.", settings="Seeds [0, 1].",
                      workers=2, wall_time_s=30.0, curve_episodes=4,
                      left_out=("other seed 0, 1k steps",))  # fmt: skip
    return write_report(tmp_path, jobs, records, info)


def test_report_on_a_tiny_set(tmp_path: Path) -> None:
    summaries = tiny_report(tmp_path)
    by_group = {s.group: s for s in summaries}
    learner = by_group["learner"]
    assert (learner.success.value, learner.success.n) == (0.75, 8)  # pooled episodes
    assert (learner.success.low, learner.success.high) == pytest.approx((0.4093, 0.9285), abs=2e-4)
    assert learner.reached_90() == [3000, 4000]
    assert learner.ending_90() == 1  # seed 0 reached 95 % but ends at 50 %
    assert by_group["poor"].commands.value == 26.0

    markdown = (tmp_path / "summary.md").read_text()
    table = [line for line in markdown.splitlines() if line.startswith("| ")]
    assert "| LEARNER | 2 | 75.0 % (40.9–92.9) | 50 %–100 % |" in markdown
    assert "3500 (2/2 runs) | 1/2 |" in markdown
    assert "26.0 (only 1 successful episode)" in markdown
    assert "| POOR | 2 | 12.5 % (2.2–47.1) |" in markdown
    assert "| never (0/2 runs) | 0/2 |" in markdown and "| 5000 | never | 60 s |" in markdown
    assert (
        "| FIXED | 1 | 100.0 % (51.0–100.0) | 100 % | 25.0 | 3.5 | 40.00 | 0 (fixed) | not trained | 1/1 |"
        in markdown
    )
    assert "| BROKEN | 0 (+1 failed) | no finished run | — |" in markdown
    assert "| BROKEN | 0 | FAILED: RuntimeError: boom | — |" in markdown
    assert all("|  |" not in line and "| |" not in line for line in table)  # no blank cells
    assert "jobs' own run times sum to 5.0 min" in markdown
    assert "Wall time of this invocation**: 0.5 min with 2 worker(s)" in markdown
    assert "Not in this report" in markdown and "other seed 0, 1k steps" in markdown
    assert "Wilson" in markdown and "Student t" in markdown

    with (tmp_path / "summary.csv").open() as stream:
        rows = {row["agent"]: row for row in csv.DictReader(stream)}
    assert rows["learner"]["runs_ending_90"] == "1" and rows["learner"]["runs_reached_90"] == "2"
    assert float(rows["learner"]["mean_commands_to_ball_ci95_low"]) == 1.0  # clipped
    assert float(rows["learner"]["mean_return_ci95_low"]) == 0.0  # clipped
    for name in ("learning_curves.png", "commands_to_ball.png"):
        data = (tmp_path / name).read_bytes()
        assert data.startswith(PNG_MAGIC) and len(data) > 5000
    for name in ("summary.md", "summary.csv", "runs.csv", "learning_curves.png"):
        mode = stat.S_IMODE((tmp_path / name).stat().st_mode)
        assert mode & 0o044 == 0o044, f"{name} is not readable by others: {oct(mode)}"


def test_table_cells_by_hand() -> None:
    """The cell texts of summary.md, by hand (mutation testing found them unchecked)."""
    from baselines.harness.report import _ci, _commands_cell, _fmt, _minutes, _range_cell
    from baselines.harness.stats import Interval

    nan = float("nan")
    assert _fmt(None) == "n/a" and _fmt(nan) == "n/a"
    assert _fmt(25.04) == "25.0" and _fmt(25.046, 2) == "25.05" and _fmt(2.5, 0) == "2"
    assert _fmt(0.7526, percent=True) == "75.3 %" and _fmt(0.5, 0, True) == "50 %"
    assert _ci(Interval(0.75, 0.4093, 0.9286, 8), percent=True) == "75.0 % (40.9–92.9)"
    assert _ci(Interval(26.0, 1.0, 130.25, 3), 2) == "26.00 (1.00–130.25)"
    assert _ci(Interval(26.0, nan, nan, 1)) == "26.0"  # one run: no interval
    assert _ci(Interval(26.0, 20.0, nan, 1)) == "26.0"
    assert _ci(Interval(26.0, nan, 30.0, 1)) == "26.0"
    assert _ci(Interval(nan, 1.0, 2.0, 0)) == "n/a"
    assert _commands_cell("n/a", 0.0, 0) == "n/a (no successful episode)"
    assert _commands_cell("26.0", 0.125, 1) == "26.0 (only 1 successful episode)"
    assert _commands_cell("26.0", 0.25, 2) == "26.0 (only 2 successful episodes)"
    assert _commands_cell("26.0", 0.5, 4) == "26.0"  # at LOW_SUCCESS (50 %): no caveat
    assert _range_cell(1.0, 1.0) == "100 %"
    assert _range_cell(0.5, 1.0) == "50 %–100 %"
    assert _minutes(90.0) == "1.5 min" and _minutes(300.0) == "5.0 min"


def test_pretraining_steps_get_a_column_of_their_own(tmp_path: Path) -> None:
    info = ReportInfo(title="Twin", description="", settings="", workers=1, wall_time_s=1.0,
                      curve_episodes=4)  # fmt: skip
    plain = [add_run(tmp_path / "plain", "ppo", 0, [30, 30], [(0, 0.0), (4000, 1.0)])]
    write_report(tmp_path / "plain", [j for j, _ in plain], [r for _, r in plain], info)
    assert "Pre-training env steps" not in (tmp_path / "plain" / "summary.md").read_text()

    out = tmp_path / "twin"
    runs = [add_run(out, "ppo", 0, [30, 30], [(0, 0.0), (4000, 1.0)]),
            add_run(out, "twin", 0, [25, 25], [(0, 0.5), (4000, 1.0)]),
            add_run(out, "twin", 1, [25, 25], [(0, 0.5), (4000, 1.0)])]  # fmt: skip
    runs[1][1]["pretrain_env_steps"], runs[2][1]["pretrain_env_steps"] = 30_000, 31_000
    write_report(out, [j for j, _ in runs], [r for _, r in runs], info)
    markdown = (out / "summary.md").read_text()
    header = next(line for line in markdown.splitlines() if line.startswith("| Agent |"))
    cells = [cell.strip() for cell in header.split("|")]
    assert cells.index("Pre-training env steps") == cells.index("Env steps") + 1
    # Env steps stay MuJoCo's (4000): the twin's are beside them, never added.
    assert "| 4000 | 30500 | 4000 (2/2 runs) |" in markdown
    assert "| 4000 | 0 | " in markdown  # the run without pre-training
    assert "(after 30500 pre-training env steps)" in markdown
    assert "| TWIN | 1 | ok | 100 % | 25.0 | 40.00 | 4000 | 31000 | 4000 | 60 s |" in markdown
    with (out / "runs.csv").open() as stream:
        rows = list(csv.DictReader(stream))
    assert [row["pretrain_env_steps"] for row in rows] == ["0", "30000", "31000"]
    assert [row["env_steps"] for row in rows] == ["4000", "4000", "4000"]


def _csv(path: Path) -> list[dict[str, str]]:
    with path.open() as stream:
        return list(csv.DictReader(stream))


def test_the_reports_csvs_and_text_by_hand(tmp_path: Path) -> None:
    tiny_report(tmp_path)
    runs = {(row["agent"], row["seed"]): row for row in _csv(tmp_path / "runs.csv")}
    assert list(runs) == [("fixed", "0"), ("learner", "0"), ("learner", "1"), ("poor", "0"),
                          ("poor", "1"), ("broken", "0")]  # fmt: skip
    learner = runs[("learner", "0")]  # episodes 30, -, -, 40; returns 40, 1, 1, 40
    assert {k: learner[k] for k in ("label", "status", "success_rate", "mean_commands_to_ball",
            "std_commands_to_ball", "successful_episodes", "mean_return", "falls", "env_steps",
            "pretrain_env_steps", "steps_to_90", "wall_time_s", "error")} == {
        "label": "LEARNER", "status": "ok", "success_rate": "0.5",
        "mean_commands_to_ball": "35.0", "std_commands_to_ball": "0.0",
        "successful_episodes": "2", "mean_return": "20.5", "falls": "0", "env_steps": "5000",
        "pretrain_env_steps": "0", "steps_to_90": "3000", "wall_time_s": "60.0", "error": ""}  # fmt: skip
    assert runs[("poor", "1")]["steps_to_90"] == "" and runs[("fixed", "0")]["steps_to_90"] == ""
    assert runs[("poor", "0")]["successful_episodes"] == "1"
    broken = runs[("broken", "0")]
    assert (broken["status"], broken["error"], broken["wall_time_s"]) == (
        "failed", "RuntimeError: boom", "2.0")  # fmt: skip
    assert broken["success_rate"] == ""  # no evaluation of a failed run

    curves = _csv(tmp_path / "learning_curves.csv")
    assert [(r["agent"], r["seed"], r["env_steps"]) for r in curves] == [
        ("learner", "0", "1000"), ("learner", "0", "3000"), ("learner", "0", "5000"),
        ("learner", "1", "2000"), ("learner", "1", "4000"),
        ("poor", "0", "1000"), ("poor", "0", "5000"), ("poor", "1", "1000"), ("poor", "1", "5000"),
    ]  # fmt: skip
    assert curves[1] == {"agent": "learner", "seed": "0", "env_steps": "3000",
                         "success_rate": "0.95", "mean_return": "9.5",
                         "mean_commands_to_ball": "30.0"}  # fmt: skip

    episodes = _csv(tmp_path / "episodes.csv")
    assert len(episodes) == 20 and list(episodes[0]) == ["agent", "run_seed", *EPISODE_FIELDS]
    assert [(e["agent"], e["run_seed"], e["seed"]) for e in episodes[4:6]] == [
        ("learner", "0", "1000000"), ("learner", "0", "1000001")]  # fmt: skip
    assert [e["commands_to_ball"] for e in episodes[4:8]] == ["30", "", "", "40"]

    text = (tmp_path / "summary.txt").read_text().splitlines()
    assert text[0] == "A tiny set."
    assert text[2].startswith("- LEARNER: success 75.0 % (40.9–92.9) over 2 run(s), commands "
                              "to the ball ")  # fmt: skip
    assert "; 1/2 runs end at ≥ 90 %; " in text[2] and "; first ≥ 90 %: 3500 (2/2 runs)." in text[2]
    assert text[3].startswith("- POOR: success 12.5 % (2.2–47.1) over 2 run(s), commands to "
                              "the ball 26.0 (only 1 successful episode), ")  # fmt: skip
    assert text[4] == "- BROKEN: no finished run (1 failed)."
    assert text[5] == "FAILED: broken: RuntimeError: boom"
    assert text[6] == "Not in this report (not finished here): other seed 0, 1k steps."
    assert len(text) == 7


def test_a_run_ending_exactly_at_90_percent_counts_as_ending_there(tmp_path: Path) -> None:
    runs = [add_run(tmp_path, "edge", 0, [30] * 9 + [None], [(1000, 0.9)])]
    info = ReportInfo(title="Edge", description="", settings="", workers=1, wall_time_s=1.0,
                      curve_episodes=10)  # fmt: skip
    (summary,) = write_report(tmp_path, [j for j, _ in runs], [r for _, r in runs], info)
    assert summary.ending_90() == 1 and summary.reached_90() == [1000]
    assert _csv(tmp_path / "summary.csv")[0]["runs_ending_90"] == "1"


def test_the_learning_curve_figure_plots_each_run_and_the_mean(tmp_path: Path) -> None:
    from baselines.harness.report import learning_curves_figure

    summaries = tiny_report(tmp_path)
    info = ReportInfo(title="`Tiny`", description="", settings="", workers=1, wall_time_s=1.0,
                      curve_episodes=4)  # fmt: skip
    figure = learning_curves_figure(summaries, info)
    success, returns = figure.axes[:2]
    assert figure.get_suptitle() == (
        "Tiny: thin lines = runs, bold = mean over runs, 4 held-out episodes per point; fixed "
        "controllers' lines at one value 0.8 points apart"
    )
    assert success.get_ylabel() == "held-out success rate (%)"
    assert returns.get_ylabel() == "held-out mean return"
    assert success.get_xlabel() == returns.get_xlabel() == "env steps (commands)"
    lines = {line.get_label(): line for line in success.lines}
    mean = lines["LEARNER (mean of 2)"]
    # Seed 0: 20, 95, 50 % at 1k/3k/5k; seed 1: 40, 100 % at 2k/4k, held beyond its ends
    # and linear between points: at 2k, (57.5 + 40) / 2; at 3k, (95 + 70) / 2.
    assert list(mean.get_xdata()) == [1000, 2000, 3000, 4000, 5000]
    np.testing.assert_allclose(mean.get_ydata(), [30, 48.75, 82.5, 86.25, 75], atol=1e-9)
    assert mean.get_linewidth() == 2 and mean.get_color() == "C1"
    thin = [line for line in success.lines if line.get_alpha() == 0.25 and line.get_color() == "C1"]
    assert [list(line.get_ydata()) for line in thin] == [[20.0, 95.0, 50.0], [40.0, 100.0]]
    fixed = lines["FIXED (fixed: 100.0 %)"]
    assert fixed.get_linestyle() == "--" and list(fixed.get_ydata()) == [100.0, 100.0]
    # The final evaluations (the table's figures) as stars at the snapshot each scored:
    # without a selection, the curve's last point (seed 0: 5k steps, 2 of 4 episodes).
    stars = [c for c in success.collections if c.get_facecolor()[0][:3].tolist() != [0, 0, 0]]
    learner_stars = sorted(map(tuple, stars[0].get_offsets().tolist()))
    assert learner_stars == [(4000.0, 100.0), (5000.0, 50.0)]
    threshold = [line for line in success.lines if line.get_linestyle() == ":"]
    assert len(threshold) == 1 and list(threshold[0].get_ydata()) == [90.0, 90.0]
    return_mean = {line.get_label(): line for line in returns.lines}["LEARNER (mean of 2)"]
    np.testing.assert_allclose(return_mean.get_ydata(), [3, 4.875, 8.25, 8.625, 7.5], atol=1e-9)
    assert {line.get_label() for line in returns.lines} >= {"POOR (mean of 2)"}
    legend = figure.legends[0]
    assert [text.get_text() for text in legend.get_texts()] == [
        "FIXED (fixed: 100.0 %)", "LEARNER (mean of 2)", "POOR (mean of 2)",
        "final evaluation (the table), at the snapshot it scored"]  # fmt: skip


def test_the_commands_figure_has_one_box_per_row_first_on_top(tmp_path: Path) -> None:
    from baselines.harness.report import commands_figure

    summaries = tiny_report(tmp_path)
    figure = commands_figure(summaries)
    (axis,) = figure.axes
    labels = [tick.get_text() for tick in axis.get_yticklabels()]
    positions = list(axis.get_yticks())
    rows = dict(zip(labels, positions, strict=True))
    assert rows == {"FIXED (n=4)": 4, "LEARNER (n=6)": 3, "POOR (n=1)": 2, "BROKEN (n=0)": 1}
    means = [line for line in axis.lines if line.get_marker() == "^"]
    # Each row's marker is the table's figure, the mean of its runs' means: fixed 25
    # (20, 30, 25, 25); learner (35 + 30) / 2 = 32.5, not the pooled 190 / 6; poor 26.
    by_row = {float(line.get_ydata()[0]): float(line.get_xdata()[0]) for line in means}
    assert by_row == {4.0: 25.0, 3.0: 32.5, 2.0: 26.0}  # broken: no successful episode
    assert summaries[1].commands.value == 32.5
    assert [t.get_text() for t in axis.texts] == ["no successful episode"]
    assert axis.get_xlabel() == "commands to the ball (successful episodes of all runs)"
    assert axis.get_title() == "Commands to the ball, final evaluations"
    assert [t.get_text() for t in axis.get_legend().get_texts()] == [
        "median (box: quartiles)",
        "mean of run means, 95 % t interval (the table)",
    ]


def test_summary_text_and_notes_of_pretrained_failed_and_resumed_runs(tmp_path: Path) -> None:
    runs = [add_run(tmp_path, "twin", 0, [30, 30], [(0, 0.5), (4000, 1.0)]),
            add_run(tmp_path, "twin", 1, [30, None], [(0, 0.5), (4000, 0.5)]),
            add_run(tmp_path, "plain", 0, [30, 30], [(0, 0.5), (4000, 1.0)])]  # fmt: skip
    runs[0][1]["pretrain_env_steps"] = runs[1][1]["pretrain_env_steps"] = 1
    runs[0][1]["resumed"] = True
    failed = Job(name="twin__2", group="twin", label="TWIN", seed=2, title="twin seed 2",
                 runner=never_run)  # fmt: skip
    info = ReportInfo(title="Notes", description="Notes.", settings="", workers=1,
                      wall_time_s=1.0, curve_episodes=2, left_out=("a seed 0", "b seed 1"))  # fmt: skip
    write_report(tmp_path, [j for j, _ in runs] + [failed],
                 [r for _, r in runs] + [{"status": "failed", "error": "E: x"}], info)  # fmt: skip
    text = (tmp_path / "summary.txt").read_text().splitlines()
    twin = next(line for line in text if line.startswith("- TWIN:"))
    assert ", return 30.25 (" in twin  # two decimals: runs at (40 + 40) / 2 and (40 + 1) / 2
    assert "(after 1 pre-training env steps)" in twin and twin.endswith("; 1 run(s) FAILED.")
    assert twin.startswith("- TWIN: success 75.0 % ")
    plain = next(line for line in text if line.startswith("- PLAIN:"))
    assert "pre-training" not in plain and "FAILED" not in plain
    assert text[-2:] == ["FAILED: twin seed 2: E: x",
                         "Not in this report (not finished here): a seed 0, b seed 1."]  # fmt: skip
    markdown = (tmp_path / "summary.md").read_text()
    assert "reused; 1 job(s) resumed an interrupted run and count only their last session)" in (
        markdown)  # fmt: skip


def test_a_report_where_no_row_has_a_success_is_written_without_nan(tmp_path: Path) -> None:
    # Ctrl-C can leave only agents without a successful episode (issue 29): the commands
    # figure must still be drawn, and no file may say "nan" (issue 30).
    runs = [add_run(tmp_path, "poor", 0, [None, None], [(0, 0.0), (1000, 0.0)]),
            add_run(tmp_path, "worse", 0, [None, None], [])]  # fmt: skip
    info = ReportInfo(title="None", description="Nothing reached the ball.", settings="-")
    write_report(tmp_path, [j for j, _ in runs], [r for _, r in runs], info)
    assert (tmp_path / "commands_to_ball.png").read_bytes().startswith(PNG_MAGIC)
    for name in ("summary.md", "summary.txt", "summary.csv", "runs.csv", "learning_curves.csv",
                 "episodes.csv"):  # fmt: skip
        text = (tmp_path / name).read_text()
        # A NaN printed as a word ("provenance.json" is not one).
        assert not re.search(r"\bnan\b", text.lower()), name
    assert "n/a (no successful episode)" in (tmp_path / "summary.md").read_text()
