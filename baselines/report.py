"""Tables, plots and the text summary of a comparison (:mod:`baselines.compare`).

Statistics over seeds: each job's final evaluation gives one success rate, one mean
commands-to-ball (over its successful episodes) and one mean return; an agent's figure is
the mean over its seeds with a 95 % confidence interval ``mean +- t(0.975, n-1) s/sqrt(n)``
(Student's t, ``s`` the sample standard deviation over seeds; none for one seed). The
spread of commands-to-ball is the standard deviation over all successful episodes of all
seeds. "Env steps to 90 %" is, per learner run, the first learning-curve point (periodic
held-out evaluation) with a success rate of at least 90 %.
"""

from __future__ import annotations

import csv
import io
import math
import os
import platform
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from baselines.train import write_csv_atomic, write_text_atomic

if TYPE_CHECKING:
    from baselines.compare import Job, Preset

# Two-sided 95 % Student t quantiles t(0.975, df), df = 1..30.
_T_975 = (
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
    2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
    2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042,
)  # fmt: skip
SUCCESS_THRESHOLD = 0.9
RUN_FIELDS = (
    "agent", "label", "seed", "status", "success_rate", "mean_commands_to_ball",
    "std_commands_to_ball", "mean_return", "falls", "env_steps", "steps_to_90",
    "wall_time_s", "error",
)  # fmt: skip
SUMMARY_FIELDS = (
    "agent", "label", "runs", "failed", "success_rate", "success_rate_ci95",
    "mean_commands_to_ball", "mean_commands_to_ball_ci95", "sd_commands_to_ball",
    "mean_return", "mean_return_ci95", "env_steps", "steps_to_90_median",
    "runs_reaching_90", "wall_time_s",
)  # fmt: skip
CURVE_FIELDS = ("agent", "seed", "env_steps", "success_rate", "mean_return",
                "mean_commands_to_ball")  # fmt: skip


def t_quantile_975(df: int) -> float:
    """Student's t 97.5 % quantile for ``df`` degrees of freedom (1.96 beyond 30)."""
    if df < 1:
        raise ValueError(f"df must be >= 1, got {df}")
    return _T_975[df - 1] if df <= len(_T_975) else 1.96


def mean_ci95(values: Sequence[float]) -> tuple[float, float]:
    """Mean and 95 % confidence half-width over ``values`` (NaNs dropped).

    Returns:
        ``(mean, half_width)``; the half-width is NaN for fewer than two values, the mean
        NaN for none.
    """
    data = np.array([v for v in values if not math.isnan(v)], dtype=float)
    if data.size == 0:
        return math.nan, math.nan
    if data.size == 1:
        return float(data[0]), math.nan
    half = t_quantile_975(data.size - 1) * float(data.std(ddof=1)) / math.sqrt(data.size)
    return float(data.mean()), half


def steps_to_threshold(curve: Sequence[dict[str, float]], threshold: float) -> int | None:
    """Env steps of the first curve point with ``success_rate >= threshold`` (None if none)."""
    for row in curve:
        if row["success_rate"] >= threshold:
            return int(row["env_steps"])
    return None


def read_csv(path: Path) -> list[dict[str, str]]:
    """Rows of a CSV file."""
    with path.open() as stream:
        return list(csv.DictReader(stream))


@dataclass
class _AgentRows:
    label: str
    is_learner: bool
    runs: list[dict[str, Any]]
    failed: int
    curves: dict[int, list[dict[str, float]]]
    commands: list[float]


def _fmt(value: float, digits: int = 1, percent: bool = False) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "n/a"
    return f"{100 * value:.{digits}f} %" if percent else f"{value:.{digits}f}"


def _pm(mean: float, half: float, digits: int = 1, percent: bool = False) -> str:
    text = _fmt(mean, digits, percent)
    if text != "n/a" and not math.isnan(half):
        text += " ± " + _fmt(half, digits, percent)
    return text


def write_report(
    output_dir: Path,
    preset: Preset,
    jobs: Sequence[Job],
    results: Sequence[dict[str, Any]],
    command: str | None = None,
    elapsed_s: float = math.nan,
    workers: int = 1,
) -> dict[str, Any]:
    """Write the comparison's tables, plots and summary into ``output_dir``.

    Args:
        output_dir: The results folder (jobs' folders are under ``runs/``).
        preset: The comparison's preset.
        jobs: Its jobs, in table order.
        results: Their result records (see :func:`baselines.compare.run_job`).
        command: The command line, for the record.
        elapsed_s: Wall time of this invocation (excluding reused jobs).
        workers: Worker processes used.

    Returns:
        The per-agent summary rows, by agent name.
    """
    agents: dict[str, _AgentRows] = {}
    run_rows: list[dict[str, Any]] = []
    curve_rows: list[dict[str, Any]] = []
    episode_rows: list[dict[str, Any]] = []
    for job, result in zip(jobs, results, strict=True):
        entry = agents.setdefault(
            job.agent.name, _AgentRows(job.agent.label, job.agent.is_learner, [], 0, {}, [])
        )
        row: dict[str, Any] = {
            "agent": job.agent.name,
            "label": job.agent.label,
            "seed": job.seed,
            "status": result["status"],
            "wall_time_s": result.get("wall_time_s"),
            "error": result.get("error", ""),
        }
        if result["status"] != "ok":
            entry.failed += 1
            run_rows.append(row)
            continue
        summary = result["evaluation"]
        steps_90 = None
        if result.get("learning_curve"):
            curve = [
                {k: float(v) for k, v in r.items()}
                for r in read_csv(job.job_dir / result["learning_curve"])
            ]
            entry.curves[job.seed] = curve
            steps_90 = steps_to_threshold(curve, SUCCESS_THRESHOLD)
            curve_rows += [
                {
                    "agent": job.agent.name,
                    "seed": job.seed,
                    **{k: r[k] for k in CURVE_FIELDS[2:]},
                    "env_steps": int(r["env_steps"]),
                }
                for r in curve
            ]
        episodes = read_csv(job.job_dir / "episodes.csv")
        episode_rows += [{"agent": job.agent.name, **e} for e in episodes]
        entry.commands += [float(e["commands_to_ball"]) for e in episodes if e["success"] == "True"]
        row.update(
            success_rate=summary["success_rate"],
            mean_commands_to_ball=summary["mean_commands_to_ball"],
            std_commands_to_ball=summary["std_commands_to_ball"],
            mean_return=summary["mean_return"],
            falls=int(summary["falls"]),
            env_steps=result["env_steps"],
            steps_to_90=steps_90 if steps_90 is not None else "",
        )
        entry.runs.append(row)
        run_rows.append(row)

    summaries: dict[str, dict[str, Any]] = {}
    for name, entry in agents.items():
        success = mean_ci95([r["success_rate"] for r in entry.runs])
        commands = mean_ci95([r["mean_commands_to_ball"] for r in entry.runs])
        returns = mean_ci95([r["mean_return"] for r in entry.runs])
        reached = [r["steps_to_90"] for r in entry.runs if r["steps_to_90"] != ""]
        summaries[name] = {
            "agent": name,
            "label": entry.label,
            "runs": len(entry.runs),
            "failed": entry.failed,
            "success_rate": success[0],
            "success_rate_ci95": success[1],
            "mean_commands_to_ball": commands[0],
            "mean_commands_to_ball_ci95": commands[1],
            "sd_commands_to_ball": float(np.std(entry.commands)) if entry.commands else math.nan,
            "mean_return": returns[0],
            "mean_return_ci95": returns[1],
            "env_steps": float(np.mean([r["env_steps"] for r in entry.runs]))
            if entry.runs
            else math.nan,
            "steps_to_90_median": float(np.median(reached)) if reached else math.nan,
            "runs_reaching_90": f"{len(reached)}/{len(entry.runs)}" if entry.is_learner else "",
            "wall_time_s": float(np.mean([r["wall_time_s"] for r in entry.runs]))
            if entry.runs
            else math.nan,
        }

    write_csv_atomic(output_dir / "runs.csv", run_rows, RUN_FIELDS)
    write_csv_atomic(output_dir / "summary.csv", list(summaries.values()), SUMMARY_FIELDS)
    write_csv_atomic(output_dir / "learning_curves.csv", curve_rows, CURVE_FIELDS)
    write_csv_atomic(
        output_dir / "episodes.csv",
        episode_rows,
        ("agent", "seed", "success", "commands_to_ball", "length", "episode_return", "fell"),
    )
    _plot_learning_curves(output_dir / "learning_curves.png", agents, summaries, preset)
    _plot_commands(output_dir / "commands_to_ball.png", agents)
    text = _summary_text(preset, agents, summaries, run_rows)
    write_text_atomic(output_dir / "summary.txt", text)
    write_text_atomic(
        output_dir / "summary.md",
        _summary_markdown(preset, summaries, run_rows, text, command, elapsed_s, workers),
    )
    return summaries


def _aggregate_curves(
    curves: dict[int, list[dict[str, float]]], key: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Mean, min and max over seeds at the env steps all seeds share."""
    steps = sorted(set.intersection(*(set(r["env_steps"] for r in c) for c in curves.values())))
    table = np.array(
        [[next(r[key] for r in c if r["env_steps"] == s) for s in steps] for c in curves.values()]
    )
    return np.array(steps), table.mean(axis=0), table.min(axis=0), table.max(axis=0)


def _plot_learning_curves(
    path: Path, agents: dict[str, _AgentRows], summaries: dict[str, Any], preset: Preset
) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for index, (name, entry) in enumerate(agents.items()):
        colour = colours[index % len(colours)]
        for axis, key in zip(axes, ("success_rate", "mean_return"), strict=True):
            if entry.is_learner and entry.curves:
                steps, mean, low, high = _aggregate_curves(entry.curves, key)
                scale = 100.0 if key == "success_rate" else 1.0
                axis.plot(
                    steps,
                    scale * mean,
                    color=colour,
                    label=f"{entry.label} (n={len(entry.curves)})",
                )
                axis.fill_between(steps, scale * low, scale * high, color=colour, alpha=0.2)
            elif not entry.is_learner and entry.runs:
                value = summaries[name][key] * (100.0 if key == "success_rate" else 1.0)
                axis.axhline(value, color=colour, linestyle="--", label=f"{entry.label} (fixed)")
    axes[0].set_ylabel("held-out success rate (%)")
    axes[0].axhline(100 * SUCCESS_THRESHOLD, color="grey", linewidth=0.5, linestyle=":")
    axes[1].set_ylabel("held-out mean return")
    for axis in axes:
        axis.set_xlabel("env steps (commands)")
        axis.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="lower right")
    figure.suptitle(
        f"AiboApproachBall-v0, preset {preset.name}: mean over seeds, band = min..max; "
        f"{preset.eval_episodes} episodes per point",
        fontsize=10,
    )
    figure.tight_layout()
    _save_figure(figure, path)
    plt.close(figure)


def _plot_commands(path: Path, agents: dict[str, _AgentRows]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axis = plt.subplots(figsize=(7, 4))
    names = list(agents)
    data = [agents[n].commands if agents[n].commands else [math.nan] for n in names]
    axis.boxplot(data, showmeans=True)
    axis.set_xticks(range(1, len(names) + 1), [agents[n].label for n in names])
    for position, name in enumerate(names, start=1):
        axis.annotate(
            f"n={len(agents[name].commands)}",
            (position, 0),
            xycoords=("data", "axes fraction"),
            ha="center",
            va="bottom",
            fontsize=8,
        )
    axis.set_ylabel("commands to the ball (successful episodes)")
    axis.set_title("Commands to the ball, all seeds' final evaluations", fontsize=10)
    axis.grid(alpha=0.3, axis="y")
    figure.tight_layout()
    _save_figure(figure, path)
    plt.close(figure)


def _save_figure(figure: Any, path: Path) -> None:
    temporary = path.with_name(f".{path.stem}.{os.getpid()}.tmp.png")
    figure.savefig(temporary, dpi=110)
    os.replace(temporary, path)


def _summary_text(
    preset: Preset,
    agents: dict[str, _AgentRows],
    summaries: dict[str, Any],
    run_rows: list[dict[str, Any]],
) -> str:
    lines = [f"Preset {preset.name}: {preset.description}."]
    for name, s in summaries.items():
        if not agents[name].runs:
            lines.append(f"- {s['label']}: no finished run ({s['failed']} failed).")
            continue
        text = (
            f"- {s['label']}: success {_pm(s['success_rate'], s['success_rate_ci95'], 1, True)}"
            f" over {s['runs']} run(s), "
            f"{_pm(s['mean_commands_to_ball'], s['mean_commands_to_ball_ci95'])} commands to the"
            f" ball, return {_pm(s['mean_return'], s['mean_return_ci95'], 2)}"
        )
        if agents[name].is_learner:
            text += (
                f"; {s['env_steps']:.0f} env steps; reached {100 * SUCCESS_THRESHOLD:.0f} %"
                f" held-out success in {s['runs_reaching_90']} runs"
            )
            if not math.isnan(s["steps_to_90_median"]):
                text += f" (median {s['steps_to_90_median']:.0f} env steps)"
        if s["failed"]:
            text += f"; {s['failed']} run(s) FAILED"
        lines.append(text + ".")
    failed = [r for r in run_rows if r["status"] != "ok"]
    for row in failed:
        lines.append(f"FAILED: {row['agent']} seed {row['seed']}: {row['error']}")
    return "\n".join(lines) + "\n"


def _summary_markdown(
    preset: Preset,
    summaries: dict[str, Any],
    run_rows: list[dict[str, Any]],
    text: str,
    command: str | None,
    elapsed_s: float,
    workers: int,
) -> str:
    out = io.StringIO()
    out.write(f"# Agent comparison on AiboApproachBall-v0 (preset `{preset.name}`)\n\n")
    if command:
        out.write(f"Command: `{command}`\n\n")
    out.write(
        f"Written {time.strftime('%Y-%m-%d %H:%M %Z')} on {platform.node() or 'unknown'} "
        f"({os.cpu_count()} CPUs, {platform.platform()}), {workers} worker(s); "
        f"this invocation took {_fmt(elapsed_s / 60.0)} min.\n\n"
    )
    out.write(
        f"Seeds {list(preset.seeds)}; budgets {preset.budgets or 'agent defaults'} env steps; "
        f"learning-curve evaluation every {preset.eval_freq} env steps on "
        f"{preset.eval_episodes} held-out episodes; final evaluation on "
        f"{preset.final_eval_episodes} held-out episodes (seeds from EVAL_SEED_BASE).\n\n"
    )
    out.write(
        "| Agent | Runs | Success rate | Commands to ball | SD commands | Mean return |"
        " Env steps | Steps to 90 % (median) | Runs reaching 90 % | Wall time / run |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n"
    )
    for s in summaries.values():
        runs = f"{s['runs']}" + (f" (+{s['failed']} failed)" if s["failed"] else "")
        out.write(
            f"| {s['label']} | {runs} "
            f"| {_pm(s['success_rate'], s['success_rate_ci95'], 1, True)} "
            f"| {_pm(s['mean_commands_to_ball'], s['mean_commands_to_ball_ci95'])} "
            f"| {_fmt(s['sd_commands_to_ball'])} "
            f"| {_pm(s['mean_return'], s['mean_return_ci95'], 2)} "
            f"| {_fmt(s['env_steps'], 0)} | {_fmt(s['steps_to_90_median'], 0)} "
            f"| {s['runs_reaching_90']} | {_fmt(s['wall_time_s'], 0)} s |\n"
        )
    out.write(
        "\n± is a 95 % confidence interval over seeds (Student t); success rate, commands"
        " and return are per-seed means of the final evaluation; SD commands is over all"
        " successful episodes of all seeds; steps to 90 % is the first learning-curve"
        " evaluation with at least 90 % success.\n\n"
    )
    out.write("![learning curves](learning_curves.png)\n\n![commands](commands_to_ball.png)\n\n")
    out.write(
        "## Per run\n\n| Agent | Seed | Status | Success | Commands | Return |"
        " Env steps | Steps to 90 % | Wall time |\n|---|---|---|---|---|---|---|---|---|\n"
    )
    for row in run_rows:
        if row["status"] != "ok":
            out.write(f"| {row['label']} | {row['seed']} | FAILED: {row['error']} | | | | | | |\n")
            continue
        out.write(
            f"| {row['label']} | {row['seed']} | ok | {_fmt(row['success_rate'], 0, True)} "
            f"| {_fmt(row['mean_commands_to_ball'])} | {_fmt(row['mean_return'], 2)} "
            f"| {row['env_steps']} | {row['steps_to_90'] or '-'} | {row['wall_time_s']:.0f} s |\n"
        )
    out.write("\n## Summary\n\n" + text)
    return out.getvalue()
