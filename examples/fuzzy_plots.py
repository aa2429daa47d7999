"""Plot the handcrafted fuzzy controller (figure 6 style) and a before/after comparison.

The "after" controller is the handcrafted one with every gene perturbed by
relative Gaussian noise and repaired into valid partitions, standing in for a
learned controller until the learner exists.

Usage::

    python examples/fuzzy_plots.py --out runs/plots
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from fuzzy_agent import handcrafted_actor
from fuzzy_agent.plots import plot_controller, plot_membership_comparison

NOISE_FRACTION = 0.2  # standard deviation relative to |gene| + 1 % of its input's range


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("runs/plots"), help="output directory")
    parser.add_argument("--seed", type=int, default=0, help="seed of the perturbation")
    args = parser.parse_args()

    actor = handcrafted_actor()
    low, high = actor.parameter_bounds
    rng = np.random.default_rng(args.seed)
    genes = actor.parameters
    sigma = NOISE_FRACTION * (np.abs(genes) + 0.01 * (high - low))
    noisy = genes + sigma * rng.normal(size=genes.size)
    perturbed = actor.with_parameters(noisy, repair=True)

    overview = plot_controller(actor, args.out / "handcrafted_controller.png",
                               title="Handcrafted approach-the-ball FLC")  # fmt: skip
    comparison = plot_membership_comparison(
        actor,
        perturbed,
        args.out / "membership_comparison.png",
        labels=("handcrafted", "perturbed"),
    )
    print(overview)
    print(comparison)


if __name__ == "__main__":
    main()
