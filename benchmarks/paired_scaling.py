"""How the paired interval narrows with episodes and seeds: measured on subsets, projected.

    python benchmarks/paired_scaling.py docs/results/full --agents ppo a2c fuzzy_ga_speed dqn

For each agent, its paired interval against the reference (``baselines.harness.paired``)
is computed on subsets of its runs (2, 3, all) and of the held-out episodes (25, 50,
all), averaged over a few random subsets; the half-width's square is fitted by least
squares as ``a/R + b/E + c/(R E)`` (R runs, E episodes: the run, episode and interaction
variances of a two-way design) and projected to more runs and episodes. Prints a
Markdown table of the measured and projected half-widths.
"""

from __future__ import annotations

import argparse
import csv
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from baselines.harness.paired import EpisodeMatrix, compare_paired, episode_matrices

PROJECTED = ((5, 200), (5, 300), (5, 500), (10, 200), (10, 300))


def half_width(agent: EpisodeMatrix, reference: EpisodeMatrix, runs: int, episodes: int,
               repeats: int, resamples: int) -> float:  # fmt: skip
    """The mean half-width of the paired interval over ``repeats`` random subsets."""
    rng = np.random.default_rng(0)
    total_runs, total_episodes = agent.commands.shape
    widths = []
    for _ in range(repeats if (runs, episodes) != (total_runs, total_episodes) else 1):
        rows = sorted(rng.choice(total_runs, runs, replace=False))
        columns = sorted(rng.choice(total_episodes, episodes, replace=False))
        sub = EpisodeMatrix(agent.agent, tuple(agent.run_seeds[r] for r in rows),
                            tuple(agent.episode_seeds[c] for c in columns),
                            agent.commands[np.ix_(rows, columns)],
                            agent.success[np.ix_(rows, columns)])  # fmt: skip
        paired = compare_paired(sub, reference, n_resamples=resamples).commands
        widths.append((paired.high - paired.low) / 2)
    return float(np.mean(widths))


def main(argv: Sequence[str] | None = None) -> int:
    """Print the table; 2 for a folder without ``episodes.csv``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path, help="a comparison's report folder")
    parser.add_argument("--agents", nargs="+", default=["ppo"], help="agents to measure")
    parser.add_argument("--reference", default="handcrafted", help="the paired reference")
    parser.add_argument("--repeats", type=int, default=4, help="random subsets per size")
    parser.add_argument("--resamples", type=int, default=2000, help="bootstrap resamples")
    args = parser.parse_args(argv)
    path = args.folder / "episodes.csv"
    if not path.is_file():
        print(f"error: {path} not found", file=sys.stderr)
        return 2
    with path.open(newline="") as stream:
        matrices = episode_matrices(list(csv.DictReader(stream)))
    reference = matrices[args.reference]
    header = " | ".join(f"{r} x {e}" for r, e in PROJECTED)
    print(f"| agent | measured R x E: half-width | {header} |")
    print("|---|---|" + "---|" * len(PROJECTED))
    for name in args.agents:
        agent = matrices[name]
        runs, episodes = agent.commands.shape
        sizes = [(r, e) for r in sorted({2, 3, runs}) if r <= runs
                 for e in sorted({25, 50, episodes}) if e <= episodes]  # fmt: skip
        measured = {size: half_width(agent, reference, *size, args.repeats, args.resamples)
                    for size in sizes}  # fmt: skip
        design = np.array([[1 / r, 1 / e, 1 / (r * e)] for r, e in measured])
        coefficients, *_ = np.linalg.lstsq(design, np.array(list(measured.values())) ** 2,
                                           rcond=None)  # fmt: skip
        coefficients = np.maximum(coefficients, 0.0)
        projected = [
            float(np.sqrt(coefficients @ [1 / r, 1 / e, 1 / (r * e)])) for r, e in PROJECTED
        ]
        print(f"| {name} | {runs} x {episodes}: {measured[(runs, episodes)]:.2f} | "
              + " | ".join(f"{value:.2f}" for value in projected) + " |")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
