"""The comparison's statistics report: paired tables, rliable aggregates, figures.

:func:`analyse` takes every agent's final-evaluation episodes (and learning curves) on
one or more tasks and computes, with :mod:`baselines.harness.paired` and
:mod:`baselines.harness.aggregates`:

- per task, each agent against the reference (the handcrafted controller by default):
  the paired differences in commands and success and P(faster), with 95 % intervals;
- per task, each agent's mean normalised score with a 95 % interval over runs and
  episodes (the agents x tasks matrix of a suite);
- over all tasks, rliable's IQM, mean, median and optimality gap, the probability of
  improvement of every pair, performance profiles and sample-efficiency curves.

:func:`write_comparison` writes them into a report folder: ``comparison.md``,
``paired.csv``, ``matrix.csv``, ``aggregates.csv``, ``improvement.csv`` and the figures
``paired.png``, ``aggregates.png``, ``profiles.png``, ``sample_efficiency.png``,
``improvement.png`` (and ``matrix.png`` for several tasks). The same input comes from a
live comparison (:mod:`baselines.compare`) or from a published folder's CSV files
(:func:`read_report_folder`), so a report without its run folders can be analysed again.

Only the figures import matplotlib (its object API); nothing here imports torch or SB3.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from aibo_common.files import save_figure_atomic, write_csv_atomic, write_text_atomic
from baselines.harness import aggregates as ag
from baselines.harness.jobs import read_csv_rows
from baselines.harness.paired import (
    EpisodeMatrix,
    PairedComparison,
    compare_all,
    episode_matrices,
    mean_interval,
    signed_commands,
)
from baselines.harness.stats import Interval

if TYPE_CHECKING:
    from matplotlib.figure import Figure

DEFAULT_REFERENCE = "handcrafted"
"""The agent every other is paired against unless ``--reference`` names another."""
FIGURES: Mapping[str, str] = {
    "paired.png": "Paired differences in commands against the reference",
    "matrix.png": "Mean normalised score, agents x tasks",
    "aggregates.png": "Aggregate metrics over runs and tasks (rliable)",
    "profiles.png": "Performance profiles (rliable)",
    "improvement.png": "Probability of improvement (rliable's statistic)",
    "sample_efficiency.png": "Sample efficiency: IQM normalised score against env steps",
}
"""The figure files and their captions."""

Curve = list[dict[str, float]]


@dataclass(frozen=True)
class TaskData:
    """One task's results.

    Attributes:
        task: Its env id.
        episodes: ``episodes.csv`` rows (``agent``, ``run_seed``, ``seed``, ``success``,
            ``commands_to_ball``, ...).
        curves: Per agent, its runs' learning curves (rows with ``env_steps``,
            ``success_rate``, ``mean_commands_to_ball``).
    """

    task: str
    episodes: Sequence[Mapping[str, Any]]
    curves: Mapping[str, Sequence[Curve]] = field(default_factory=dict)


@dataclass(frozen=True)
class ComparisonInput:
    """What :func:`analyse` compares.

    Attributes:
        title: The report's title.
        agents: Agent names in row order.
        labels: Each agent's label.
        tasks: The tasks' results.
        reference: The agent the others are paired against.
        learners: The agents that train (the best and worst learner are named per task).
    """

    title: str
    agents: tuple[str, ...]
    labels: Mapping[str, str]
    tasks: tuple[TaskData, ...]
    reference: str = DEFAULT_REFERENCE
    learners: frozenset[str] = frozenset()

    def label(self, agent: str) -> str:
        """The agent's label (its name if it has none)."""
        return str(self.labels.get(agent, agent))


@dataclass
class Cell:
    """One agent on one task: success, mean commands and the normalised score.

    Attributes:
        success: Success rate over runs and episodes.
        commands: Mean commands with failures at the limit, with its 95 % interval.
        score: The mean normalised score with its interval (NaN without a scale).
        runs: Runs.
    """

    success: float
    commands: Interval
    score: Interval
    runs: int


@dataclass
class ComparisonResult:
    """What :func:`analyse` found.

    Attributes:
        source: The input.
        paired: Per task, each agent against the reference (empty if the reference has no
            episodes there).
        cells: Per task, per agent, its :class:`Cell`.
        scales: Per task with a random and a privileged agent, the score's scale.
        scores: The normalised score matrices (None without any scale).
        metrics: Per agent, rliable's aggregate metrics.
        improvement: P(X > Y) for every ordered pair.
        profiles: Per agent, its performance profile.
        efficiency: Per learner, its sample-efficiency curve.
        notes: Things the reader must know (what is missing, why a part is absent).
    """

    source: ComparisonInput
    paired: dict[str, list[PairedComparison]] = field(default_factory=dict)
    cells: dict[str, dict[str, Cell]] = field(default_factory=dict)
    scales: dict[str, ag.ScoreScale] = field(default_factory=dict)
    scores: ag.Scores | None = None
    metrics: dict[str, dict[str, Interval]] = field(default_factory=dict)
    improvement: dict[tuple[str, str], Interval] = field(default_factory=dict)
    profiles: dict[str, ag.Profile] = field(default_factory=dict)
    efficiency: dict[str, ag.EfficiencyCurve] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)

    @property
    def tasks(self) -> tuple[str, ...]:
        """The tasks, in order."""
        return tuple(t.task for t in self.source.tasks)

    def separated_learners(self) -> list[tuple[str, str, str]]:
        """``(task, best, worst)`` where the best and worst learners' score intervals do not overlap."""
        found = []
        for task in self.tasks:
            cells = {a: c for a, c in self.cells.get(task, {}).items()
                     if a in self.source.learners and not math.isnan(c.score.value)}  # fmt: skip
            if len(cells) < 2:
                continue
            best = max(cells, key=lambda a: cells[a].score.value)
            worst = min(cells, key=lambda a: cells[a].score.value)
            if not ag.overlapping(cells[best].score, cells[worst].score):
                found.append((task, best, worst))
        return found


def analyse(source: ComparisonInput, reps: int = ag.RLIABLE_REPS) -> ComparisonResult:
    """Every statistic of the comparison (module docstring).

    Args:
        source: What to compare.
        reps: Bootstrap replications of rliable's intervals (the paired tables always use
            :data:`~baselines.harness.paired.BOOTSTRAP_RESAMPLES`).
    """
    result = ComparisonResult(source)
    by_task: dict[str, dict[str, EpisodeMatrix]] = {}
    for data in source.tasks:
        matrices = episode_matrices(data.episodes)
        ordered = {a: matrices[a] for a in source.agents if a in matrices}
        by_task[data.task] = ordered
        if source.reference in ordered:
            result.paired[data.task] = compare_all(ordered, source.reference)
        else:
            result.notes.append(
                f"{data.task}: no paired table: the reference {source.reference!r} has no "
                "finished episodes there"
            )
        scale = ag.score_scale(data.task, ordered)
        if scale is None:
            result.notes.append(
                f"{data.task}: no normalised score: it needs the agent {ag.RANDOM_AGENT!r} "
                f"(score 0) and one of {', '.join(ag.TOP_REFERENCES)} (score 1)"
            )
        else:
            result.scales[data.task] = scale
        cells = {}
        for agent, matrix in ordered.items():
            commands = mean_interval(matrix)
            score = Interval(math.nan, math.nan, math.nan, commands.n)
            if scale is not None:
                # The score falls as commands rise: the interval's ends swap.
                score = Interval(float(scale.score(commands.value)), float(scale.score(commands.high)),
                                 float(scale.score(commands.low)), commands.n)  # fmt: skip
            cells[agent] = Cell(float(matrix.success.mean()), commands, score,
                                len(matrix.run_seeds))  # fmt: skip
        result.cells[data.task] = cells
    if len(result.scales) == len(source.tasks) and result.scales:
        result.scores = ag.normalised_scores(by_task, result.scales, source.agents)
        runs = result.scores.run_scores
        result.metrics = ag.aggregate_metrics(runs, reps)
        result.improvement = ag.probabilities_of_improvement(runs, reps)
        result.profiles = ag.performance_profiles(result.scores.episode_scores, reps=reps)
        curves = {a: {t.task: list(t.curves.get(a, ())) for t in source.tasks}
                  for a in source.agents if a in source.learners}  # fmt: skip
        result.efficiency = ag.sample_efficiency(curves, result.scales, reps=reps)
        left = [a for a in source.agents if a not in runs and any(a in m for m in by_task.values())]
        if left:
            result.notes.append(
                "not in the aggregate metrics (missing on a task): " + ", ".join(left)
            )
    elif result.scales:
        result.notes.append("no aggregate metrics: some task has no normalised score")
    return result


# --- tables ---------------------------------------------------------------------------


def _pct(value: float) -> str:
    return "n/a" if math.isnan(value) else f"{100 * value:.1f} %"


def _points(interval: Interval) -> str:
    """A success difference in percentage points with its interval."""
    if math.isnan(interval.value):
        return "n/a"
    text = f"{100 * interval.value:+.1f}"
    if interval.has_interval:
        text += f" ({100 * interval.low:+.1f} to {100 * interval.high:+.1f})"
    return text


def _difference(interval: Interval) -> str:
    text = signed_commands(interval.value)
    if interval.has_interval:
        text += f" ({signed_commands(interval.low)} to {signed_commands(interval.high)})"
    return text


def _reading(comparison: PairedComparison) -> str:
    verdict = comparison.verdict
    success = comparison.success_verdict
    text = {"faster": "**faster**", "slower": "**slower**",
            "not resolved": "not resolved (CI includes 0)"}[verdict]  # fmt: skip
    if success == "slower":
        text += "; fewer successes"
    elif success == "faster":
        text += "; more successes"
    return text


def paired_table(result: ComparisonResult, task: str) -> tuple[list[str], list[list[str]]]:
    """The paired table of one task: header and rows."""
    source = result.source
    header = ["Agent", "Runs", "Episodes",
              f"Commands minus {source.label(source.reference)} (95 % CI)",
              "Success, points (95 % CI)", "P(faster) (95 % CI)", "Ties", "Reading"]  # fmt: skip
    rows = []
    for c in result.paired.get(task, []):
        rows.append([
            source.label(c.agent), str(c.runs), str(c.episodes), _difference(c.commands),
            _points(c.success), ag.interval_text(c.p_faster), _pct(c.ties), _reading(c),
        ])  # fmt: skip
    return header, rows


def matrix_table(result: ComparisonResult) -> tuple[list[str], list[list[str]]]:
    """Agents x tasks: mean normalised score (95 % CI) and success, per cell."""
    source = result.source
    header = ["Agent", *result.tasks]
    rows = []
    for agent in source.agents:
        cells = [result.cells.get(task, {}).get(agent) for task in result.tasks]
        if not any(cells):
            continue
        texts = []
        for cell in cells:
            if cell is None:
                texts.append("not run")
                continue
            score = ag.interval_text(cell.score) if not math.isnan(cell.score.value) else "n/a"
            texts.append(f"{score}; {_pct(cell.success)}; {cell.commands.value:.1f} cmds")
        rows.append([source.label(agent), *texts])
    return header, rows


def metrics_table(result: ComparisonResult) -> tuple[list[str], list[list[str]]]:
    """Rliable's aggregate metrics, one row per agent."""
    source = result.source
    header = ["Agent", "Runs x tasks", *(f"{ag.METRIC_LABELS[m]} (95 % CI)" for m in ag.METRICS)]
    rows = []
    for agent in source.agents:
        if agent not in result.metrics:
            continue
        shape = result.scores.run_scores[agent].shape if result.scores else (0, 0)
        rows.append([source.label(agent), f"{shape[0]} x {shape[1]}",
                     *(ag.interval_text(result.metrics[agent][m], 3) for m in ag.METRICS)])  # fmt: skip
    return header, rows


def improvement_table(result: ComparisonResult) -> tuple[list[str], list[list[str]]]:
    """P(row > column) for every pair (point estimates; intervals in improvement.csv)."""
    source = result.source
    names = [a for a in source.agents if a in result.metrics]
    header = ["P(row > column)", *(source.label(a) for a in names)]
    rows = []
    for x in names:
        cells = []
        for y in names:
            value = result.improvement.get((x, y))
            cells.append("—" if value is None else f"{value.value:.2f}")
        rows.append([source.label(x), *cells])
    return header, rows


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """A Markdown table (cells' ``|`` escaped)."""

    def line(cells: Sequence[str]) -> str:
        return "| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |"

    return "\n".join([line(header), "|" + "---|" * len(header), *map(line, rows)]) + "\n"


SCORE_TEXT = (
    "Normalised score per episode: (C_random - C) / (C_random - C_privileged), C an "
    "episode's commands to the ball (a failure counted as the 200-command limit), C_random "
    "the task's mean for the random agent (score 0) and C_privileged the better of the two "
    "privileged references there (true bearing, or the handcrafted controller with the "
    "search oracle; score 1)."
)
PAIRED_TEXT = (
    "Paired on the same held-out episodes: per episode, the agent's commands minus the "
    "reference's (a failure counted as 200), averaged; negative = faster. 95 % bootstrap "
    "percentile intervals (scipy.stats.bootstrap, 10,000 resamples) resample the agent's "
    "runs, the reference's runs and the episodes independently; P(faster) is the chance "
    "that the agent needs fewer commands on a random episode and pair of runs (ties count "
    "half). A reading says faster or slower only when the whole interval is on one side of 0."
)


def paired_markdown(result: ComparisonResult) -> str:
    """The paired tables (the section a comparison's ``summary.md`` shows)."""
    source = result.source
    out = [f"## Paired against {source.label(source.reference)}\n", PAIRED_TEXT + "\n"]
    for task in result.tasks:
        header, rows = paired_table(result, task)
        if len(result.tasks) > 1:
            out.append(f"### {task}\n")
        if rows:
            out.append(markdown_table(header, rows))
            out.append("\n".join(f"- {c.sentence(source.label(c.agent), source.label(c.reference))}"
                                 for c in result.paired[task]) + "\n")  # fmt: skip
        else:
            out.append("No paired table: the reference has no finished episodes here.\n")
    return "\n".join(out)


def comparison_markdown(result: ComparisonResult) -> str:
    """The whole ``comparison.md``."""
    out = [f"# {result.source.title}: paired comparisons and aggregate metrics\n",
           paired_markdown(result)]  # fmt: skip
    if len(result.tasks) > 1 and result.cells:
        header, rows = matrix_table(result)
        out += ["## Agents x tasks\n",
                "Each cell: the mean normalised score over runs and episodes (95 % bootstrap "
                "interval over runs and episodes); the success rate; the mean commands "
                f"(failures at 200). {SCORE_TEXT}\n", markdown_table(header, rows)]  # fmt: skip
        separated = result.separated_learners()
        for task, best, worst in separated:
            out.append(
                f"- On {task} the best learner ({result.source.label(best)}) and the worst "
                f"({result.source.label(worst)}) have score intervals that do not overlap.\n"
            )
        if not separated and result.source.learners:
            out.append("- On no task do the best and worst learners' intervals separate.\n")
    if result.scales:
        out.append(
            "Score scales: "
            + "; ".join(
                f"{t}: 0 = {s.random_commands:.2f} commands (random), 1 = {s.top_commands:.2f} "
                f"({result.source.label(s.top_agent)})"
                for t, s in result.scales.items()
            )
            + ".\n"
        )
    if result.metrics:
        header, rows = metrics_table(result)
        out += ["## Aggregate metrics (rliable)\n",
                f"{SCORE_TEXT} A run's score on a task is its mean over the task's episodes; "
                "IQM, mean, median and optimality gap over the (runs x tasks) matrix with 95 % "
                "stratified bootstrap intervals (rliable.library.get_interval_estimates, "
                f"{ag.RLIABLE_REPS} replications; runs resampled within each task). A fixed "
                "controller has one run: zero width over runs (its episode uncertainty is in "
                "the paired table).\n", markdown_table(header, rows)]  # fmt: skip
        header, rows = improvement_table(result)
        out += ["### Probability of improvement\n",
                "P(row > column): rliable's statistic (Mann-Whitney U / (n_x n_y) over the "
                "runs' scores, averaged over tasks); intervals in `improvement.csv`.\n",
                markdown_table(header, rows)]  # fmt: skip
    figures = [name for name in FIGURES if _figure_applies(result, name)]
    out.append("\n".join(f"![{FIGURES[n]}]({n})" for n in figures) + "\n")
    if result.notes:
        out.append("Notes:\n\n" + "\n".join(f"- {note}" for note in result.notes) + "\n")
    return "\n".join(out)


def _figure_applies(result: ComparisonResult, name: str) -> bool:
    if name == "paired.png":
        return any(result.paired.values())
    if name == "matrix.png":
        return len(result.tasks) > 1 and bool(result.scales)
    if name in ("aggregates.png", "improvement.png"):
        return bool(result.metrics)
    if name == "profiles.png":
        return bool(result.profiles)
    return bool(result.efficiency)


# --- CSV files --------------------------------------------------------------------------


def _num(value: float) -> float | str:
    return "" if math.isnan(value) else round(value, 6)


def paired_rows(result: ComparisonResult) -> list[dict[str, Any]]:
    """``paired.csv``: one row per task and agent."""
    rows = []
    for task, comparisons in result.paired.items():
        for c in comparisons:
            rows.append({
                "task": task, "agent": c.agent, "reference": c.reference, "runs": c.runs,
                "reference_runs": c.reference_runs, "episodes": c.episodes,
                "commands_difference": _num(c.commands.value),
                "commands_difference_ci95_low": _num(c.commands.low),
                "commands_difference_ci95_high": _num(c.commands.high),
                "success_difference": _num(c.success.value),
                "success_difference_ci95_low": _num(c.success.low),
                "success_difference_ci95_high": _num(c.success.high),
                "p_faster": _num(c.p_faster.value), "p_faster_ci95_low": _num(c.p_faster.low),
                "p_faster_ci95_high": _num(c.p_faster.high), "ties": _num(c.ties),
                "verdict": c.verdict,
            })  # fmt: skip
    return rows


def write_comparison(folder: str | Path, result: ComparisonResult) -> list[Path]:
    """Write ``comparison.md``, the CSV files and the figures into ``folder``.

    Returns:
        The files written.
    """
    out = Path(folder)
    written = [write_text_atomic(out / "comparison.md", comparison_markdown(result))]
    rows = paired_rows(result)
    written.append(write_csv_atomic(out / "paired.csv", rows, list(rows[0]) if rows else ["task"]))
    cells = [{"task": task, "agent": agent, "runs": c.runs, "success_rate": _num(c.success),
              "mean_commands": _num(c.commands.value), "mean_commands_ci95_low": _num(c.commands.low),
              "mean_commands_ci95_high": _num(c.commands.high), "score": _num(c.score.value),
              "score_ci95_low": _num(c.score.low), "score_ci95_high": _num(c.score.high)}
             for task, by_agent in result.cells.items() for agent, c in by_agent.items()]  # fmt: skip
    written.append(
        write_csv_atomic(out / "matrix.csv", cells, list(cells[0]) if cells else ["task"])
    )
    metric_rows = [{"agent": agent, "metric": m, "value": _num(v.value), "ci95_low": _num(v.low),
                    "ci95_high": _num(v.high)}
                   for agent, by_metric in result.metrics.items() for m, v in by_metric.items()]  # fmt: skip
    written.append(write_csv_atomic(out / "aggregates.csv", metric_rows,
                                    ["agent", "metric", "value", "ci95_low", "ci95_high"]))  # fmt: skip
    improvement = [{"x": x, "y": y, "p_x_better": _num(v.value), "ci95_low": _num(v.low),
                    "ci95_high": _num(v.high)} for (x, y), v in result.improvement.items()]  # fmt: skip
    written.append(write_csv_atomic(out / "improvement.csv", improvement,
                                    ["x", "y", "p_x_better", "ci95_low", "ci95_high"]))  # fmt: skip
    for name in FIGURES:
        if _figure_applies(result, name):
            figure = FIGURE_MAKERS[name](result)
            written.append(save_figure_atomic(figure, out / name, dpi=100))
    return written


# --- figures --------------------------------------------------------------------------


def paired_figure(result: ComparisonResult) -> Figure:
    """Each agent's paired difference in commands with its 95 % interval, one panel per task."""
    from matplotlib.figure import Figure

    source = result.source
    tasks = [t for t in result.tasks if result.paired.get(t)]
    agents = [
        a for a in source.agents if any(c.agent == a for t in tasks for c in result.paired[t])
    ]
    figure = Figure(
        figsize=(4.2 * len(tasks) + 2.5, max(3.0, 0.42 * len(agents) + 1.6)), layout="constrained"
    )
    axes = np.atleast_1d(figure.subplots(1, len(tasks), sharey=True))
    positions = {a: len(agents) - i for i, a in enumerate(agents)}
    for axis, task in zip(axes, tasks, strict=True):
        for c in result.paired[task]:
            colour = {"faster": "C2", "slower": "C3"}.get(c.verdict, "C7")
            y = positions[c.agent]
            if c.commands.has_interval:
                axis.plot([c.commands.low, c.commands.high], [y, y], color=colour, lw=3, alpha=0.7)
            axis.plot([c.commands.value], [y], marker="o", color=colour, ms=5)
        axis.axvline(0.0, color="black", lw=0.8)
        axis.set_xscale("symlog", linthresh=2.0)
        axis.margins(x=0.08)
        axis.set_title(task, fontsize=9)
        axis.set_xlabel(f"commands minus {source.label(source.reference)} (symlog)")
        axis.grid(alpha=0.3, axis="x")
    axes[0].set_yticks(list(positions.values()), [source.label(a) for a in positions])
    figure.suptitle("Paired differences, 95 % CI (green: faster, red: slower, grey: not "
                    "resolved)", fontsize=9)  # fmt: skip
    return figure


def task_short_name(task: str) -> str:
    """``"Obstacles"`` for ``AiboApproachBallObstacles-v0``; ``"default"`` for the v0 task."""
    short = task.replace("AiboApproachBall", "").removesuffix("-v0")
    return short or "default"


def matrix_figure(result: ComparisonResult) -> Figure:
    """A heat map of the mean normalised score, agents x tasks."""
    from matplotlib.figure import Figure

    source = result.source
    agents = [a for a in source.agents if any(a in result.cells.get(t, {}) for t in result.tasks)]
    values = np.array([[result.cells[t][a].score.value if a in result.cells.get(t, {}) else np.nan
                        for t in result.tasks] for a in agents])  # fmt: skip
    figure = Figure(
        figsize=(1.8 * len(result.tasks) + 3, max(3.0, 0.45 * len(agents) + 1.8)),
        layout="constrained",
    )
    axis = figure.subplots()
    image = axis.imshow(values, cmap="viridis", vmin=-0.1, vmax=1.1, aspect="auto")
    for i in range(len(agents)):
        for j in range(len(result.tasks)):
            if not math.isnan(values[i, j]):
                axis.text(j, i, f"{values[i, j]:.2f}", ha="center", va="center", fontsize=8,
                          color="white" if values[i, j] < 0.6 else "black")  # fmt: skip
    axis.set_xticks(range(len(result.tasks)), [task_short_name(t) for t in result.tasks],
                    rotation=20, fontsize=8)  # fmt: skip
    axis.set_yticks(range(len(agents)), [source.label(a) for a in agents], fontsize=8)
    figure.colorbar(image, ax=axis, label="mean normalised score")
    axis.set_title("Agents x tasks: mean normalised score (0 random, 1 privileged)", fontsize=9)
    return figure


def aggregates_figure(result: ComparisonResult) -> Figure:
    """Rliable's four metrics with their intervals, one panel each."""
    from matplotlib.figure import Figure

    source = result.source
    agents = [a for a in source.agents if a in result.metrics]
    figure = Figure(figsize=(13, max(3.0, 0.4 * len(agents) + 1.6)), layout="constrained")
    axes = figure.subplots(1, len(ag.METRICS), sharey=True)
    for axis, metric in zip(axes, ag.METRICS, strict=True):
        for i, agent in enumerate(agents):
            value = result.metrics[agent][metric]
            y = len(agents) - i
            axis.plot([value.low, value.high], [y, y], color=f"C{i % 10}", lw=5, alpha=0.6)
            axis.plot([value.value], [y], marker="|", color="black", ms=12)
        axis.set_title(ag.METRIC_LABELS[metric], fontsize=10)
        axis.grid(alpha=0.3, axis="x")
        axis.set_xlabel("normalised score")
    axes[0].set_yticks([len(agents) - i for i in range(len(agents))],
                       [source.label(a) for a in agents])  # fmt: skip
    figure.suptitle("Aggregate metrics over runs and tasks, 95 % stratified bootstrap CIs "
                    "(rliable)", fontsize=9)  # fmt: skip
    return figure


def profiles_figure(result: ComparisonResult) -> Figure:
    """Rliable's performance profiles with their 95 % bands."""
    from matplotlib.figure import Figure

    source = result.source
    figure = Figure(figsize=(8, 4.6), layout="constrained")
    axis = figure.subplots()
    for i, agent in enumerate(a for a in source.agents if a in result.profiles):
        profile = result.profiles[agent]
        colour, style = f"C{i % 10}", ("-", "--", "-.", ":")[i % 4]
        axis.plot(profile.taus, profile.fraction, color=colour, ls=style, lw=1.8,
                  label=source.label(agent))  # fmt: skip
        axis.fill_between(profile.taus, profile.low, profile.high, color=colour, alpha=0.15)
    axis.set_xlabel(r"normalised score $\tau$")
    axis.set_ylabel(r"fraction of episodes with score $> \tau$")
    axis.grid(alpha=0.3)
    axis.legend(fontsize=7, loc="lower left")
    axis.set_title("Performance profiles over runs, tasks and episodes (rliable), 95 % bands",
                   fontsize=9)  # fmt: skip
    return figure


def improvement_figure(result: ComparisonResult) -> Figure:
    """P(row > column) as a heat map."""
    from matplotlib.figure import Figure

    source = result.source
    names = [a for a in source.agents if a in result.metrics]
    values = np.array([[result.improvement[(x, y)].value if x != y else np.nan for y in names]
                       for x in names])  # fmt: skip
    figure = Figure(figsize=(0.6 * len(names) + 5, 0.5 * len(names) + 3), layout="constrained")
    axis = figure.subplots()
    image = axis.imshow(values, cmap="RdBu", vmin=0, vmax=1)
    for i in range(len(names)):
        for j in range(len(names)):
            if i != j:
                axis.text(j, i, f"{values[i, j]:.2f}", ha="center", va="center", fontsize=7,
                          color="white" if abs(values[i, j] - 0.5) > 0.3 else "black")  # fmt: skip
    labels = [source.label(a) for a in names]
    axis.set_xticks(range(len(names)), labels, rotation=60, ha="right", fontsize=7)
    axis.set_yticks(range(len(names)), labels, fontsize=7)
    figure.colorbar(image, ax=axis, label="P(row > column)")
    axis.set_title("Probability of improvement", fontsize=9)
    return figure


def efficiency_figure(result: ComparisonResult) -> Figure:
    """IQM normalised score against env steps, with 95 % bands (rliable)."""
    from matplotlib.figure import Figure

    source = result.source
    figure = Figure(figsize=(8, 4.6), layout="constrained")
    axis = figure.subplots()
    for i, agent in enumerate(a for a in source.agents if a in result.efficiency):
        curve = result.efficiency[agent]
        colour = f"C{i % 10}"
        axis.plot(curve.steps, curve.iqm, color=colour, lw=1.8, marker=("o", "s", "^", "D")[i % 4],
                  ms=4, label=f"{source.label(agent)} ({curve.runs} runs/task)")  # fmt: skip
        axis.fill_between(curve.steps, curve.low, curve.high, color=colour, alpha=0.15)
    axis.set_xlabel("env steps (commands)")
    axis.set_ylabel("IQM normalised score")
    axis.grid(alpha=0.3)
    axis.legend(fontsize=7, loc="lower right")
    axis.set_title("Sample efficiency: IQM over runs and tasks of the learning curves' "
                   "normalised score, 95 % bands (rliable)", fontsize=9)  # fmt: skip
    return figure


FIGURE_MAKERS = {
    "paired.png": paired_figure,
    "matrix.png": matrix_figure,
    "aggregates.png": aggregates_figure,
    "profiles.png": profiles_figure,
    "improvement.png": improvement_figure,
    "sample_efficiency.png": efficiency_figure,
}


# --- a published folder ----------------------------------------------------------------


def read_report_folder(folder: str | Path, task: str) -> tuple[TaskData, dict[str, str], set[str]]:
    """One task's data from a report folder's CSV files (no run folders needed).

    Args:
        folder: A folder with ``episodes.csv`` (and ``learning_curves.csv``, ``summary.csv``).
        task: The task's env id.

    Returns:
        The task's data, the agents' labels and the agents with a learning curve.

    Raises:
        FileNotFoundError: If the folder has no ``episodes.csv``.
    """
    base = Path(folder)
    if not (base / "episodes.csv").is_file():
        raise FileNotFoundError(f"{base / 'episodes.csv'} not found: pass a comparison's folder")
    episodes = read_csv_rows(base / "episodes.csv")
    labels = {}
    if (base / "summary.csv").is_file():
        labels = {row["agent"]: row["label"] for row in read_csv_rows(base / "summary.csv")}
    curves: dict[str, dict[str, Curve]] = {}
    if (base / "learning_curves.csv").is_file():
        for row in read_csv_rows(base / "learning_curves.csv"):
            point = {k: float(row[k]) if row.get(k) not in ("", None, "nan") else math.nan
                     for k in ("env_steps", "success_rate", "mean_commands_to_ball")}  # fmt: skip
            curves.setdefault(row["agent"], {}).setdefault(row["seed"], []).append(point)
    data = TaskData(task, episodes, {a: list(runs.values()) for a, runs in curves.items()})
    return data, labels, set(curves)
