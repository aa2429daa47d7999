"""The report of every experiment: tables, plots and the text summary.

:func:`write_report` takes the jobs and result records of
:func:`baselines.harness.run.run_jobs` and writes into the experiment folder ``summary.md``, ``summary.csv``,
``runs.csv``, ``learning_curves.csv``, ``episodes.csv``, ``learning_curves.png``,
``commands_to_ball.png`` and ``summary.txt``. Rows are the jobs' groups (agents,
variants or modes).

Statistics (:mod:`baselines.harness.stats`): each job's final evaluation gives one success rate,
one mean commands-to-ball (over its successful episodes) and one mean return.

- **Success rate**: all final-evaluation episodes of a row pooled (every run has the same
  number of episodes, so this is also the mean over runs), with the Wilson 95 % interval;
  the range over runs is shown beside it, since runs of one learner can differ more than
  episodes do.
- **Commands to the ball** and **return**: the mean over runs with a Student t 95 %
  interval over runs, clipped to what is possible (commands in ``[1, MAX_EPISODE_STEPS]``, returns
  ``>= 0``); a commands figure from a row with under 50 % success names how many
  successful episodes it rests on. The SD of commands is over all successful episodes.
- **First >= 90 %**: per learner run, the first learning-curve point (periodic held-out
  evaluation) with at least 90 % success; the median over the runs that got there, and
  how many did. **Runs ending >= 90 %** counts the runs whose *final* evaluation is at
  least 90 %.

This module imports neither torch nor SB3 (matplotlib through its object API only).
"""

from __future__ import annotations

import io
import json
import math
import os
import platform
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from aibo_common.files import save_figure_atomic, write_csv_atomic, write_text_atomic
from aibo_common.provenance import provenance
from aibo_common.spec import MAX_EPISODE_STEPS
from baselines.harness.jobs import (
    EPISODE_FIELDS,
    EPISODES_FILE,
    Job,
    job_dir,
    job_env_ids,
    read_csv_rows,
)
from baselines.harness.stats import (
    Interval,
    curves_on_grid,
    steps_to_threshold,
    t_interval,
    wilson_interval,
)

if TYPE_CHECKING:
    from matplotlib.figure import Figure

SUCCESS_THRESHOLD = 0.9
"""The success rate the "first >= 90 %" and "runs ending >= 90 %" columns count."""
_AT = f"≥ {100 * SUCCESS_THRESHOLD:.0f} %"  # how tables write "at least the threshold"
LOW_SUCCESS = 0.5
"""Below this success rate a commands figure says how few episodes it rests on."""
SB3_RUN_FILE = "run.json"
"""An SB3 run folder's record (``baselines.sb3.training``), read for its ``selection``."""
COMMANDS_BOUNDS = (1.0, float(MAX_EPISODE_STEPS))
"""The possible range of commands to the ball."""
RETURN_BOUNDS = (0.0, math.inf)
"""The possible range of returns (every reward is >= 0)."""
RUN_FIELDS = (
    "agent", "label", "seed", "status", "success_rate", "mean_commands_to_ball",
    "std_commands_to_ball", "successful_episodes", "mean_return", "falls", "env_steps",
    "pretrain_env_steps", "steps_to_90", "wall_time_s", "error",
)  # fmt: skip
SUMMARY_FIELDS = (
    "agent", "label", "runs", "failed", "episodes", "success_rate", "success_rate_ci95_low",
    "success_rate_ci95_high", "success_rate_min_run", "success_rate_max_run",
    "mean_commands_to_ball", "mean_commands_to_ball_ci95_low", "mean_commands_to_ball_ci95_high",
    "successful_episodes", "sd_commands_to_ball", "mean_return", "mean_return_ci95_low",
    "mean_return_ci95_high", "env_steps", "pretrain_env_steps", "steps_to_90_median",
    "runs_reached_90",
    "runs_ending_90", "wall_time_s",
)  # fmt: skip
CURVE_COLUMNS = ("agent", "seed", "env_steps", "success_rate", "mean_return",
                 "mean_commands_to_ball")  # fmt: skip
"""Columns of the report's ``learning_curves.csv`` (all runs, long format)."""
EPISODE_COLUMNS = ("agent", "run_seed", *EPISODE_FIELDS)
"""Columns of the report's ``episodes.csv`` (``seed`` is the held-out reset seed)."""


@dataclass(frozen=True)
class ReportInfo:
    """What the report says about the experiment besides its results.

    Attributes:
        title: The Markdown title.
        description: One paragraph on what was run.
        settings: One paragraph of settings (seeds, budgets, evaluation).
        command: The command line, for the record.
        workers: Worker processes used.
        wall_time_s: This invocation's wall time.
        curve_episodes: Held-out episodes per learning-curve point.
        left_out: Jobs of the experiment the report does not hold, to be named.
        row_title: The heading of the tables' first column (what a row is).
    """

    title: str
    description: str
    settings: str
    command: str | None = None
    workers: int = 1
    wall_time_s: float = math.nan
    curve_episodes: int = 0
    left_out: tuple[str, ...] = ()
    row_title: str = "Agent"


@dataclass
class Run:
    """One finished or failed job, as the report sees it."""

    job: Job
    record: dict[str, Any]
    episodes: list[dict[str, Any]] = field(default_factory=list)
    curve: list[dict[str, float]] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """Whether the job finished."""
        return self.record["status"] == "ok"

    @property
    def evaluation(self) -> dict[str, float]:
        """Its final evaluation summary."""
        return dict(self.record["evaluation"])

    @property
    def selected_step(self) -> float | None:
        """Env steps of the snapshot its final evaluation scored (None: not trained).

        A best-snapshot selection (``run.json``'s ``selection``) names the step it chose;
        otherwise the final evaluation scores the policy at the curve's last point.
        """
        if not self.curve:
            return None
        chosen = self.record.get("selected_env_steps")
        return float(chosen) if chosen is not None else float(self.curve[-1]["env_steps"])

    @property
    def steps_to_90(self) -> int | None:
        """Env steps of its first learning-curve point at >= 90 % (None if none)."""
        steps = [row["env_steps"] for row in self.curve]
        rates = [row["success_rate"] for row in self.curve]
        return steps_to_threshold(steps, rates, SUCCESS_THRESHOLD)


@dataclass
class GroupSummary:
    """The figures of one row (agent, variant or mode) over its runs."""

    group: str
    label: str
    runs: list[Run]
    failed: int
    success: Interval
    commands: Interval
    returns: Interval
    successful_episodes: int
    sd_commands: float
    learner: bool

    @property
    def ok_runs(self) -> list[Run]:
        """The finished runs."""
        return [run for run in self.runs if run.ok]

    def success_range(self) -> tuple[float, float]:
        """Lowest and highest final success rate of a run (NaN if none)."""
        rates = [run.evaluation["success_rate"] for run in self.ok_runs]
        return (min(rates), max(rates)) if rates else (math.nan, math.nan)

    def reached_90(self) -> list[int]:
        """Env steps to the first >= 90 % point of the runs that got there."""
        return [s for run in self.ok_runs if (s := run.steps_to_90) is not None]

    def ending_90(self) -> int:
        """Runs whose final evaluation is at >= 90 % success."""
        return sum(run.evaluation["success_rate"] >= SUCCESS_THRESHOLD for run in self.ok_runs)

    def mean_of(self, key: str) -> float:
        """Mean over finished runs of a record entry (NaN if none)."""
        values = [float(run.record[key]) for run in self.ok_runs]
        return float(np.mean(values)) if values else math.nan

    @property
    def pretrain_env_steps(self) -> float:
        """Mean env steps on a pre-training env (0 for runs that had none, or NaN)."""
        values = [float(run.record.get("pretrain_env_steps", 0)) for run in self.ok_runs]
        return float(np.mean(values)) if values else math.nan


def _load_run(output_dir: Path, job: Job, record: dict[str, Any]) -> Run:
    run = Run(job, record)
    if not run.ok:
        return run
    folder = job_dir(output_dir, job)
    run.episodes = [{"agent": job.group, "run_seed": job.seed, **row}
                    for row in read_csv_rows(folder / EPISODES_FILE)]  # fmt: skip
    if record.get("learning_curve"):
        run.curve = [{k: float(v) if v != "" else math.nan for k, v in row.items()}
                     for row in read_csv_rows(folder / record["learning_curve"])]  # fmt: skip
        chosen = _selected_env_steps(folder)
        if chosen is not None:
            run.record = {**record, "selected_env_steps": chosen}
    return run


def _selected_env_steps(folder: Path) -> int | None:
    """The step a best-snapshot selection chose, from an SB3 run's ``run.json`` (or None)."""
    try:
        info = json.loads((folder / SB3_RUN_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return None
    selection = info.get("selection") if isinstance(info, dict) else None
    chosen = selection.get("chosen_env_steps") if isinstance(selection, dict) else None
    return int(chosen) if isinstance(chosen, int) and not isinstance(chosen, bool) else None


def aggregate(
    output_dir: Path, jobs: Sequence[Job], records: Sequence[dict[str, Any]]
) -> list[GroupSummary]:
    """The per-row figures of an experiment (module docstring), in the jobs' row order."""
    runs: dict[str, list[Run]] = {}
    for job, record in zip(jobs, records, strict=True):
        runs.setdefault(job.group, []).append(_load_run(Path(output_dir), job, record))
    summaries = []
    for group, members in runs.items():
        ok = [run for run in members if run.ok]
        episodes = [e for run in ok for e in run.episodes]
        successes = [e for e in episodes if e["success"] == "True"]
        commands = [float(e["commands_to_ball"]) for e in successes]
        summaries.append(
            GroupSummary(
                group=group,
                label=members[0].job.label,
                runs=members,
                failed=len(members) - len(ok),
                success=wilson_interval(len(successes), len(episodes)),
                commands=t_interval(
                    [run.evaluation["mean_commands_to_ball"] for run in ok], *COMMANDS_BOUNDS
                ),
                returns=t_interval([run.evaluation["mean_return"] for run in ok], *RETURN_BOUNDS),
                successful_episodes=len(successes),
                sd_commands=float(np.std(commands)) if commands else math.nan,
                learner=any(run.curve for run in ok),
            )
        )
    return summaries


# --- formatting -----------------------------------------------------------------------


def _fmt(value: float | None, digits: int = 1, percent: bool = False) -> str:
    if value is None or math.isnan(value):
        return "n/a"
    return f"{100 * value:.{digits}f} %" if percent else f"{value:.{digits}f}"


def _ci(interval: Interval, digits: int = 1, percent: bool = False) -> str:
    """``value (low–high)``; the value alone when no interval exists (one run)."""
    text = _fmt(interval.value, digits, percent)
    if text == "n/a" or not interval.has_interval:
        return text
    scale = 100.0 if percent else 1.0
    return f"{text} ({scale * interval.low:.{digits}f}–{scale * interval.high:.{digits}f})"


def _commands_cell(value: str, success_rate: float, successful_episodes: int) -> str:
    if value == "n/a":
        return "n/a (no successful episode)"
    if success_rate < LOW_SUCCESS:
        plural = "s" if successful_episodes != 1 else ""
        return f"{value} (only {successful_episodes} successful episode{plural})"
    return value


def _range_cell(low: float, high: float) -> str:
    if low == high:
        return _fmt(low, 0, True)
    return f"{_fmt(low, 0, True)}–{_fmt(high, 0, True)}"


def _first_90_cell(summary: GroupSummary) -> str:
    if not summary.learner:
        return "not trained"
    reached = summary.reached_90()
    runs = len(summary.ok_runs)
    if not reached:
        return f"never (0/{runs} runs)"
    return f"{np.median(reached):.0f} ({len(reached)}/{runs} runs)"


def _env_steps_cell(summary: GroupSummary) -> str:
    return _fmt(summary.mean_of("env_steps"), 0) if summary.learner else "0 (fixed)"


def _minutes(seconds: float) -> str:
    return "n/a" if math.isnan(seconds) else f"{seconds / 60.0:.1f} min"


def _summary_row(s: GroupSummary) -> dict[str, Any]:
    low, high = s.success_range()
    reached = s.reached_90()
    return {
        "agent": s.group, "label": s.label, "runs": len(s.ok_runs), "failed": s.failed,
        "episodes": s.success.n, "success_rate": s.success.value,
        "success_rate_ci95_low": s.success.low, "success_rate_ci95_high": s.success.high,
        "success_rate_min_run": low, "success_rate_max_run": high,
        "mean_commands_to_ball": s.commands.value,
        "mean_commands_to_ball_ci95_low": s.commands.low,
        "mean_commands_to_ball_ci95_high": s.commands.high,
        "successful_episodes": s.successful_episodes, "sd_commands_to_ball": s.sd_commands,
        "mean_return": s.returns.value, "mean_return_ci95_low": s.returns.low,
        "mean_return_ci95_high": s.returns.high, "env_steps": s.mean_of("env_steps"),
        "pretrain_env_steps": s.pretrain_env_steps,
        "steps_to_90_median": float(np.median(reached)) if reached else math.nan,
        "runs_reached_90": len(reached) if s.learner else "",
        "runs_ending_90": s.ending_90(), "wall_time_s": s.mean_of("wall_time_s"),
    }  # fmt: skip


def _run_row(run: Run) -> dict[str, Any]:
    row: dict[str, Any] = {
        "agent": run.job.group, "label": run.job.label, "seed": run.job.seed,
        "status": run.record["status"], "wall_time_s": run.record.get("wall_time_s"),
        "error": run.record.get("error", ""),
    }  # fmt: skip
    if run.ok:
        e = run.evaluation
        row.update(
            success_rate=e["success_rate"], mean_commands_to_ball=e["mean_commands_to_ball"],
            std_commands_to_ball=e["std_commands_to_ball"],
            successful_episodes=round(e["success_rate"] * e["episodes"]),
            mean_return=e["mean_return"], falls=int(e["falls"]),
            env_steps=run.record["env_steps"],
            pretrain_env_steps=run.record.get("pretrain_env_steps", 0),
            steps_to_90=run.steps_to_90 or "",
        )  # fmt: skip
    return row


# --- writing --------------------------------------------------------------------------


def write_report(
    output_dir: str | Path,
    jobs: Sequence[Job],
    records: Sequence[dict[str, Any]],
    info: ReportInfo,
    report_dir: str | Path | None = None,
    sections: Callable[[list[GroupSummary]], str] | None = None,
) -> list[GroupSummary]:
    """Write the experiment's tables, plots and summary into ``output_dir``.

    Args:
        output_dir: The experiment folder (jobs' folders are under ``runs/``).
        jobs: The jobs to report, in table order.
        records: Their result records (:func:`baselines.harness.jobs.execute`).
        info: Title, settings and times.
        report_dir: Where the report's files go (default: ``output_dir``), e.g. one
            folder per task of a suite whose jobs share ``output_dir``.
        sections: Called with the summaries; the Markdown it returns goes into
            ``summary.md`` before the per-run table (e.g. the paired comparisons).

    Returns:
        The per-row summaries.
    """
    output = Path(output_dir)
    target = Path(report_dir) if report_dir is not None else output
    summaries = aggregate(output, jobs, records)
    runs = [run for s in summaries for run in s.runs]
    write_csv_atomic(target / "runs.csv", [_blank_nan(_run_row(r)) for r in runs], RUN_FIELDS)
    write_csv_atomic(target / "summary.csv", [_blank_nan(_summary_row(s)) for s in summaries],
                     SUMMARY_FIELDS)  # fmt: skip
    curve_rows = [
        _blank_nan({"agent": run.job.group, "seed": run.job.seed,
                    **{k: row[k] for k in CURVE_COLUMNS[3:]}, "env_steps": int(row["env_steps"])})
        for run in runs for row in run.curve
    ]  # fmt: skip
    write_csv_atomic(target / "learning_curves.csv", curve_rows, CURVE_COLUMNS)
    episodes = [e for run in runs for e in run.episodes]
    write_csv_atomic(target / "episodes.csv", episodes, EPISODE_COLUMNS)
    plot_learning_curves(target / "learning_curves.png", summaries, info)
    plot_commands(target / "commands_to_ball.png", summaries)
    text = summary_text(summaries, info)
    extra = sections(summaries) if sections is not None else ""
    write_text_atomic(target / "summary.txt", text)
    made = report_provenance(jobs)  # once: summary.md's header and provenance.json agree
    write_text_atomic(
        target / "summary.md", summary_markdown(summaries, info, text, extra, made=made)
    )
    write_text_atomic(target / PROVENANCE_FILE, json.dumps(made, indent=2) + "\n")
    return summaries


PROVENANCE_FILE = "provenance.json"
"""The report's record of the code that made it (:func:`report_provenance`)."""


def report_provenance(jobs: Sequence[Job]) -> dict[str, Any]:
    """What made a report: :func:`aibo_common.provenance.provenance` of its jobs' envs, and when."""
    env_ids = sorted({env_id for job in jobs for env_id in job_env_ids(job.config)})
    return {"written": time.strftime("%Y-%m-%dT%H:%M:%S%z"), **provenance(tuple(env_ids))}


def _blank_nan(row: dict[str, Any]) -> dict[str, Any]:
    """The row with every NaN as an empty cell (no "nan" in a report's files)."""
    return {k: "" if isinstance(v, float) and math.isnan(v) else v for k, v in row.items()}


def plot_learning_curves(path: Path, summaries: Sequence[GroupSummary], info: ReportInfo) -> None:
    """Save :func:`learning_curves_figure` to ``path`` (PNG, 110 dpi)."""
    save_figure_atomic(learning_curves_figure(summaries, info), path, dpi=110)


MARKERS = ("o", "s", "^", "D", "v", "P", "X", "<", ">", "h")
"""One marker per row of a figure (with the colour), so rows on top of each other differ."""
OVERLAP_OFFSET = 0.8
"""Percentage points between lines of fixed controllers at the same success rate."""


def _fixed_offsets(summaries: Sequence[GroupSummary], key: str, scale: float) -> dict[str, float]:
    """Vertical offsets that keep fixed controllers' lines at one value apart."""
    values: dict[float, list[str]] = {}
    for s in summaries:
        if s.ok_runs and not any(run.curve for run in s.ok_runs):
            value = s.success.value if key == "success_rate" else s.returns.value
            values.setdefault(round(scale * value, 6), []).append(s.group)
    step = (
        OVERLAP_OFFSET if key == "success_rate" else 0.01 * max([abs(v) for v in values] or [1.0])
    )
    offsets = {}
    for groups in values.values():
        for k, group in enumerate(groups):
            offsets[group] = step * (k - (len(groups) - 1) / 2)
    return offsets


def learning_curves_figure(summaries: Sequence[GroupSummary], info: ReportInfo) -> Figure:
    """Success rate and return against env steps: each run thin, the mean bold.

    Runs are put on a common grid by :func:`baselines.harness.stats.curves_on_grid` (a run
    keeps its last value beyond its last point), so every learner has a mean line over its
    whole range; a star marks each learner's final evaluation (the table's figure) at the
    step of the snapshot it scored (a best-snapshot selection's choice, else the last
    point), so a curve that drops at the end is not mistaken for the reported policy.
    Fixed controllers are dashed lines at their final figures; lines at the same value are
    offset a little and every row has its own marker, so none hides another.
    """
    from matplotlib.figure import Figure

    figure = Figure(figsize=(12, 4.8), layout="constrained")
    axes = figure.subplots(1, 2)
    panels = ((axes[0], "success_rate", 100.0), (axes[1], "mean_return", 1.0))
    offsets = {key: _fixed_offsets(summaries, key, scale) for _, key, scale in panels}
    for index, s in enumerate(summaries):
        colour, marker = f"C{index % 10}", MARKERS[index % len(MARKERS)]
        for axis, key, scale in panels:
            runs = [run for run in s.ok_runs if run.curve]
            if runs:
                pairs = [([r["env_steps"] for r in run.curve], [r[key] for r in run.curve])
                         for run in runs]  # fmt: skip
                for steps, values in pairs:
                    axis.plot(steps, scale * np.asarray(values), color=colour, alpha=0.25, lw=0.8)
                grid, table = curves_on_grid(pairs)
                axis.plot(grid, scale * table.mean(axis=0), color=colour, lw=2, marker=marker,
                          markevery=max(1, len(grid) // 8), ms=5,
                          label=f"{s.label} (mean of {len(runs)})")  # fmt: skip
                final_key = "success_rate" if key == "success_rate" else "mean_return"
                chosen = [(run.selected_step, run.evaluation[final_key]) for run in runs]
                axis.scatter([c[0] for c in chosen], [scale * c[1] for c in chosen],
                             marker="*", s=90, color=colour, edgecolors="black",
                             linewidths=0.5, zorder=5)  # fmt: skip
            elif s.ok_runs:
                value = s.success.value if key == "success_rate" else s.returns.value
                axis.axhline(scale * value + offsets[key].get(s.group, 0.0), color=colour,
                             ls=(0, (4, 1 + index % 4)), lw=1.6,
                             label=f"{s.label} (fixed: {_fmt(value, 1, True)})")  # fmt: skip
    axes[0].axhline(100 * SUCCESS_THRESHOLD, color="grey", lw=0.5, ls=":")
    axes[0].set_ylabel("held-out success rate (%)")
    axes[1].set_ylabel("held-out mean return")
    for axis in axes:
        axis.set_xlabel("env steps (commands)")
        axis.grid(alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    from matplotlib.lines import Line2D

    handles.append(Line2D([], [], marker="*", ls="none", color="grey", markeredgecolor="black",
                          ms=10))  # fmt: skip
    labels.append("final evaluation (the table), at the snapshot it scored")
    figure.legend(handles, labels, loc="outside right center", fontsize=8)
    figure.suptitle(
        f"{info.title.replace('`', '')}: thin lines = runs, bold = mean over runs, "
        f"{info.curve_episodes} held-out episodes per point; fixed controllers' lines at "
        f"one value {OVERLAP_OFFSET} points apart",
        fontsize=9,
    )
    return figure


def plot_commands(path: Path, summaries: Sequence[GroupSummary]) -> None:
    """Save :func:`commands_figure` to ``path`` (PNG, 110 dpi)."""
    save_figure_atomic(commands_figure(summaries), path, dpi=110)


def commands_figure(summaries: Sequence[GroupSummary]) -> Figure:
    """Commands to the ball over all successful final-evaluation episodes, one row each.

    A box plot of the successful episodes of all runs (median line, quartile box), and
    the table's figure as the marker: the mean over runs of each run's mean, with its
    t interval as a bar. A row without a successful episode gets no box and says so.
    """
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    figure = Figure(figsize=(8, 0.55 * len(summaries) + 1.8), layout="constrained")
    axis = figure.subplots()
    positions = np.arange(len(summaries), 0, -1)  # first row on top
    data = [
        [float(e["commands_to_ball"]) for run in s.ok_runs for e in run.episodes
         if e["success"] == "True"]
        for s in summaries
    ]  # fmt: skip
    filled = [k for k, values in enumerate(data) if values]
    if filled:
        axis.boxplot([data[k] for k in filled], positions=positions[filled],
                     orientation="horizontal", medianprops={"color": "C1"})  # fmt: skip
    for k, s in enumerate(summaries):
        if not data[k]:
            axis.text(1.0, positions[k], "no successful episode", va="center", fontsize=8,
                      color="grey")  # fmt: skip
            continue
        mean = s.commands
        if mean.has_interval:
            axis.plot([mean.low, mean.high], [positions[k]] * 2, color="C2", lw=2.5, alpha=0.7)
        axis.plot([mean.value], [positions[k]], marker="^", color="C2", ls="none")
    axis.set_yticks(positions, [f"{s.label} (n={s.successful_episodes})" for s in summaries])
    axis.set_ylim(0.3, len(summaries) + 0.7)
    axis.set_xlabel("commands to the ball (successful episodes of all runs)")
    axis.set_title("Commands to the ball, final evaluations", fontsize=10)
    axis.grid(alpha=0.3, axis="x")
    axis.legend(
        handles=[
            Line2D([], [], color="C1", label="median (box: quartiles)"),
            Line2D(
                [],
                [],
                color="C2",
                marker="^",
                lw=2.5,
                alpha=0.8,
                label="mean of run means, 95 % t interval (the table)",
            ),
        ],  # fmt: skip
        loc="lower right",
        fontsize=8,
    )
    return figure


def summary_text(summaries: Sequence[GroupSummary], info: ReportInfo) -> str:
    """One line per row (what ``summary.txt`` holds)."""
    lines = [info.description]
    for s in summaries:
        if not s.ok_runs:
            lines.append(f"- {s.label}: no finished run ({s.failed} failed).")
            continue
        commands = _commands_cell(_ci(s.commands), s.success.value, s.successful_episodes)
        text = (
            f"- {s.label}: success {_ci(s.success, 1, True)} over {len(s.ok_runs)} run(s), "
            f"commands to the ball {commands}, return {_ci(s.returns, 2)}; "
            f"{s.ending_90()}/{len(s.ok_runs)} runs end at {_AT}"
        )
        if s.learner:
            text += f"; {_env_steps_cell(s)} env steps; first {_AT}: {_first_90_cell(s)}"
            if s.pretrain_env_steps > 0:
                text += f" (after {_fmt(s.pretrain_env_steps, 0)} pre-training env steps)"
        if s.failed:
            text += f"; {s.failed} run(s) FAILED"
        lines.append(text + ".")
    for run in (r for s in summaries for r in s.runs if not r.ok):
        lines.append(f"FAILED: {run.job.title}: {run.record['error']}")
    if info.left_out:
        lines.append("Not in this report (not finished here): " + ", ".join(info.left_out) + ".")
    return "\n".join(lines) + "\n"


def _resumed_note(runs: Sequence[Run]) -> str:
    resumed = sum(bool(run.record.get("resumed")) for run in runs)
    if not resumed:
        return ""
    return f"; {resumed} job(s) resumed an interrupted run and count only their last session"


def summary_markdown(
    summaries: Sequence[GroupSummary],
    info: ReportInfo,
    text: str,
    extra: str = "",
    made: Mapping[str, Any] | None = None,
) -> str:
    """The whole ``summary.md`` (``extra``: Markdown put before the per-run table).

    ``made`` is the report's :func:`report_provenance` (default: that of the runs' jobs).
    """
    runs = [run for s in summaries for run in s.runs]
    compute = sum(float(r.record.get("wall_time_s") or 0.0) for r in runs)
    out = io.StringIO()
    out.write(f"# {info.title}\n\n")
    if info.command:
        out.write(f"Command: `{info.command}`\n\n")
    if made is None:
        made = report_provenance([run.job for run in runs])
    envs_text = ", ".join(made["envs"]) or "none"
    out.write(
        f"Code: aibo-approach-ball {made['package_version']}, commit "
        f"{made['commit'] or 'unknown (not a checkout)'}; envs {envs_text}; "
        + ", ".join(f"{k} {v}" for k, v in made["libraries"].items())
        + f" (all in `{PROVENANCE_FILE}`).\n\n"
    )
    out.write(
        f"Written {time.strftime('%Y-%m-%d %H:%M %Z')} on {platform.node() or 'unknown'} "
        f"({os.cpu_count()} CPUs, {platform.platform()}). **Compute time**: the jobs' own "
        f"run times sum to {_minutes(compute)} (including jobs finished by earlier "
        f"invocations and reused{_resumed_note(runs)}). **Wall time of this invocation**: "
        f"{_minutes(info.wall_time_s)} with {info.workers} worker(s).\n\n"
    )
    out.write(info.settings + "\n\n")
    if info.left_out:
        out.write("**Not in this report** (not finished in this folder with the current "
                  "settings and code): " + ", ".join(info.left_out) + ".\n\n")  # fmt: skip
    # Pre-training steps (the kinematic twin) get a column of their own, only when a run
    # has some: they are never added to the env steps.
    pretrained = any(float(r.record.get("pretrain_env_steps") or 0) > 0 for r in runs if r.ok)
    twin_head, twin_rule = (" | Pre-training env steps", "---|") if pretrained else ("", "")
    out.write(
        f"| {info.row_title} | Runs | Success rate (95 % CI) | Success per run (min–max) "
        f"| Commands to ball (95 % CI) | SD commands | Mean return (95 % CI) | Env steps{twin_head} "
        f"| First {_AT} at, env steps (median) | Runs ending {_AT} | Compute / run |\n"
        f"|---|---|---|---|---|---|---|---|{twin_rule}---|---|---|\n"
    )
    for s in summaries:
        count = f"{len(s.ok_runs)}" + (f" (+{s.failed} failed)" if s.failed else "")
        if not s.ok_runs:
            out.write(f"| {s.label} | {count} | no finished run |"
                      + " — |" * (8 + pretrained) + "\n")  # fmt: skip
            continue
        twin_cell = f" | {_fmt(s.pretrain_env_steps, 0)}" if pretrained else ""
        low, high = s.success_range()
        commands = _commands_cell(_ci(s.commands), s.success.value, s.successful_episodes)
        out.write(
            f"| {s.label} | {count} | {_ci(s.success, 1, True)} "
            f"| {_range_cell(low, high)} | {commands} "
            f"| {_fmt(s.sd_commands)} | {_ci(s.returns, 2)} | {_env_steps_cell(s)}{twin_cell} "
            f"| {_first_90_cell(s)} | {s.ending_90()}/{len(s.ok_runs)} "
            f"| {_fmt(s.mean_of('wall_time_s'), 0)} s |\n"
        )
    out.write(
        "\nSuccess rate: all final-evaluation episodes of the row pooled, with the Wilson "
        "95 % interval (episode-to-episode uncertainty; the range over runs beside it shows "
        "how much runs differ). Commands to ball and mean return: mean over runs of each "
        "run's final evaluation, with a Student t 95 % interval over runs clipped to the "
        f"possible range (commands {COMMANDS_BOUNDS[0]:.0f}–{COMMANDS_BOUNDS[1]:.0f}, return "
        ">= 0); no interval for a single run. SD "
        f"commands: over all successful episodes. First {_AT}: the first learning-curve "
        f"evaluation of a run with success {_AT}, median over the runs that got "
        f"there. Runs ending {_AT}: runs whose final evaluation is {_AT}. "
        "Compute / run: a job's own wall time."
        + (
            " Pre-training env steps: steps on the pre-training env (the kinematic twin) "
            "before the env steps on AiboApproachBall-v0, which alone are in Env steps and "
            "on the learning curves' x axis."
            if pretrained
            else ""
        )
        + "\n\n"
    )
    out.write("![learning curves](learning_curves.png)\n\n![commands](commands_to_ball.png)\n\n")
    if extra:
        out.write(extra.rstrip() + "\n\n")
    out.write(
        f"## Per run\n\n| {info.row_title} | Seed | Status | Success | Commands | Return | Env steps"
        f"{twin_head} | First {_AT} at | Compute |\n|---|---|---|---|---|---|---|{twin_rule}---|---|\n"
    )
    for run in runs:
        if not run.ok:
            out.write(f"| {run.job.label} | {run.job.seed} | FAILED: {run.record['error']} "
                      "|" + " — |" * (6 + pretrained) + "\n")  # fmt: skip
            continue
        twin_cell = f" | {run.record.get('pretrain_env_steps', 0)}" if pretrained else ""
        e = run.evaluation
        successes = round(e["success_rate"] * e["episodes"])
        commands = _commands_cell(_fmt(e["mean_commands_to_ball"]), e["success_rate"], successes)
        first = run.steps_to_90
        first_text = str(first) if first is not None else ("never" if run.curve else "not trained")
        out.write(
            f"| {run.job.label} | {run.job.seed} | ok | {_fmt(e['success_rate'], 0, True)} "
            f"| {commands} | {_fmt(e['mean_return'], 2)} | {run.record['env_steps']}{twin_cell} "
            f"| {first_text} | {run.record['wall_time_s']:.0f} s |\n"
        )
    out.write("\n## Summary\n\n" + text)
    return out.getvalue()
