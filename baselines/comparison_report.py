"""The comparison's statistics, figures and HTML page, for one task or a suite of tasks.

:func:`comparison_input` turns the report's per-row summaries
(:func:`baselines.harness.report.write_report`) of each task into the input of
:func:`baselines.harness.comparison.analyse`; :func:`write_outputs` writes the
statistics (``comparison.md``, CSV files, figures) and ``report.html``: one
self-contained page with the tables, every figure and, per agent and task, replays of a
typical episode and of each kind of failure (:mod:`baselines.replays`).

``python -m baselines.comparison_report FOLDER`` re-analyses a published report folder
from its CSV files alone (``episodes.csv``, ``learning_curves.csv``, ``summary.csv``), so
the folders under ``docs/results/`` get the paired tables and rliable's figures without
their run folders (and without replays, which need the trained policies).
"""

from __future__ import annotations

import os
import platform
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Annotated, Any

import tyro

from aibo_common.files import write_text_atomic
from aibo_common.spec import ENV_ID
from baselines.harness.aggregates import RLIABLE_REPS
from baselines.harness.cli import fail, parse
from baselines.harness.comparison import (
    DEFAULT_REFERENCE,
    FIGURES,
    ComparisonInput,
    ComparisonResult,
    TaskData,
    analyse,
    comparison_markdown,
    improvement_table,
    matrix_table,
    metrics_table,
    paired_markdown,
    paired_table,
    read_report_folder,
    write_comparison,
)
from baselines.harness.html_page import PageSection, figure_files, write_page
from baselines.harness.jobs import Job, job_dir
from baselines.harness.report import GroupSummary, ReportInfo, write_report

PAGE_FILE = "report.html"
"""The comparison's HTML page in its results folder."""
REPORT_FIGURES = {
    "learning_curves.png": "Learning curves (held-out success and return against env steps)",
    "commands_to_ball.png": "Commands to the ball, final evaluations",
}
"""The standard report's figures, shown per task."""


@dataclass(frozen=True)
class TaskReport:
    """One task's report: where it is and its rows.

    Attributes:
        task: The env id.
        folder: Its report folder (``summary.md``, the standard figures).
        summaries: Its rows (:func:`baselines.harness.report.write_report`).
    """

    task: str
    folder: Path
    summaries: Sequence[GroupSummary]


def comparison_input(
    title: str, reports: Sequence[TaskReport], reference: str = DEFAULT_REFERENCE
) -> ComparisonInput:
    """The analysis input of one or more tasks' report rows."""
    agents: dict[str, None] = {}
    labels: dict[str, str] = {}
    learners: set[str] = set()
    tasks = []
    for report in reports:
        episodes, curves = [], {}
        for s in report.summaries:
            agents.setdefault(s.group)
            labels[s.group] = s.label
            if s.learner:
                learners.add(s.group)
                curves[s.group] = [run.curve for run in s.ok_runs if run.curve]
            episodes += [e for run in s.ok_runs for e in run.episodes]
        tasks.append(TaskData(report.task, episodes, curves))
    return ComparisonInput(title, tuple(agents), labels, tuple(tasks), reference,
                           frozenset(learners))  # fmt: skip


def _summary_rows(summaries: Sequence[GroupSummary]) -> tuple[list[str], list[list[str]]]:
    header = ["Agent", "Runs", "Success (Wilson 95 % CI)", "Commands to ball (t 95 % CI)",
              "Env steps"]  # fmt: skip
    rows = []
    for s in summaries:
        if not s.ok_runs:
            rows.append([s.label, f"0 (+{s.failed} failed)", "no finished run", "—", "—"])
            continue
        success = f"{100 * s.success.value:.1f} %"
        if s.success.has_interval:
            success += f" ({100 * s.success.low:.1f}–{100 * s.success.high:.1f})"
        commands = "n/a" if s.commands.value != s.commands.value else f"{s.commands.value:.2f}"
        if s.commands.has_interval:
            commands += f" ({s.commands.low:.1f}–{s.commands.high:.1f})"
        steps = f"{s.mean_of('env_steps'):.0f}" if s.learner else "0 (fixed)"
        rows.append([s.label, str(len(s.ok_runs)), success, commands, steps])
    return header, rows


def write_outputs(
    output: Path,
    result: ComparisonResult,
    reports: Sequence[TaskReport],
    results_dir: Path | None,
    command: str | None = None,
    replays: bool = True,
) -> Path:
    """Write the statistics into ``output`` and the HTML page; returns the page's path.

    Args:
        output: The comparison's folder (``comparison.md`` and ``report.html`` go there).
        result: The analysis.
        reports: The tasks' reports (their standard figures go on the page).
        results_dir: The folder holding the jobs' ``runs/`` (None: no run folders, no replays).
        command: The command line, for the page.
        replays: Render replays (slow: about a second per frame with software OpenGL).
    """
    write_comparison(output, result)
    source = result.source
    sections = [PageSection(
        "What was compared",
        [f"Written {time.strftime('%Y-%m-%d %H:%M %Z')} on {platform.node() or 'unknown'} "
         f"({os.cpu_count()} CPUs). " + (f"Command: `{command}`." if command else ""),
         f"Reference of the paired tables: **{source.label(source.reference)}**.",
         *result.notes],
    )]  # fmt: skip
    for report in reports:
        section = PageSection(f"Task {report.task}")
        if report.summaries:
            section.tables.append(_summary_rows(report.summaries))
        header, rows = paired_table(result, report.task)
        if rows:
            section.paragraphs.append(
                f"Paired against {source.label(source.reference)} on the same held-out "
                "episodes (negative = faster; readings only where the interval excludes 0):"
            )
            section.tables.append((header, rows))
        section.figures += figure_files(report.folder, REPORT_FIGURES)
        sections.append(section)
    overall = PageSection("Over all tasks" if len(reports) > 1 else "Aggregate metrics")
    if len(reports) > 1:
        overall.tables.append(matrix_table(result))
        overall.paragraphs += [
            f"On {task} the best learner ({source.label(best)}) and the worst "
            f"({source.label(worst)}) have score intervals that do not overlap."
            for task, best, worst in result.separated_learners()
        ]
    if result.metrics:
        overall.tables += [metrics_table(result), improvement_table(result)]
    overall.figures += figure_files(output, FIGURES)
    sections.append(overall)
    if replays and results_dir is not None:
        from baselines.replays import agent_replays

        for report in reports:
            section = PageSection(f"Replays on {report.task}", [
                "Overview and the robot's eye; each frame captioned with the command, theta "
                "(the head's pan target, rad) and d (ball pixels); the table under each has "
                "every command."])  # fmt: skip
            for s in report.summaries:
                folders = [job_dir(results_dir, run.job) for run in s.ok_runs]
                try:
                    shown, note = agent_replays(s.group, folders)
                except Exception as error:  # noqa: BLE001  (a replay must not cost the report)
                    shown, note = [], f"no replay: {type(error).__name__}: {error}"
                if shown:
                    section.replays[s.label] = shown
                if note:
                    section.notes[s.label] = note
            sections.append(section)
    elif not replays:
        sections.append(PageSection("Replays", ["Not rendered for this report (`--no-replays`, an "
                                                "interrupted run, or no run folders)."]))  # fmt: skip
    return write_page(output / PAGE_FILE, source.title, sections,
                      footer="Statistics: scipy.stats.bootstrap (paired tables, matrix), rliable "
                      "(aggregate metrics, profiles, sample efficiency).")  # fmt: skip


def write_reports(
    output: Path,
    jobs: Sequence[Job],
    records: Sequence[dict[str, Any]],
    info: ReportInfo,
    tasks: Sequence[str],
    reference: str = DEFAULT_REFERENCE,
    replays: bool = True,
) -> ComparisonResult:
    """Every file of a comparison's report: the standard report, the statistics, the page.

    One task: the standard report (:func:`~baselines.harness.report.write_report`) in
    ``output`` with the paired table in its ``summary.md``, then ``comparison.md`` and
    ``report.html`` beside it. Several tasks (a suite): each task's standard report in
    ``output/<task>/``, and in ``output`` the suite's ``summary.md`` (the agents x tasks
    matrix, the aggregates over tasks, the paired tables), ``comparison.md`` and
    ``report.html``.

    Args:
        output: The results folder (holding ``runs/``).
        jobs: The jobs to report, in table order.
        records: Their records.
        info: The report's title, settings and times.
        tasks: The tasks, in order (a job's task is its config's ``env_id``, else the
            default task).
        reference: The paired tables' reference agent.
        replays: Render replays for the page.
    """
    reports: list[TaskReport] = []
    for task in tasks:
        mine = [(j, r) for j, r in zip(jobs, records, strict=True)
                if (j.config.get("env_id") or ENV_ID) == task]  # fmt: skip
        folder = output if len(tasks) == 1 else output / task
        task_info = (
            info
            if len(tasks) == 1
            else replace(
                info, title=f"{info.title}: {task}", description=f"{info.description} Task {task}."
            )
        )
        summaries = write_report(output, [j for j, _ in mine], [r for _, r in mine], task_info,
                                 report_dir=folder)  # fmt: skip
        reports.append(TaskReport(task, folder, summaries))
    result = analyse(comparison_input(info.title.replace("`", ""), reports, reference))
    links = (
        "\nStatistics: [comparison.md](comparison.md) (paired tables, rliable's "
        "aggregates and figures); everything on one page: [report.html](report.html).\n"
    )
    if len(tasks) == 1:
        summary = reports[0].folder / "summary.md"
        text = summary.read_text(encoding="utf-8")
        marker = "## Per run"
        section = paired_markdown(result) + links + "\n"
        text = text.replace(marker, section + marker, 1) if marker in text else text + section
        write_text_atomic(summary, text)
    else:
        head = [f"# {info.title}\n", info.description + "\n", info.settings + "\n",
                "Per task: " + ", ".join(f"[{r.task}]({r.task}/summary.md)" for r in reports)
                + "." + links]  # fmt: skip
        body = comparison_markdown(result).split("\n", 1)[1]
        write_text_atomic(output / "summary.md", "\n".join(head) + body)
    write_outputs(output, result, reports, output, command=info.command, replays=replays)
    return result


@dataclass(frozen=True)
class ReanalyseArgs:
    """Options of ``python -m baselines.comparison_report``."""

    folder: Annotated[str, tyro.conf.Positional]
    """A comparison's report folder (with episodes.csv; learning_curves.csv and summary.csv if any)."""
    reference: str = DEFAULT_REFERENCE
    """The agent every other is paired against."""
    task: str = ENV_ID
    """The task the folder's episodes ran on (its env id)."""
    bootstrap_reps: int = RLIABLE_REPS
    """Bootstrap replications of rliable's intervals (fewer: faster, rougher ends)."""


def main(argv: Sequence[str] | None = None) -> int:
    """Re-analyse a report folder from its CSV files; returns 0 (2 for a bad folder)."""
    prog = "python -m baselines.comparison_report"
    args = parse(ReanalyseArgs, argv, prog, __doc__.split("\n", 1)[0] if __doc__ else "")
    folder = Path(args.folder)
    try:
        data, labels, learners = read_report_folder(folder, args.task)
    except (OSError, ValueError) as error:
        fail(prog, str(error))
    agents = tuple(dict.fromkeys(str(row["agent"]) for row in data.episodes))
    if args.reference not in agents:
        fail(prog, f"--reference {args.reference!r} has no episodes in {folder}; "
                   f"agents: {', '.join(agents)}")  # fmt: skip
    if args.bootstrap_reps < 100:
        fail(prog, f"--bootstrap-reps must be >= 100, got {args.bootstrap_reps}")
    title = f"Agent comparison on {args.task} ({folder.name})"
    result = analyse(ComparisonInput(title, agents, labels, (data,), args.reference,
                                     frozenset(learners)), args.bootstrap_reps)  # fmt: skip
    page = write_outputs(folder, result, [TaskReport(args.task, folder, [])], None,
                         command=f"{prog} {' '.join(argv if argv is not None else sys.argv[1:])}",
                         replays=False)  # fmt: skip
    print(f"written: {folder / 'comparison.md'}, {page}")
    return 0


if __name__ == "__main__":
    os.environ.setdefault("MPLBACKEND", "Agg")
    sys.exit(main())
