"""PPO on each ``episode_ending`` mode of AiboApproachBall-v0, evaluated on one protocol.

Trains PPO (the shipped hyperparameters, ``baselines/ppo.yml``) with the env's
``episode_ending`` set to "absorbing", "terminate" and "continue", several seeds each, and
evaluates every final policy on the shared held-out protocol (``envs.evaluation``: 100
episodes; success = the ball filled ``goal_ball_pixels``). Writes a Markdown table::

    python benchmarks/episode_endings.py --timesteps 30000 --seeds 0 1 2 --output-dir runs/endings

The table lands in ``{output-dir}/episode_endings.md`` (copied to docs/episode_endings.md).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import yaml

import envs
from baselines.train import Args, default_conf_file, train

MODES = ("absorbing", "terminate", "continue")


def conf_for(mode: str, output_dir: Path) -> Path:
    """A copy of the shipped PPO config with the env's ``episode_ending`` set to ``mode``."""
    config = yaml.safe_load(default_conf_file("ppo").read_text())
    config[envs.ENV_ID]["env_kwargs"] = {"episode_ending": mode}
    path = output_dir / f"ppo_{mode}.yml"
    path.write_text(yaml.safe_dump(config))
    return path


def run_one(job: tuple[str, int, int, str]) -> dict[str, float | str]:
    """Train one (mode, seed) and return its final held-out evaluation."""
    mode, seed, timesteps, output_dir = job
    out = Path(output_dir)
    run_dir = out / f"{mode}__ppo__{seed}"
    finished = run_dir / "run.json"
    if finished.is_file():  # rerunning skips finished runs
        record = json.loads(finished.read_text())
        if record.get("args", {}).get("timesteps") == timesteps:
            summary = record["final_evaluation"]
            return {"mode": mode, "seed": seed, "wall": record["wall_time_s"], **summary}
    result = train(
        Args(
            algo="ppo", timesteps=timesteps, seed=seed, conf_file=str(conf_for(mode, out)),
            run_dir=str(run_dir), tensorboard=False, verbose=0,
            eval_freq=timesteps // 3,
        )
    )  # fmt: skip
    assert result.final_evaluation is not None
    return {"mode": mode, "seed": seed, "wall": result.wall_time_s, **result.final_evaluation}


def main() -> None:
    """Run every (mode, seed) and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--timesteps", type=int, default=30_000, help="PPO budget per run")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2], help="training seeds")
    parser.add_argument("--output-dir", type=Path, default=Path("runs/endings"))
    parser.add_argument("--workers", type=int, default=1, help="parallel training processes")
    args = parser.parse_args()
    if args.timesteps < 1000:
        parser.error(f"--timesteps must be >= 1000, got {args.timesteps}")
    args.output_dir.mkdir(parents=True, exist_ok=True)
    jobs = [(m, s, args.timesteps, str(args.output_dir)) for m in MODES for s in args.seeds]
    start = time.time()
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        rows = list(pool.map(run_one, jobs))
    lines = [
        f"PPO, {args.timesteps} env steps per run, seeds {args.seeds}; evaluation: 100 held-out "
        "episodes of the default env (`envs.evaluation`).",
        f"Machine: {platform.machine()}, {os.cpu_count()} cores; {time.strftime('%Y-%m-%d')}; "
        f"this invocation took {time.time() - start:.0f} s with {args.workers} worker(s) "
        "(runs finished by an earlier invocation are reused).",
        "",
        "| training `episode_ending` | success rate per seed | mean success | commands to ball (mean of seeds) | mean return |",
        "|---|---|---|---|---|",
    ]
    for mode in MODES:
        mine = [r for r in rows if r["mode"] == mode]
        success = [float(r["success_rate"]) for r in mine]
        commands = [float(r["mean_commands_to_ball"]) for r in mine]
        returns = [float(r["mean_return"]) for r in mine]
        per_seed = ", ".join(f"{100 * s:.0f} %" for s in success)
        lines.append(
            f"| `{mode}` | {per_seed} | {100 * np.mean(success):.0f} % | "
            f"{np.nanmean(commands):.1f} | {np.mean(returns):.1f} |"
        )
    table = "\n".join(lines) + "\n"
    (args.output_dir / "episode_endings.md").write_text(table)
    print(table)


if __name__ == "__main__":
    main()
