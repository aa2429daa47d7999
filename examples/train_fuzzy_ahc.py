"""A short example of the AHC learner's Python API (well under a minute on one core).

Trains the fuzzy controller from random initial actors for a few generations with a GA
or with CMA-ES, evaluates the best one on the shared held-out protocol and loads it back
as a policy. By default the learner's defaults, the "Fuzzy GA, speed fitness" variant
(docs/learner.md): fitness = minus the mean commands to the ball, rank selection, the
free-breakpoint encoding with the ball size on a log axis, and a final validation of the
top candidates (3 here, on 10 episodes, to stay short). ``--paper`` gives the paper's
learner instead (:meth:`LearnerConfig.paper`: fitness 1/TD error, roulette, 24 genes). Run:
``python examples/train_fuzzy_ahc.py [RUN_DIR] [--optimizer ga|cmaes] [--generations N] [--paper]``.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from envs.evaluation import evaluate_policy
from fuzzy_agent import LearnerConfig, load_policy, train
from fuzzy_agent.learner import OPTIMIZER_KINDS


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", nargs="?", type=Path, help="default: a temporary folder")
    parser.add_argument("--optimizer", choices=OPTIMIZER_KINDS, default="ga")
    parser.add_argument("--generations", type=int, default=5)
    parser.add_argument("--paper", action="store_true", help="the paper's learner")
    args = parser.parse_args()
    run_dir = args.run_dir or Path(tempfile.mkdtemp()) / "ahc"
    make = LearnerConfig.paper if args.paper else LearnerConfig
    small = {} if args.paper else {"final_candidates": 3, "validation_episodes": 10}
    config = make(
        generations=args.generations,
        population=6,
        trials=1,
        seed=0,
        budget_steps=10_000,
        optimizer=args.optimizer,
        **small,
    )
    result = train(config, run_dir, progress=True)
    print(
        f"{config.optimizer}: {result.generations} generations, {result.env_steps} env steps, "
        f"{result.wall_time:.0f} s"
    )
    if result.validation is not None:
        v = result.validation
        print(
            f"validation: candidate {v.chosen} of {len(v.candidates)}, commands {v.mean_commands}"
        )
    print("best controller:", result.best_actor_path)
    policy = load_policy(result.best_actor_path)  # obs [theta, d] -> command index
    print(evaluate_policy(policy, n_episodes=10).summary())


if __name__ == "__main__":
    main()
