"""Train on the twin, use on MuJoCo: MuJoCo env steps to 95 % held-out success.

Runs the comparison preset ``twin`` (``baselines/presets.yml``: PPO on MuJoCo only and
``ppo_twin``, PPO pre-trained on the kinematic twin, then trained on MuJoCo; 5 seeds,
held-out evaluations every 1024 MuJoCo steps), or ``twin_fuzzy`` (the speed GA, and
``fuzzy_ga_twin`` after 50k twin steps), on the experiment harness (finished jobs
are reused), then prints, per agent and seed, the MuJoCo env steps of the first
learning-curve point at >= 95 % success (step 0 is the model before any MuJoCo step),
the pre-training env steps beside them (never added), and the final evaluation; and the
ratio of the medians (issue 12's target: at least 5x fewer MuJoCo steps for the same
final success and commands).

Usage (the figures of docs/twin.md)::

    python benchmarks/twin_finetune.py --output-dir docs/results/twin --workers 2
    python benchmarks/twin_finetune.py --preset twin_fuzzy --output-dir docs/results/twin_fuzzy
    python benchmarks/twin_finetune.py --output-dir /tmp/twin --preset micro --agents ppo ppo_twin
"""

from __future__ import annotations

import csv
import os
import shlex
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from baselines.compare import PRESETS, run_comparison
from baselines.harness.cli import parse
from baselines.harness.stats import steps_to_threshold

THRESHOLD = 0.95
"""Held-out success rate the study counts MuJoCo steps to."""
TARGET_RATIO = 5.0
"""Issue 12's target: the pre-trained agent needs at least this many times fewer steps."""


@dataclass(frozen=True)
class Options:
    """Options of ``python benchmarks/twin_finetune.py``."""

    output_dir: str = "results/twin"
    """The comparison's results folder (finished jobs in it are reused)."""
    preset: str = "twin"
    """Comparison preset to run (``twin``; ``micro`` for a smoke test)."""
    agents: tuple[str, ...] = ()
    """Agents of the preset to run, the MuJoCo-only one first, then the pre-trained one (default: the preset's)."""
    workers: int = 2
    """Worker processes."""


@dataclass(frozen=True)
class SeedFigures:
    """One run: MuJoCo steps to the threshold, pre-training steps, final evaluation."""

    agent: str
    seed: int
    steps_to_threshold: int | None
    pretrain_env_steps: int
    final_success: float
    final_commands: float


def read_figures(results: Path) -> list[SeedFigures]:
    """The per-run figures of a comparison report folder (``runs.csv``, ``learning_curves.csv``)."""
    with (results / "learning_curves.csv").open() as stream:
        curves = list(csv.DictReader(stream))
    with (results / "runs.csv").open() as stream:
        runs = [row for row in csv.DictReader(stream) if row["status"] == "ok"]
    figures = []
    for run in runs:
        points = [r for r in curves if (r["agent"], r["seed"]) == (run["agent"], run["seed"])]
        steps = [int(r["env_steps"]) for r in points]
        rates = [float(r["success_rate"]) for r in points]
        figures.append(
            SeedFigures(
                agent=run["agent"],
                seed=int(run["seed"]),
                steps_to_threshold=steps_to_threshold(steps, rates, THRESHOLD),
                pretrain_env_steps=int(run.get("pretrain_env_steps") or 0),
                final_success=float(run["success_rate"]),
                # An empty cell: no successful episode (the report writes no "nan").
                final_commands=float(run["mean_commands_to_ball"] or "nan"),
            )
        )
    return figures


def median_steps(figures: list[SeedFigures]) -> float:
    """Median MuJoCo steps to the threshold over runs (a run that never got there: inf)."""
    values = [f.steps_to_threshold if f.steps_to_threshold is not None else np.inf for f in figures]
    return float(np.median(values))


def _mean_commands(rows: list[SeedFigures]) -> str:
    values = [f.final_commands for f in rows if np.isfinite(f.final_commands)]
    return f"{np.mean(values):.2f}" if values else "n/a (no success)"


def table(figures: list[SeedFigures], agents: tuple[str, ...]) -> str:
    """The Markdown table of docs/twin.md, one row per agent, and the ratio line."""
    percent = f"{100 * THRESHOLD:.0f} %"
    lines = [
        f"| agent | MuJoCo steps to {percent}, per seed | median | pre-training env steps "
        "| final success | final commands |",
        "|---|---|---|---|---|---|",
    ]
    medians = {}
    for agent in agents:
        rows = sorted((f for f in figures if f.agent == agent), key=lambda f: f.seed)
        if not rows:
            continue
        medians[agent] = median_steps(rows)
        per_seed = " / ".join(
            "never" if f.steps_to_threshold is None else str(f.steps_to_threshold) for f in rows
        )
        lines.append(
            f"| {agent} | {per_seed} | {medians[agent]:.0f} "
            f"| {np.mean([f.pretrain_env_steps for f in rows]):.0f} "
            f"| {100 * np.mean([f.final_success for f in rows]):.1f} % "
            f"| {_mean_commands(rows)} |"
        )
    if len(medians) == 2:
        reference, pretrained = (medians[a] for a in agents)
        if not np.isfinite(pretrained):
            ratio, met = f"n/a ({agents[1]}'s median run never got there)", False
        elif pretrained == 0 or not np.isfinite(reference):
            ratio = "unbounded: the pre-trained model is at the threshold before any MuJoCo step"
            if pretrained > 0:
                ratio = f"unbounded: {agents[0]}'s median run never got there"
            met = reference > 0
        else:
            ratio = f"{reference / pretrained:.1f}x"
            met = reference / pretrained >= TARGET_RATIO
        lines.append(
            f"\nMuJoCo steps to {percent}, median {agents[0]} / median {agents[1]}: {ratio} "
            f"(target >= {TARGET_RATIO:.0f}x: {'met' if met else 'not met'})"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run (or reuse) the comparison and print the table."""
    options = parse(Options, argv, "python benchmarks/twin_finetune.py", __doc__.splitlines()[0])
    command = "python benchmarks/twin_finetune.py " + shlex.join(argv or sys.argv[1:])
    preset = PRESETS[options.preset]
    agents = options.agents or preset.agents
    run_comparison(preset, options.output_dir, workers=options.workers, agents=list(agents),
                   command=command.strip())  # fmt: skip
    print(table(read_figures(Path(options.output_dir)), tuple(agents)))
    return 0


if __name__ == "__main__":
    os.environ.setdefault("MPLBACKEND", "Agg")
    sys.exit(main())
