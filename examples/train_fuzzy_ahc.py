"""A short example of the AHC learner's Python API (well under a minute on one core).

Trains the fuzzy controller from random initial actors for a few generations,
evaluates the best one on the shared held-out protocol and loads it back as a
policy. Run: ``python examples/train_fuzzy_ahc.py [RUN_DIR]``.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from envs.evaluation import evaluate_policy
from fuzzy_agent import LearnerConfig, load_policy, train


def main() -> None:
    run_dir = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp()) / "ahc"
    config = LearnerConfig(
        generations=5, population=6, trials=1, seed=0, fitness="return", budget_steps=10_000
    )
    result = train(config, run_dir, progress=True)
    print(
        f"{result.generations} generations, {result.env_steps} env steps, {result.wall_time:.0f} s"
    )
    print("best controller:", result.best_actor_path)
    policy = load_policy(result.best_actor_path)  # obs [theta, d] -> command index
    print(evaluate_policy(policy, n_episodes=10).summary())


if __name__ == "__main__":
    main()
