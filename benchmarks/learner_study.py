"""Reproduce the AHC learner table of docs/learner.md.

Trains every variant on every training seed (50,000 env-step budget), evaluates the
best controller on the shared held-out protocol (100 episodes, envs.evaluation), and
also evaluates the handcrafted controller and random initial actors. Results go to
``runs/learner_study/<variant>__<seed>/`` plus one ``evaluation.json`` per run;
``--table`` prints the Markdown table from whatever has finished.

Usage (two processes at a time on a 2-core machine)::

    python benchmarks/learner_study.py --variants paper textbook --seeds 0 1 2
    python benchmarks/learner_study.py --variants return return_hc --seeds 0 1 2
    python benchmarks/learner_study.py --baselines --seeds 0 1 2
    python benchmarks/learner_study.py --table --figures
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import time
from pathlib import Path

import numpy as np

from envs.evaluation import evaluate_policy
from fuzzy_agent import handcrafted_actor
from fuzzy_agent.learner import LearnerConfig, as_policy, initial_population, train

ROOT = Path("runs/learner_study")
BUDGET = 50_000
VARIANTS: dict[str, dict[str, object]] = {
    "paper": {"fitness": "td", "td_form": "paper", "init": "random"},
    "textbook": {"fitness": "td", "td_form": "textbook", "init": "random"},
    "return": {"fitness": "return", "td_form": "paper", "init": "random"},
    "return_hc": {"fitness": "return", "td_form": "paper", "init": "handcrafted"},
}
LABELS = {
    "random": "random initial actors (generation 0, mean of 4 per seed)",
    "handcrafted": "handcrafted controller",
    "paper": "learned: td fitness (paper, 1 / mean abs TD error), paper TD form, random init",
    "textbook": "learned: td fitness, textbook TD(lambda), random init",
    "return": "learned: return fitness, random init",
    "return_hc": "learned: return fitness, handcrafted init",
}
RANDOM_ACTORS_PER_SEED = 4


def evaluate(actor_policy: object) -> dict[str, float]:
    return evaluate_policy(actor_policy, n_episodes=100).summary()  # type: ignore[arg-type]


def run_variant(name: str, seed: int) -> None:
    run_dir = ROOT / f"{name}__{seed}"
    out = run_dir / "evaluation.json"
    if out.exists() or run_dir.exists():  # done, or in progress in another process
        return
    config = LearnerConfig(
        generations=200, seed=seed, budget_steps=BUDGET, eval_every=10, **VARIANTS[name]
    )  # type: ignore[arg-type]
    result = train(config, run_dir)
    summary = evaluate(as_policy(result.best_actor))
    summary.update(
        env_steps=result.env_steps, wall_time=result.wall_time, generations=result.generations
    )
    out.write_text(json.dumps(summary, indent=2))
    print(name, seed, summary, flush=True)


def run_baselines(seeds: list[int]) -> None:
    out = ROOT / "handcrafted" / "evaluation.json"
    if not out.exists():
        out.parent.mkdir(parents=True, exist_ok=True)
        started = time.perf_counter()
        summary = evaluate(as_policy(handcrafted_actor()))
        summary.update(env_steps=0, wall_time=time.perf_counter() - started)
        out.write_text(json.dumps(summary, indent=2))
    template = handcrafted_actor()
    for seed in seeds:
        out = ROOT / f"random__{seed}" / "evaluation.json"
        if out.exists():
            continue
        out.parent.mkdir(parents=True, exist_ok=True)
        population = initial_population(LearnerConfig(seed=seed, init="random"), template)
        rows = [
            evaluate(as_policy(template.with_parameters(g)))
            for g in population[:RANDOM_ACTORS_PER_SEED]
        ]
        summary = {k: float(np.nanmean([r[k] for r in rows])) for k in rows[0]}
        summary["best_success_rate"] = max(r["success_rate"] for r in rows)
        summary.update(env_steps=0, wall_time=0.0)
        out.write_text(json.dumps(summary, indent=2))
        print("random", seed, summary, flush=True)


def table() -> str:
    lines = [
        "| agent | seeds | success rate | commands to ball | env steps | wall time (s) |",
        "|---|---|---|---|---|---|",
    ]
    for name in ("random", "handcrafted", *VARIANTS):
        files = (
            sorted(ROOT.glob(f"{name}__*/evaluation.json"))
            if name != "handcrafted"
            else [ROOT / "handcrafted" / "evaluation.json"]
        )
        rows = [json.loads(f.read_text()) for f in files if f.exists()]
        if not rows:
            continue

        def stat(key: str, fmt: str, rows: list[dict[str, float]] = rows) -> str:
            values = np.array([r[key] for r in rows], dtype=float)
            if len(values) == 1:
                return format(values[0], fmt)
            return f"{format(np.nanmean(values), fmt)} ± {format(np.nanstd(values), fmt)}"

        per_seed = ", ".join(
            f"{r['success_rate']:.0%}/{r['mean_commands_to_ball']:.1f}"
            if not math.isnan(r["mean_commands_to_ball"])
            else f"{r['success_rate']:.0%}/-"
            for r in rows
        )
        lines.append(
            f"| {LABELS[name]} | {len(rows)} ({per_seed}) | {stat('success_rate', '.2f')} | "
            f"{stat('mean_commands_to_ball', '.1f')} | {stat('env_steps', '.0f')} | "
            f"{stat('wall_time', '.0f')} |"
        )
    return "\n".join(lines)


def figures(out_dir: Path = Path("docs/figures")) -> None:
    """Learning curves of every variant (held-out points of the best-so-far controller)."""
    import csv

    from matplotlib.figure import Figure

    figure = Figure(figsize=(11, 3.8), layout="constrained")
    success_axis, commands_axis = figure.subplots(1, 2)
    for k, name in enumerate(VARIANTS):
        for log in sorted(ROOT.glob(f"{name}__*/log.csv")):
            rows = [r for r in csv.DictReader(log.open()) if r["eval_success_rate"]]
            steps = [int(r["env_steps"]) for r in rows]
            label = name if log.parent.name.endswith("__0") else None
            success_axis.plot(
                steps, [float(r["eval_success_rate"]) for r in rows], f"C{k}.-", label=label
            )
            commands = [float(r["eval_mean_commands_to_ball"] or "nan") for r in rows]
            commands_axis.plot(steps, commands, f"C{k}.-", label=label)
    hand = json.loads((ROOT / "handcrafted" / "evaluation.json").read_text())
    commands_axis.axhline(hand["mean_commands_to_ball"], color="k", ls="--", label="handcrafted")
    commands_axis.axhline(0.9 * hand["mean_commands_to_ball"], color="k", ls=":", label="target")
    success_axis.set_ylabel("held-out success (20 episodes)")
    commands_axis.set_ylabel("held-out commands to ball")
    for axis in (success_axis, commands_axis):
        axis.set_xlabel("training env steps")
        axis.legend(fontsize="small")
    figure.suptitle("AHC learner: best-so-far controller every 10 generations, 3 seeds each")
    out_dir.mkdir(parents=True, exist_ok=True)
    figure.savefig(out_dir / "learner_curves.png", dpi=110)
    for name in VARIANTS:
        source = ROOT / f"{name}__0" / "membership_comparison.png"
        if source.exists():
            shutil.copyfile(source, out_dir / f"learner_membership_{name}.png")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", nargs="*", default=[], choices=sorted(VARIANTS))
    parser.add_argument("--seeds", nargs="*", type=int, default=[0, 1, 2])
    parser.add_argument("--baselines", action="store_true")
    parser.add_argument("--table", action="store_true")
    parser.add_argument("--figures", action="store_true", help="write docs/figures/learner_*")
    args = parser.parse_args()
    if args.baselines:
        run_baselines(args.seeds)
    for seed in args.seeds:
        for name in args.variants:
            run_variant(name, seed)
    if args.table:
        print(table())
    if args.figures:
        figures()


if __name__ == "__main__":
    main()
