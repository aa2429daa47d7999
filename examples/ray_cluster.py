"""A comparison and a hyperparameter sweep on Ray: a local instance or a running cluster.

Runs some agents of the ``micro`` preset as Ray tasks (same folders, cache and report as
``python -m baselines.compare``), then a two-configuration sweep of PPO's learning rate
as Ray Tune trials with ASHA, and prints both results. docs/ray.md has the cluster recipe.

    python examples/ray_cluster.py                        # a local Ray instance (2 CPUs)
    python examples/ray_cluster.py --ray-address auto     # the cluster of `ray start --head`
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from baselines.compare import PRESETS, run_comparison
from baselines.harness.ray_backend import RayBackend
from baselines.harness.tune import AshaSettings
from baselines.sweep import SweepSpec, run_sweep


def main(argv: list[str] | None = None) -> None:
    """Run the comparison and the sweep on Ray; print where the results are."""
    parser = argparse.ArgumentParser(description=(__doc__ or "").split("\n")[0])
    parser.add_argument("--ray-address", default=None, help="cluster to join (default: local)")
    parser.add_argument("--cpus", type=int, default=2, help="CPUs of a local Ray instance")
    parser.add_argument("--output-dir", type=Path, default=Path("results/ray_example"))
    parser.add_argument("--agents", nargs="+", default=["random", "handcrafted", "ppo"])
    parser.add_argument("--budget", type=int, default=512, help="env steps per sweep run")
    args = parser.parse_args(argv)

    backend = RayBackend(address=args.ray_address, num_cpus=None if args.ray_address else args.cpus)
    comparison = run_comparison(
        PRESETS["micro"], args.output_dir / "compare", agents=args.agents, backend=backend,
        verbose=0,
    )  # fmt: skip
    for job, record in zip(comparison.jobs, comparison.records, strict=True):
        print(f"{job.title}: {record['status']}, held-out success "
              f"{record['evaluation']['success_rate']:.0%}")  # fmt: skip
    sweep = SweepSpec(
        name="ppo_lr_example", agents=("ppo",), budget=args.budget,
        eval_freq=args.budget // 2, eval_episodes=2, final_eval_episodes=3,
        params={"ppo": {"learning_rate": [1e-4, 3e-3]}},
        asha=AshaSettings(grace_period=args.budget // 2),
    )  # fmt: skip
    result = run_sweep(sweep, args.output_dir / "sweep", backend, verbose=0)
    for entry in result.ranking:
        print(f"sweep rank {entry.rank}: {entry.config} {dict(entry.params)} "
              f"mean_return {entry.metric:.3f} ({entry.status})")  # fmt: skip
    print(f"results: {args.output_dir / 'compare' / 'summary.md'}, "
          f"{args.output_dir / 'sweep' / 'ranking.md'}")  # fmt: skip


if __name__ == "__main__":
    os.environ.setdefault("MPLBACKEND", "Agg")
    main()
