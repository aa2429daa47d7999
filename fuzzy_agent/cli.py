r"""Command line of the AHC learner: ``python -m fuzzy_agent train|evaluate``.

Built with `tyro <https://brentyi.github.io/tyro/>`_ from the dataclasses below: the
``train`` flags are the fields of :class:`~fuzzy_agent.learner.LearnerConfig` (same
names, defaults and help texts as the Python API) plus the run options of
:class:`Train`. Examples::

    python -m fuzzy_agent train --generations 40 --population 10 --seed 0 \
        --budget-steps 50000 --fitness return --run-dir runs/ahc_return_0
    python -m fuzzy_agent train --run-dir runs/ahc_return_0 --generations 60 --resume
    python -m fuzzy_agent train --optimizer cmaes --seed 0 --run-dir runs/ahc_cmaes_0
    python -m fuzzy_agent train --backend ray --workers 2 --run-dir runs/ahc_ray_0
    python -m fuzzy_agent train --pretrain-env AiboApproachBallKinematic-v0 \
        --pretrain-steps 50000 --budget-steps 10000 --seed 0 --run-dir runs/ahc_twin_0
    python -m fuzzy_agent evaluate runs/ahc_return_0/actor.json --episodes 100
"""

from __future__ import annotations

import json
import sys
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Annotated, Any, Literal

import tyro

from aibo_common import spec
from aibo_common.deprecation import RenamedFlag, rewrite_renamed_flags
from aibo_common.locks import DirectoryLockedError
from aibo_common.processes import INTERRUPTED_EXIT_STATUS
from aibo_common.ray_cluster import connect
from envs import KINEMATIC_ENV_ID
from fuzzy_agent.io import load_actor, load_critic
from fuzzy_agent.learner import (
    PRETRAIN_DIR,
    CheckpointError,
    LearnerConfig,
    TrainResult,
    train,
    train_with_pretraining,
)
from fuzzy_agent.policy import check_env_actor, check_observation_inputs


@dataclass(frozen=True)
class Train:
    """Train a fuzzy controller; writes a run directory (docs/learner.md)."""

    config: Annotated[LearnerConfig, tyro.conf.arg(name="")] = field(default_factory=LearnerConfig)
    run_dir: Path | None = None
    """Run directory (default: runs/ahc__<optimizer>__<fitness>__<td_form>__<seed>)."""
    resume: bool = False
    """Continue the run in --run-dir from its checkpoint."""
    progress: bool = True
    """Show the progress in env steps of the budget and the final validation (a terminal bar, or a line every 30 s in a log)."""
    template: Path | None = None
    """Actor JSON whose rules, output and set counts define the encoding (default: handcrafted)."""
    critic: Path | None = None
    """Initial critic JSON (default: the handcrafted critic on the template's inputs)."""
    backend: Literal["local", "ray"] = "local"
    """Where individuals run: local (--workers processes) or ray (--workers Ray actors; docs/ray.md)."""
    ray_address: str | None = None
    """With --backend ray: the cluster to join ('auto', 'HOST:PORT'); default: a local instance."""
    pretrain_env: str | None = None
    """Pre-train on this env first (AiboApproachBallKinematic-v0: the twin), in RUN_DIR/pretrain, then continue from its best actor on --env-id; needs --pretrain-steps."""
    pretrain_steps: int | None = None
    """Env-step budget of that pre-training (its --budget-steps); needs --pretrain-env."""

    def default_run_dir(self) -> Path:
        """Where the run goes without --run-dir."""
        c = self.config
        name = f"ahc__{c.optimizer}__{c.fitness}__{c.td_form}__{c.seed}"
        return Path("runs") / (name + ("__pretrained" if self.pretrain_env else ""))

    def check_pretraining(self) -> bool:
        """Whether the run pre-trains (``--pretrain-env`` and ``--pretrain-steps``).

        Raises:
            ValueError: If only one of the two is given.
        """
        if (self.pretrain_env is None) != (self.pretrain_steps is None):
            flags = ["--pretrain-env", "--pretrain-steps"]
            given, missing = flags if self.pretrain_env is not None else flags[::-1]
            raise ValueError(
                f"{given} needs {missing}: give both to pre-train (e.g. --pretrain-env "
                f"{KINEMATIC_ENV_ID} --pretrain-steps 50000), or neither"
            )
        return self.pretrain_env is not None


@dataclass(frozen=True)
class Evaluate:
    """Evaluate a controller on the held-out protocol (envs.evaluation)."""

    controller: tyro.conf.Positional[Path]
    """Actor JSON file (e.g. RUN_DIR/actor.json)."""
    episodes: int = spec.EVAL_EPISODES
    """Held-out episodes (>= 1)."""
    json: bool = False
    """Print the summary as JSON."""


@dataclass(frozen=True)
class TrainPaper(Train):
    """Train with the paper's settings as defaults (fitness 1/TD error, roulette, paper encoding, 2 trials)."""

    config: Annotated[LearnerConfig, tyro.conf.arg(name="")] = field(
        default_factory=LearnerConfig.paper
    )


RENAMED_FLAGS = {
    "--budget": RenamedFlag(("--budget-steps",), takes_value=True),
    "--sigma": RenamedFlag(("--sigma-fraction",), takes_value=True),
    "--individual-trials": RenamedFlag(("--no-shared-trials",), takes_value=False),
}
"""Flags of 0.1 and their replacements (they warn; removed in 0.3.0)."""

Command = (
    Annotated[Train, tyro.conf.subcommand("train")]
    | Annotated[TrainPaper, tyro.conf.subcommand("train-paper")]
    | Annotated[Evaluate, tyro.conf.subcommand("evaluate")]
)


def run_train(command: Train, argv: Sequence[str] | None = None) -> int:
    """Run ``train``; prints a summary line (and one for the final validation).

    With pre-training, one such block per phase, then the steps of each env.

    Args:
        command: The parsed ``train`` command.
        argv: Its command line (for the message that says how to continue after Ctrl-C).
    """
    pretraining = command.check_pretraining()
    template = load_actor(command.template) if command.template else None
    if template is not None:
        check_env_actor(template, what=f"--template {command.template}")
    critic = load_critic(command.critic) if command.critic else None
    if critic is not None:
        check_observation_inputs(critic, what=f"--critic {command.critic}")
    pool_factory = None
    if command.backend == "ray":
        from fuzzy_agent.learner.ray_pool import RayTrialPool

        workers, address = command.config.workers, command.ray_address
        connect(address, None if address else workers)  # fail before the run folder exists
        pool_factory = partial(RayTrialPool, workers=workers, address=address)
    run_dir = command.run_dir or command.default_run_dir()
    if command.resume and not pretraining and (run_dir / PRETRAIN_DIR / "checkpoint.json").exists():
        raise ValueError(
            f"{run_dir} holds a pre-trained run ({run_dir / PRETRAIN_DIR}): resume it with "
            "the --pretrain-env and --pretrain-steps it was started with"
        )
    options: dict[str, Any] = {
        "resume": command.resume,
        "progress": command.progress,
        "template": template,
        "critic": critic,
        "pool_factory": pool_factory,
    }
    try:
        if pretraining:
            assert command.pretrain_env is not None and command.pretrain_steps is not None
            both = train_with_pretraining(
                command.config,
                run_dir,
                pretrain_env=command.pretrain_env,
                pretrain_steps=command.pretrain_steps,
                **options,
            )
            _report(both.pretrain, "pre-training")
            _report(both.outcome, "training")
            print(
                f"env steps (final validations included, never summed): "
                f"{both.pretrain_env_steps} on {both.pretrain.env_id} (pre-training), "
                f"{both.env_steps} on {both.outcome.env_id}"
            )
        else:
            _report(train(command.config, run_dir, **options))
    except KeyboardInterrupt:
        return _interrupted(run_dir, argv)
    return 0


def _report(result: TrainResult, phase: str | None = None) -> None:
    """Print a run's summary line, and one for its final validation."""
    where = f"{phase} on {result.env_id}, " if phase else ""
    print(
        f"{where}{result.stop_reason}: {result.generations} generations, {result.env_steps} "
        f"env steps, {result.wall_time:.1f} s; best fitness {result.best_fitness:.4g}; "
        f"best controller {result.best_actor_path}"
    )
    if result.validation is not None:
        v = result.validation
        print(
            f"validation: candidate {v.chosen} of {len(v.candidates)} chosen, "
            f"{v.mean_commands[v.chosen]:.2f} commands to the ball over {len(v.seeds)} "
            f"training episodes ({v.env_steps} env steps)"
        )


def run_evaluate(command: Evaluate) -> int:
    """Run ``evaluate``; prints the protocol's figures (or JSON)."""
    from envs.evaluation import evaluate_policy
    from fuzzy_agent.policy import load_policy

    if command.episodes < 1:
        raise ValueError(f"--episodes must be >= 1, got {command.episodes}")
    policy = load_policy(command.controller)
    summary = evaluate_policy(policy, n_episodes=command.episodes).summary()
    if command.json:
        print(json.dumps(summary))
    else:
        print(
            f"{command.controller}: success rate {summary['success_rate']:.1%} over "
            f"{int(summary['episodes'])} held-out episodes; commands to ball "
            f"{summary['mean_commands_to_ball']:.2f} +- {summary['std_commands_to_ball']:.2f}; "
            f"mean return {summary['mean_return']:.3f}; falls {int(summary['falls'])}"
        )
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; bad values exit with status 2 and a one-line message.

    Ctrl-C exits with :data:`~aibo_common.processes.INTERRUPTED_EXIT_STATUS` and says how to
    continue (``--resume``). Warnings (e.g. a checkpoint read without a checksum) are one
    ``warning:`` line each on stderr.

    Args:
        argv: Arguments (default: ``sys.argv[1:]``).

    Returns:
        The exit status.
    """
    with warnings.catch_warnings():
        warnings.showwarning = _one_line_warning
        return _main(argv)


def _one_line_warning(message: Warning | str, *args: object, **kwargs: object) -> None:
    print(f"warning: {message}", file=sys.stderr)


def _main(argv: Sequence[str] | None) -> int:
    prog = "python -m fuzzy_agent"
    args = rewrite_renamed_flags(sys.argv[1:] if argv is None else argv, RENAMED_FLAGS, prog)
    try:
        command = tyro.cli(
            Command,
            args=args,
            prog=prog,
            description="Fuzzy actor-critic (AHC) + GA or CMA-ES, after Gu & Hu (2002).",
        )
        if isinstance(command, Train):
            return run_train(command, args)
        return run_evaluate(command)
    except (ValueError, CheckpointError, DirectoryLockedError, OSError, ImportError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\ninterrupted (Ctrl-C)", file=sys.stderr)
        return INTERRUPTED_EXIT_STATUS


def _interrupted(run_dir: Path, argv: Sequence[str] | None) -> int:
    """Say how to continue an interrupted ``train`` in ``run_dir``; the exit status."""
    args = list(argv) if argv else ["train", "--run-dir", str(run_dir)]
    if any((d / "checkpoint.json").exists() for d in (run_dir, run_dir / PRETRAIN_DIR)):
        again = " ".join(
            ["python -m fuzzy_agent", *args, *([] if "--resume" in args else ["--resume"])]
        )
        advice = f"{run_dir} keeps the last finished generation; to continue: {again}"
    else:
        advice = f"no generation had finished, so there is nothing to resume in {run_dir}"
    print(f"\ninterrupted (Ctrl-C); {advice}", file=sys.stderr)
    return INTERRUPTED_EXIT_STATUS
