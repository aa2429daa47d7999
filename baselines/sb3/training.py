"""Train one Stable-Baselines3 agent (an algorithm of ``baselines.sb3.algos.ALGOS``) on ``AiboApproachBall-v0``.

Usage::

    python -m baselines.train --algo ppo --timesteps 30000 --seed 0 --output-dir runs

writes ``runs/AiboApproachBall-v0__ppo__0/``:

- ``model.zip``: the trained SB3 model (it sees scaled observations, see
  :mod:`baselines.sb3.wrappers`; :func:`load_policy` returns a raw-observation policy), and
  ``model.zip.sha256``, its SHA-256, checked before loading (:mod:`baselines.sb3.model_files`);
- ``learning_curve.csv``: held-out evaluations during training (:data:`CURVE_FIELDS`),
  env steps on the x axis, from step 0 to the end of training;
- ``monitor/*.monitor.csv``: every training episode (return, length, ``is_success``,
  ``commands_to_success``), one file per training env (``monitor_pretrain/``: those of
  the pre-training env);
- ``tb/``: TensorBoard logs (``eval/*`` are the held-out evaluations);
- ``run.json``: arguments, hyperparameters, env steps, wall time and the final
  held-out evaluation (written last: its presence means the run finished).

**Callbacks of the hyperparameter file** (the RL Zoo's ``callback`` key) run during the
``--env-id`` phase, after the held-out curve's. With
:class:`baselines.sb3.selection.KeepBestOnValidation` (``baselines/sb3/dqn.yml``) the saved model
is the best snapshot on validation episodes (training seeds), not the last one; the
curve's last point is the last one. ``run.json`` then has ``selection`` (every validation,
the chosen step) and ``validation_env_steps``, apart from ``env_steps``.

**Training on another env** (``--train-env AiboApproachBallKinematic-v0``, the kinematic
twin): the model trains on that env, with ``--env-id``'s hyperparameters, and every
held-out evaluation (the learning curve, the final one) is still on ``--env-id``'s
MuJoCo env; a best-snapshot selection validates on the training env. ``env_steps``
counts the training env's steps (``run.json`` names it, ``train_env``).

**Pre-training** (``--pretrain-env AiboApproachBallKinematic-v0 --pretrain-steps N``, or
the keys ``pretrain_env`` and ``pretrain_steps`` of the hyperparameter file, e.g.
``baselines/sb3/ppo_twin.yml``): the model first trains ``N`` env steps on the kinematic twin
(or any env with the same spaces), then goes on, same model, optimiser state, schedules
and replay buffer, on ``--env-id`` for ``--timesteps`` env steps (0: evaluate the
pre-trained model only). The learning curve counts ``--env-id`` steps only, from step 0 =
the pre-trained model; ``run.json`` has ``env_steps`` and ``pretrain_env_steps`` apart.

Periodic and final evaluations use the shared protocol of :mod:`envs.evaluation` (held-out
seeds from ``EVAL_SEED_BASE``); training envs are seeded ``seed, seed + 1, ...``, always
below ``EVAL_SEED_BASE``. Same seed, same arguments: same run (single-threaded CPU).
"""

from __future__ import annotations

import json
import random
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field
from importlib import import_module
from importlib.util import find_spec
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.logger import HumanOutputFormat, Logger
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvStepReturn

from aibo_common.files import write_text_atomic
from aibo_common.progress import report_steps
from aibo_common.provenance import provenance
from aibo_common.spec import ENV_ID
from baselines.harness.contract import (
    CURVE_FILE,
    EVAL_SCHEDULES,
    EvalSchedule,
    check_training_seed,
)
from baselines.sb3.algos import ALGOS, algo_class
from baselines.sb3.evaluation import HeldOutEvalCallback
from baselines.sb3.extractors import resolve_policy_kwargs
from baselines.sb3.hyperparams import RUN_KEYS, load_hyperparams
from baselines.sb3.model_files import save_model
from baselines.sb3.policy import MODEL_FILE, RUN_FILE, make_policy
from baselines.sb3.selection import KeepBestOnValidation
from envs import KINEMATIC_ENV_ID
from envs.evaluation import evaluate_policy

MONITOR_INFO_KEYWORDS: tuple[str, ...] = ("is_success", "commands_to_success")
"""``info`` entries the Monitor logs at the end of every training episode."""


def has_tensorboard() -> bool:
    """Whether TensorBoard is installed (the default of ``Args.tensorboard``)."""
    return find_spec("tensorboard") is not None


@dataclass(frozen=True)
class Args:
    """Arguments of one training run (also the command-line options)."""

    algo: str = "ppo"
    """SB3 algorithm, a name of ``baselines.sb3.algos.ALGOS`` (dqn, ppo, a2c, qrdqn)."""
    timesteps: int | None = None
    """Training budget in env steps (commands) on ``env_id``; default: ``n_timesteps`` of the config (0: only with pre-training)."""
    seed: int = 0
    """Seed of Python, NumPy, PyTorch, the policy and the training envs (``seed + i``)."""
    output_dir: str = "runs"
    """Folder under which the run folder ``{env}__{algo}__{seed}`` is created."""
    env_id: str = ENV_ID
    """Gymnasium env id (the key looked up in the hyperparameter file)."""
    conf_file: str | None = None
    """RL Zoo style YAML keyed by env id; default: ``baselines/sb3/{algo}.yml``."""
    eval_freq: int = 2000
    """Env steps between held-out evaluations during training (<= 0: only at start/end)."""
    eval_schedule: EvalSchedule = "linear"
    """Held-out evaluations every ``eval_freq`` env steps ("linear") or at ``eval_freq`` x 1, 2, 4, ... ("doubling")."""
    eval_episodes: int = 20
    """Held-out episodes per periodic evaluation (seeds ``EVAL_SEED_BASE + i``)."""
    final_eval_episodes: int = 100
    """Held-out episodes of the final evaluation stored in ``run.json`` (0: skip it)."""
    tensorboard: bool = field(default_factory=has_tensorboard)
    """Write TensorBoard logs to ``{run}/tb`` (default: if tensorboard is installed)."""
    verbose: int = 1
    """0: silent; 1: one progress line per evaluation; 2: also SB3's own logs."""
    run_dir: str | None = None
    """Exact run folder, instead of ``{output_dir}/{env}__{algo}__{seed}``."""
    train_env: str | None = None
    """Train on this env (e.g. ``AiboApproachBallKinematic-v0``, the twin) with ``env_id``'s hyperparameters; held-out evaluations stay on ``env_id``; default: ``env_id``."""
    pretrain_env: str | None = None
    """Train on this env first (e.g. ``AiboApproachBallKinematic-v0``, the twin); default: the config's ``pretrain_env``."""
    pretrain_steps: int | None = None
    """Env steps on ``pretrain_env`` before ``env_id`` (0: none); default: the config's ``pretrain_steps``, else 0."""


@dataclass(frozen=True)
class TrainResult:
    """What a finished training run produced.

    Attributes:
        run_dir: The run folder.
        model_path: The saved model.
        learning_curve_path: The learning-curve CSV.
        env_steps: Env steps actually trained (at least the budget; PPO rounds up to
            whole rollouts).
        wall_time_s: Wall-clock time of training and evaluations.
        final_evaluation: Summary of the final held-out evaluation (None if skipped).
        pretrain_env_steps: Env steps trained on the pre-training env first (0: none);
            not part of ``env_steps``.
        validation_env_steps: Env steps of the validation episodes of a
            :class:`~baselines.sb3.selection.KeepBestOnValidation` callback (0: none); not part
            of ``env_steps``.
    """

    run_dir: Path
    model_path: Path
    learning_curve_path: Path
    env_steps: int
    wall_time_s: float
    final_evaluation: dict[str, float] | None
    pretrain_env_steps: int = 0
    validation_env_steps: int = 0


@dataclass(frozen=True)
class Pretraining:
    """Where and how long a run trains before ``env_id`` (``steps == 0``: it does not)."""

    env_id: str | None
    steps: int


def resolve_pretraining(args: Args, hyperparams: Mapping[str, Any]) -> Pretraining:
    """The run's pre-training: the arguments, else the hyperparameter file's keys.

    Raises:
        ValueError: For a negative or non-integer step count, steps without an env, an
            env given without steps, or an unregistered env id.
    """
    steps = (
        args.pretrain_steps
        if args.pretrain_steps is not None
        else hyperparams.get("pretrain_steps", 0)
    )
    env_id = args.pretrain_env or hyperparams.get("pretrain_env")
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 0:
        raise ValueError(f"pretrain_steps must be an integer >= 0, got {steps!r}")
    if steps > 0 and not env_id:
        raise ValueError(f"pretrain_steps={steps} needs pretrain_env (e.g. {KINEMATIC_ENV_ID})")
    if args.pretrain_env and steps == 0:
        raise ValueError(
            f"pretrain_env={args.pretrain_env!r} needs pretrain_steps > 0 (env steps on it)"
        )
    if steps > 0:
        trained_on = args.train_env or args.env_id
        if env_id == trained_on:
            raise ValueError(
                f"pretrain_env must differ from the env trained on next, both are {env_id!r}"
            )
        if env_id not in gym.registry:
            raise ValueError(
                f"pretrain_env {env_id!r} is not a registered env (e.g. {KINEMATIC_ENV_ID})"
            )
    return Pretraining(env_id if steps > 0 else None, steps)


def hyperparams_env_id(env_id: str) -> str:
    """The hyperparameter files' key of ``env_id``.

    A suite's variant (:mod:`envs.tasks`) trains with the settings of
    ``AiboApproachBall-v0``; any other id is its own key.
    """
    from envs.tasks import TASKS

    return ENV_ID if env_id in TASKS else env_id


class ReportSteps(BaseCallback):
    """Report the training env steps to :func:`aibo_common.progress.report_steps` (a progress bar).

    Reports at the end of every rollout (PPO and A2C: ``n_steps x n_envs`` steps; DQN:
    every ``train_freq`` steps) and of training; it changes nothing in training.

    Args:
        env_id: The id of the env trained on.
    """

    def __init__(self, env_id: str) -> None:
        super().__init__()
        self.env_id = env_id
        self._reported = 0

    def _report(self) -> None:
        report_steps("train", self.env_id, self.num_timesteps - self._reported)
        self._reported = self.num_timesteps

    def _on_training_start(self) -> None:
        self._reported = self.num_timesteps

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        self._report()

    def _on_training_end(self) -> None:
        self._report()


class InfoListVecEnv(DummyVecEnv):
    """SB3's ``DummyVecEnv`` returning the step's info dicts as a new list, not a deep copy.

    ``DummyVecEnv`` deep-copies every step's infos (8 % of a PPO step on the twin); each
    env returns a new info dict every step, so a new list of them is as independent of
    the next step. Everything else, and every result, is ``DummyVecEnv``'s.
    """

    def step_wait(self) -> VecEnvStepReturn:
        """Step every env (``DummyVecEnv.step_wait`` without its deep copy of the infos)."""
        for env_idx in range(self.num_envs):
            obs, self.buf_rews[env_idx], terminated, truncated, info = self.envs[env_idx].step(
                self.actions[env_idx]
            )
            self.buf_infos[env_idx] = info
            self.buf_dones[env_idx] = terminated or truncated
            info["TimeLimit.truncated"] = truncated and not terminated
            if self.buf_dones[env_idx]:
                info["terminal_observation"] = obs
                obs, self.reset_infos[env_idx] = self.envs[env_idx].reset()
            self._save_obs(env_idx, obs)
        return (self._obs_from_buf(), np.copy(self.buf_rews), np.copy(self.buf_dones),
                list(self.buf_infos))  # fmt: skip


def run_name(env_id: str, algo: str, seed: int) -> str:
    """The run folder name ``{env_id}__{algo}__{seed}``."""
    return f"{env_id}__{algo}__{seed}"


def _import_object(dotted: str) -> Any:
    module, _, name = dotted.rpartition(".")
    return getattr(import_module(module), name)


def constructor_kwargs(hyperparams: Mapping[str, Any]) -> dict[str, Any]:
    """The algorithm's constructor arguments in a hyperparameter entry, ready for SB3.

    Every key but :data:`baselines.sb3.hyperparams.RUN_KEYS`; a YAML list ``train_freq`` made
    the tuple SB3 wants, and ``policy_kwargs``' dotted class paths imported.
    """
    kwargs = {key: value for key, value in hyperparams.items() if key not in RUN_KEYS}
    if isinstance(kwargs.get("train_freq"), list):
        kwargs["train_freq"] = tuple(kwargs["train_freq"])
    if "policy_kwargs" in kwargs:  # dotted class paths (e.g. a features extractor)
        kwargs["policy_kwargs"] = resolve_policy_kwargs(kwargs["policy_kwargs"])
    return kwargs


def class_entries(spec: Any, key: str) -> list[tuple[Any, dict[str, Any]]]:
    """The classes and keyword arguments of an RL Zoo list entry (``env_wrapper``, ``callback``).

    The RL Zoo's forms: a dotted class path; or a list of them, each a path or a one-entry
    mapping ``{path: {keyword: value}}`` for a class with arguments::

        env_wrapper:
          - baselines.sb3.wrappers.ScaleObservation
          - baselines.sb3.wrappers.ScaleReward: {scale: 0.05}

    Returns an empty list for ``spec`` None or an empty list.

    Raises:
        ValueError: If ``spec`` has another form (naming ``key`` and the entry).
    """
    if spec is None:
        return []
    entries = spec if isinstance(spec, list) else [spec]
    classes: list[tuple[Any, dict[str, Any]]] = []
    for entry in entries:
        if isinstance(entry, str):
            classes.append((_import_object(entry), {}))
        elif (isinstance(entry, dict) and len(entry) == 1 and isinstance(next(iter(entry)), str)
              and isinstance(next(iter(entry.values())) or {}, dict)):  # fmt: skip
            path, kwargs = next(iter(entry.items()))
            classes.append((_import_object(path), dict(kwargs or {})))
        else:
            raise ValueError(
                f"{key} entries are dotted class paths or {{path: {{keyword: value}}}}, "
                f"got {entry!r}"
            )
    return classes


def env_wrapper_factory(spec: Any) -> Callable[[gym.Env[Any, Any]], gym.Env[Any, Any]] | None:
    """The ``env_wrapper`` of a hyperparameter file as one function ``env -> wrapped env``.

    The forms of :func:`class_entries`; a list is applied innermost first. Returns None
    for no wrapper.

    Raises:
        ValueError: If ``spec`` has another form (naming it).
    """
    wrappers = class_entries(spec, "env_wrapper")
    if not wrappers:
        return None

    def wrap(env: gym.Env[Any, Any]) -> gym.Env[Any, Any]:
        for wrapper, kwargs in wrappers:
            env = wrapper(env, **kwargs)
        return env

    return wrap


def make_callbacks(spec: Any) -> list[BaseCallback]:
    """The ``callback`` entry of a hyperparameter file, instantiated.

    The forms of :func:`class_entries`, e.g. :class:`baselines.sb3.selection.KeepBestOnValidation`.

    Raises:
        ValueError: If ``spec`` has another form, or an entry is not an SB3 callback.
    """
    entries = class_entries(spec, "callback")
    for cls, _kwargs in entries:
        if not (isinstance(cls, type) and issubclass(cls, BaseCallback)):
            raise ValueError(f"callback entries must be SB3 callbacks, got {cls!r}")
    return [cls(**kwargs) for cls, kwargs in entries]


def validate_args(args: Args) -> None:
    """Raise ``ValueError`` with a clear message for inconsistent arguments."""
    if args.algo not in ALGOS:
        raise ValueError(f"unknown algo {args.algo!r}; choose from {sorted(ALGOS)}")
    if args.timesteps is not None and args.timesteps < 0:
        raise ValueError(f"timesteps must be >= 0 env steps, got {args.timesteps}")
    check_training_seed(args.seed)
    if args.eval_schedule not in EVAL_SCHEDULES:
        raise ValueError(
            f"eval_schedule must be one of {EVAL_SCHEDULES}, got {args.eval_schedule!r}"
        )
    if args.eval_episodes < 1:
        raise ValueError(f"eval_episodes must be >= 1, got {args.eval_episodes}")
    if args.final_eval_episodes < 0:
        raise ValueError(f"final_eval_episodes must be >= 0, got {args.final_eval_episodes}")
    if args.tensorboard and find_spec("tensorboard") is None:
        raise ValueError(
            "TensorBoard logging needs `pip install tensorboard` (or --no-tensorboard)"
        )
    if args.train_env is not None and args.train_env not in gym.registry:
        raise ValueError(
            f"train_env {args.train_env!r} is not a registered env (e.g. {KINEMATIC_ENV_ID})"
        )
    for option, folder in (("--run-dir", args.run_dir), ("--output-dir", args.output_dir)):
        if folder is not None and Path(folder).exists() and not Path(folder).is_dir():
            raise ValueError(f"{option} {folder} is a file, not a directory")


def training_steps(args: Args, hyperparams: Mapping[str, Any], pretraining: Pretraining) -> int:
    """Env steps to train on ``args.env_id``: ``--timesteps``, else the config's ``n_timesteps``.

    Raises:
        ValueError: For 0 steps without pre-training (nothing would be trained).
    """
    steps = int(args.timesteps if args.timesteps is not None else hyperparams["n_timesteps"])
    if steps == 0 and pretraining.steps == 0:
        raise ValueError("timesteps=0 trains nothing; it needs pre-training (pretrain_steps > 0)")
    return steps


def train(args: Args) -> TrainResult:
    """Train, evaluate and save one agent as described in the module docstring.

    Args:
        args: The run's arguments.

    Returns:
        Where the outputs are, env steps used, wall time and the final evaluation.

    Raises:
        ValueError: For invalid arguments or hyperparameters.
        FileNotFoundError: If the hyperparameter file does not exist.
        KeyError: If it has no entry for ``args.env_id``.
    """
    validate_args(args)
    hyperparams = load_hyperparams(args.algo, hyperparams_env_id(args.env_id), args.conf_file)
    pretraining = resolve_pretraining(args, hyperparams)
    total_timesteps = training_steps(args, hyperparams, pretraining)
    algo_kwargs = constructor_kwargs(hyperparams)
    env_kwargs = dict(hyperparams.get("env_kwargs") or {})
    name = run_name(args.env_id, args.algo, args.seed)
    run_dir = Path(args.run_dir) if args.run_dir else Path(args.output_dir) / name
    run_dir.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()

    # Seeding: everything random in the run derives from args.seed, in this one block.
    torch.set_num_threads(1)
    random.seed(args.seed)
    np.random.seed(args.seed)  # noqa: NPY002  (SB3 draws from NumPy's global RNG)
    torch.manual_seed(args.seed)
    torch.use_deterministic_algorithms(True)
    # The action distributions' argument checks change no number; they cost 5 % of a step.
    torch.distributions.Distribution.set_default_validate_args(False)
    # make_vec_env resets training env i with seed ``args.seed + i`` (< EVAL_SEED_BASE);
    # SB3 seeds the policy and action spaces from ``seed=args.seed`` below.

    wrap = env_wrapper_factory(hyperparams.get("env_wrapper"))
    monitor_kwargs = dict(hyperparams.get("monitor_kwargs") or {})
    monitor_kwargs["info_keywords"] = tuple(monitor_kwargs.get("info_keywords", ()))
    for keyword in MONITOR_INFO_KEYWORDS:
        if keyword not in monitor_kwargs["info_keywords"]:
            monitor_kwargs["info_keywords"] += (keyword,)

    def training_envs(env_id: str, monitor: str) -> VecEnv:
        return make_vec_env(
            env_id,
            n_envs=int(hyperparams.get("n_envs", 1)),
            seed=args.seed,
            env_kwargs=env_kwargs,
            wrapper_class=wrap,
            monitor_dir=str(run_dir / monitor),
            monitor_kwargs=monitor_kwargs,
            vec_env_cls=InfoListVecEnv,
        )

    train_env = args.train_env or args.env_id
    first_env = pretraining.env_id or train_env
    vec_env = training_envs(first_env, "monitor_pretrain" if pretraining.steps else "monitor")
    model = algo_class(args.algo)(
        hyperparams.get("policy", "MlpPolicy"),
        vec_env,
        seed=args.seed,
        device="cpu",
        verbose=1 if args.verbose >= 2 else 0,
        tensorboard_log=str(run_dir / "tb") if args.tensorboard else None,
        **algo_kwargs,
    )
    if not args.tensorboard:
        # SB3's own logger would make an empty folder in the temp directory per run.
        model.set_logger(Logger(folder=None, output_formats=(
            [HumanOutputFormat(sys.stdout)] if args.verbose >= 2 else [])))  # fmt: skip
    pretrain_env_steps = 0
    if pretraining.steps:
        model.learn(total_timesteps=pretraining.steps, tb_log_name=name,
                    callback=ReportSteps(first_env))  # fmt: skip
        pretrain_env_steps = int(model.num_timesteps)
        if args.verbose >= 1:
            print(f"[{name}] pre-trained {pretrain_env_steps} env steps on {first_env}", flush=True)
        vec_env.close()
        # Same model, optimiser state, schedules and replay buffer: SB3's schedules run
        # over both phases (reset_num_timesteps=False below), as one longer run would.
        vec_env = training_envs(train_env, "monitor")
        model.set_env(vec_env)
    held_out = HeldOutEvalCallback(
        run_dir / CURVE_FILE,
        eval_freq=args.eval_freq,
        n_episodes=args.eval_episodes,
        total_timesteps=total_timesteps,
        label=name,
        print_progress=args.verbose >= 1,
        env_kwargs=env_kwargs,
        step_offset=pretrain_env_steps,
        env_id=args.env_id,
        schedule=args.eval_schedule,
    )
    # The held-out curve first: it evaluates the trained policy at the end, before a
    # selection callback loads its best snapshot back (the policy saved and scored).
    hyperparam_callbacks = make_callbacks(hyperparams.get("callback"))
    model.learn(total_timesteps=total_timesteps, tb_log_name=name,
                callback=CallbackList([held_out, *hyperparam_callbacks, ReportSteps(train_env)]),
                reset_num_timesteps=not pretraining.steps)  # fmt: skip
    vec_env.close()
    env_steps = int(model.num_timesteps) - pretrain_env_steps
    selections = [c for c in hyperparam_callbacks if isinstance(c, KeepBestOnValidation)]
    validation_env_steps = sum(selection.env_steps for selection in selections)

    save_model(model, run_dir / MODEL_FILE)  # with its SHA-256 (baselines.sb3.model_files)

    final: dict[str, float] | None = None
    if args.final_eval_episodes > 0:
        final = evaluate_policy(
            make_policy(model, env_kwargs),
            n_episodes=args.final_eval_episodes,
            env_kwargs=env_kwargs,
            env_id=args.env_id,
        ).summary()
    wall_time = time.perf_counter() - start
    info = {
        "run_name": name,
        "args": asdict(args),
        "hyperparams": hyperparams,
        "total_timesteps": total_timesteps,
        "env_steps": env_steps,
        "train_env": train_env,
        "pretrain_env": pretraining.env_id,
        "pretrain_env_steps": pretrain_env_steps,
        "validation_env_steps": validation_env_steps,
        "selection": selections[0].summary() if selections else None,
        "wall_time_s": round(wall_time, 3),
        "final_evaluation": final,
        "provenance": provenance(
            tuple(dict.fromkeys(e for e in (args.env_id, train_env, pretraining.env_id) if e))
        ),
    }
    write_text_atomic(run_dir / RUN_FILE, json.dumps(info, indent=2, default=str) + "\n")
    if args.verbose >= 1 and final is not None:
        print(
            f"[{name}] final ({args.final_eval_episodes} held-out episodes): "
            f"success {final['success_rate']:.1%}, commands {final['mean_commands_to_ball']:.1f}"
            f", return {final['mean_return']:.2f}; {env_steps} env steps"
            f"{f' (+{validation_env_steps} validation)' if validation_env_steps else ''} in "
            f"{wall_time:.0f} s -> {run_dir}",
            flush=True,
        )
    return TrainResult(
        run_dir=run_dir,
        model_path=run_dir / MODEL_FILE,
        learning_curve_path=run_dir / CURVE_FILE,
        env_steps=env_steps,
        wall_time_s=wall_time,
        final_evaluation=final,
        pretrain_env_steps=pretrain_env_steps,
        validation_env_steps=validation_env_steps,
    )
