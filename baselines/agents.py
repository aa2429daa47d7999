"""The registry of agents that :mod:`baselines.compare` puts side by side.

An agent is an :class:`AgentSpec`: a name, how to train it for a seed and an env-step
budget into a folder (``None`` for fixed controllers), and how to load what that folder
holds as a policy ``[theta, d] -> command``. Every agent is then evaluated the same way,
by :func:`envs.evaluation.evaluate_policy` on the held-out seeds.

A trainer receives a :class:`~baselines.harness.contract.TrainRequest` and returns a
:class:`~baselines.harness.contract.TrainOutcome`; the contract it follows is
:mod:`baselines.harness.contract`.

The agents are generated from tables: the fixed controllers, the fuzzy actor-critic
learner twice (as in the paper, and with the best measured alternative), then one agent
per entry of :data:`baselines.sb3.algos.ALGOS`. This module imports neither torch nor SB3.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from functools import partial
from pathlib import Path
from types import MappingProxyType
from typing import Any, Literal

import numpy as np
import yaml

from aibo_common.deprecation import warn_moved_name
from aibo_common.files import write_bytes_atomic, write_csv_atomic, write_text_atomic
from aibo_common.reading import InvalidFileError, read_csv
from aibo_common.spec import ENV_ID, N_COMMANDS
from baselines.harness.contract import (
    CURVE_FIELDS,
    CURVE_FILE,
    PolicyLoader,
    Trainer,
    TrainOutcome,
    TrainRequest,
    next_eval_point,
)
from baselines.sb3.algos import ALGOS, default_conf_file
from envs.evaluation import Policy, evaluate_policy
from envs.tasks import task_variant
from fuzzy_agent.learner.config import PAPER_SETTINGS

SWEPT_HYPERPARAMS_FILE = "hyperparams.yml"
"""The hyperparameter file an SB3 run with overrides writes into its folder and trains from."""

PRIVILEGED_ENV_KWARGS: Mapping[str, Any] = MappingProxyType({"observation_mode": "privileged"})
"""Evaluation env of the privileged reference agents: ``[theta, d, bearing, distance]``."""

AgentKind = Literal["fixed", "fuzzy", "sb3"]
"""What an agent is: a fixed controller, the fuzzy learner or an SB3 algorithm."""


@dataclass(frozen=True)
class AgentSpec:
    """One comparable agent.

    Attributes:
        name: Registry key and command-line name (``[a-z0-9_]+``).
        label: Name in tables and plots.
        description: One line for the results' summary.
        load_policy: Returns the agent's policy for a run folder and seed. Functions must
            be module-level (specs are pickled into worker processes). A loader of a
            pickled model (SB3) also takes ``trust_model=True``, the user's explicit
            opt-in for a model without a matching recorded SHA-256
            (``python -m baselines.failures --trust-model``); it is passed only then.
        train: Trains one run; None for fixed controllers (nothing to train).
        kind: What it is; presets give budgets per kind (or per name).
        default_budget: Env-step budget when a preset names none (learners only).
        seeded: Whether the seed changes the agent; a deterministic fixed controller is
            run once, with seed 0, whatever the seeds of the comparison.
        resumable: Its trainer continues an interrupted run (``TrainRequest.resume``).
        eval_env_kwargs: ``gym.make`` keyword arguments of its evaluation env (e.g. an
            ``observation_mode``); the episodes are the same held-out ones whatever they are.
        privileged: It sees more than ``[theta, d]`` (the ball's true bearing): a
            reference for what the observation allows, not a competitor.
        default_pretrain_budget: Env steps on its pre-training env (the kinematic twin)
            when a preset names none; 0: it does not pre-train.
    """

    name: str
    label: str
    description: str
    load_policy: PolicyLoader
    train: Trainer | None = None
    kind: AgentKind = "fixed"
    default_budget: int = 0
    seeded: bool = True
    resumable: bool = False
    eval_env_kwargs: Mapping[str, Any] = field(default_factory=dict)
    privileged: bool = False
    default_pretrain_budget: int = 0

    @property
    def is_learner(self) -> bool:
        """Whether the agent is trained."""
        return self.train is not None


def load_random_policy(run_dir: Path, seed: int) -> Policy:
    """A uniformly random command policy, its draws seeded by ``seed``."""
    del run_dir
    generator = np.random.default_rng(seed)

    def policy(observation: np.ndarray) -> int:
        del observation
        return int(generator.integers(N_COMMANDS))

    return policy


def load_handcrafted_policy(run_dir: Path, seed: int) -> Policy:
    """The paper's handcrafted fuzzy controller (:mod:`fuzzy_agent.handcrafted`)."""
    del run_dir, seed
    from fuzzy_agent.handcrafted import handcrafted_actor

    actor = handcrafted_actor()

    def policy(observation: np.ndarray) -> int:
        return actor.command(observation)

    return policy


def load_remembering_policy(run_dir: Path, seed: int) -> Policy:
    """The handcrafted controller with a memory input (:func:`fuzzy_agent.handcrafted.remembering_actor`).

    A policy with memory (:mod:`fuzzy_agent.memory`): every episode runner resets it.
    """
    del run_dir, seed
    from fuzzy_agent.handcrafted import remembering_actor
    from fuzzy_agent.policy import as_policy

    return as_policy(remembering_actor())


def load_bearing_policy(run_dir: Path, seed: int) -> Policy:
    """Privileged: steer by the ball's true bearing (:func:`envs.scripted.bearing_policy`)."""
    del run_dir, seed
    from envs.scripted import bearing_policy

    return bearing_policy


def load_search_oracle_policy(run_dir: Path, seed: int) -> Policy:
    """Privileged: the handcrafted controller told which way to search at the start."""
    from envs.scripted import with_search_oracle

    return with_search_oracle(load_handcrafted_policy(run_dir, seed))


def train_sb3(algo: str, request: TrainRequest) -> TrainOutcome:
    """Train SB3 ``algo`` with ``baselines/sb3/<algo>.yml`` (see :func:`baselines.sb3.training.train`).

    SB3 runs cannot resume; an interrupted one starts over. ``request.hyperparams``
    override the YAML's entries; the merged file is written to the run folder
    (``hyperparams.yml``) and trained from, so the run records what it used. The model
    trains on ``request.training_env`` (the task's MuJoCo env or its kinematic twin) with the YAML's
    settings; every held-out evaluation is on MuJoCo. No TensorBoard logs (the job's
    learning curve is the record; ``python -m baselines.train`` writes them).
    """
    from baselines.sb3.training import Args, train

    conf_file = None
    if request.hyperparams:
        # The YAML entry as written (its monitor_kwargs string stays a string).
        entry = yaml.safe_load(default_conf_file(algo).read_text())[ENV_ID]
        merged = {**entry, **request.hyperparams}
        conf_file = str(request.run_dir / SWEPT_HYPERPARAMS_FILE)
        request.run_dir.mkdir(parents=True, exist_ok=True)
        write_text_atomic(Path(conf_file), yaml.safe_dump({ENV_ID: merged}, sort_keys=True))
    result = train(
        Args(
            algo=algo,
            conf_file=conf_file,
            timesteps=request.budget,
            seed=request.seed,
            run_dir=str(request.run_dir),
            eval_freq=request.eval_freq,
            eval_schedule=request.eval_schedule,
            eval_episodes=request.eval_episodes,
            final_eval_episodes=0,
            tensorboard=False,
            verbose=request.verbose,
            train_env=request.train_env,
            pretrain_steps=request.pretrain_budget,  # its env: the YAML's pretrain_env
            # A suite's task trains there and pre-trains on that task's twin.
            env_id=request.env_id,
            pretrain_env=(
                task_variant(request.env_id).twin_id
                if request.pretrain_budget and request.env_id != ENV_ID
                else None
            ),
        )  # fmt: skip
    )
    # Validation episodes are env steps too (the fuzzy learner counts its own the same way).
    return TrainOutcome(env_steps=result.env_steps + result.validation_env_steps,
                        learning_curve=result.learning_curve_path,
                        pretrain_env_steps=result.pretrain_env_steps)  # fmt: skip


def load_sb3_policy(run_dir: Path, seed: int, *, trust_model: bool = False) -> Policy:
    """The deterministic policy of a finished :mod:`baselines.train` run folder.

    Args:
        run_dir: The run folder.
        seed: Unused (the model is what the run saved).
        trust_model: Load a model without a matching recorded SHA-256
            (:mod:`baselines.sb3.model_files`; only a file from a source you trust).
    """
    del seed
    from baselines.sb3.policy import load_policy

    return load_policy(run_dir, trust_model=trust_model)


MEMORY_WRAPPER = "envs.memory.MemoryObservation"
"""The ``env_wrapper`` entry of an SB3 agent trained on the memory observation (:mod:`envs.memory`)."""


def _wrapper_paths(spec: Any) -> list[str]:
    """The dotted paths of a hyperparameter file's ``env_wrapper`` (either RL Zoo form)."""
    entries = spec if isinstance(spec, list) else [] if spec is None else [spec]
    return [entry if isinstance(entry, str) else next(iter(entry), "") for entry in entries]


def sb3_agent(algo: str) -> AgentSpec:
    """The comparison agent of SB3 algorithm ``algo`` (an entry of ``ALGOS``).

    Its default budget is the ``n_timesteps`` of ``baselines/sb3/<algo>.yml``.
    """
    from baselines.sb3.hyperparams import load_hyperparams

    entry = ALGOS[algo]
    hyperparams = load_hyperparams(algo, ENV_ID)
    env_kwargs = dict(hyperparams.get("env_kwargs") or {})
    shows = env_kwargs.get("observation_mode", "state")
    seen = "fixed observation scaling" if shows == "state" else f"observation_mode={shows!r}"
    if MEMORY_WRAPPER in _wrapper_paths(hyperparams.get("env_wrapper")):
        seen = f"sighting memory ({MEMORY_WRAPPER}), " + seen
    if "Lstm" in str(hyperparams.get("policy", "")):
        seen = "an LSTM policy (its state carried over an episode), " + seen
    if hyperparams.get("pretrain_steps"):
        seen += (f", first {hyperparams['pretrain_steps']} env steps on "
                 f"{hyperparams['pretrain_env']}")  # fmt: skip
    return AgentSpec(
        name=algo,
        label=entry.label,
        description=f"{entry.package} {entry.label}, baselines/sb3/{algo}.yml, {seen}",
        load_policy=load_sb3_policy,
        train=partial(train_sb3, algo),
        kind="sb3",
        default_budget=int(hyperparams["n_timesteps"]),
        eval_env_kwargs=env_kwargs,
        default_pretrain_budget=int(hyperparams.get("pretrain_steps", 0)),
    )


FUZZY_GENERATION_CAP = 10_000
"""Generations allowed to fuzzy runs: high enough that the env-step budget always binds."""

FUZZY_ACTOR_FILE = "actor.json"
"""The best controller in a fuzzy run folder."""

_LEARNER_DIR = "learner"

_CHECKPOINT = "checkpoint.json"  # the learner's checkpoint: present once a generation ended

FUZZY_VALIDATION_COMMANDS = 30
"""Commands per validation episode assumed when reserving budget for the final validation
(a little above what a good controller needs, ~26); the env steps reported are the real ones."""


def fuzzy_config(settings: Mapping[str, Any], seed: int, budget: int) -> Any:
    """The :class:`~fuzzy_agent.learner.LearnerConfig` of a fuzzy job with an env-step budget.

    The budget covers training and the final validation (``final_candidates > 0``): the
    validation gets ``min(validation_episodes, max(5, budget // 1250))`` episodes and a
    reserve of ``final_candidates x episodes x`` :data:`FUZZY_VALIDATION_COMMANDS` env
    steps; training gets the rest. The population is ``settings["population"]`` if given
    (a sweep's), else the learner's default 10, fewer for small budgets: a generation
    starts only if its worst case (population x trials x 200 commands) fits the remaining
    budget, and ``training // (trials x 400)`` (3..10, above the 2 elites) leaves room for
    a few.

    Args:
        settings: LearnerConfig fields of the agent (e.g. ``fitness``, ``td_form``).
        seed: The run seed.
        budget: The job's env-step budget.
    """
    from fuzzy_agent.learner import LearnerConfig

    probe = LearnerConfig(**settings)
    episodes = min(probe.validation_episodes, max(5, budget // 1250))
    reserve = probe.final_candidates * episodes * FUZZY_VALIDATION_COMMANDS
    training = budget - reserve
    if training < 1:
        raise ValueError(
            f"a budget of {budget} env steps cannot hold the final validation's reserve of "
            f"{reserve} (final_candidates {probe.final_candidates} x {episodes} episodes x "
            f"{FUZZY_VALIDATION_COMMANDS}); raise the budget or set final_candidates=0"
        )
    population = settings.get("population") or max(3, min(10, training // (probe.trials * 400)))
    return replace(
        probe,
        generations=FUZZY_GENERATION_CAP,
        population=population,
        seed=seed,
        budget_steps=training,
        validation_episodes=episodes,
    )


def train_fuzzy_ahc(settings: Mapping[str, Any], request: TrainRequest) -> TrainOutcome:
    """Train the fuzzy AHC learner; its learning curve on the shared env-step grid.

    ``settings`` are :class:`fuzzy_agent.learner.LearnerConfig` fields (e.g. ``fitness``,
    ``td_form``, ``init``); the request gives the seed and budget, the population and the
    validation follow the budget (:func:`fuzzy_config`); ``request.hyperparams``
    (``LearnerConfig`` fields, e.g. ``population``, ``p_m``, ``trials``) override them.
    The env steps reported are training plus validation.

    With ``request.pretrain_budget`` the learner first trains that many env steps on the
    kinematic twin (:func:`fuzzy_agent.learner.train_with_pretraining`; generation 0 on
    MuJoCo is the twin's best actor and mutated copies); its steps are reported apart, and
    the curve starts with that actor at MuJoCo step 0.

    The learner evaluates nothing itself here; after every generation whose cumulative
    env steps pass the next scheduled point (:func:`baselines.harness.contract.eval_points`:
    every ``request.eval_freq`` steps, or doubling), the best controller so far is
    evaluated on the held-out protocol and the point is labelled with the last scheduled
    step it passed (generations end at varying step counts, so the grid makes seeds
    comparable; a point can be up to one generation late). The curve is written after
    every point, so a resumed run (the learner's checkpoint) keeps the points it had.

    The trials and the final validation run on ``request.training_env`` (the task's MuJoCo
    env or its kinematic twin, ``LearnerConfig.env_id``); the held-out points are on the
    task's MuJoCo env.
    An interrupted job
    whose curve or checkpoint cannot be continued (damaged, edited, of another run) starts
    over instead of failing.
    """
    from envs import KINEMATIC_ENV_ID
    from fuzzy_agent.learner import (
        PRETRAIN_DIR,
        CheckpointError,
        as_policy,
        load_policy,
        train,
        train_with_pretraining,
    )

    if request.pretrain_budget and request.train_env is not None:
        raise ValueError(
            f"this agent pre-trains on {request.env_id}'s twin and then trains on "
            f"{request.env_id}; train_env={request.train_env!r} would train on the twin "
            "twice (leave train_env unset, or use an agent without pre-training)"
        )
    config = replace(
        fuzzy_config({**settings, **request.hyperparams, "env_id": request.env_id},
                     request.seed, request.budget),
        env_id=request.training_env,
    )  # fmt: skip
    curve = request.run_dir / CURVE_FILE
    learner_dir = request.run_dir / _LEARNER_DIR
    rows: list[dict[str, Any]] = []
    resume = request.resume and (learner_dir / _CHECKPOINT).is_file()
    if resume:
        saved = _saved_curve(curve)
        resume = saved is not None
        rows = saved or []
    started = time.perf_counter() - (float(rows[-1]["wall_time_s"]) if rows else 0.0)
    schedule = request.eval_schedule

    def next_after(steps: int) -> int:
        return next_eval_point(steps, request.eval_freq, schedule)

    next_point = [next_after(int(rows[-1]["env_steps"])) if rows else next_after(0)]

    def add_point(point: int, policy: Policy) -> None:
        result = evaluate_policy(policy, n_episodes=request.eval_episodes, env_id=request.env_id)
        rows.append({"env_steps": point, "wall_time_s": round(time.perf_counter() - started, 3),
                     **result.summary(), "episodes": len(result.episodes)})  # fmt: skip
        write_csv_atomic(curve, rows, CURVE_FIELDS)
        if request.verbose:
            print(f"  fuzzy_ahc seed {request.seed}: {point} steps, held-out success "
                  f"{100 * result.success_rate:.0f} %", flush=True)  # fmt: skip

    def on_generation(row: dict[str, object], best: object) -> None:
        if request.pretrain_budget and not rows:  # the twin's actor, before any MuJoCo step
            add_point(0, load_policy(learner_dir / PRETRAIN_DIR / FUZZY_ACTOR_FILE))
        steps = int(row["env_steps"])  # type: ignore[call-overload]
        if steps < next_point[0]:
            return
        point = next_point[0]  # the last scheduled point the generation passed
        while next_after(point) <= steps:
            point = next_after(point)
        next_point[0] = next_after(point)
        add_point(point, as_policy(best))  # type: ignore[arg-type]

    def run(resume: bool) -> tuple[Any, int]:
        if not resume and learner_dir.exists():
            import shutil

            shutil.rmtree(learner_dir)
        if request.pretrain_budget:
            twin = (task_variant(request.env_id).twin_id if request.env_id != ENV_ID
                    else KINEMATIC_ENV_ID)  # fmt: skip
            both = train_with_pretraining(config, learner_dir, pretrain_env=twin,
                                          pretrain_steps=request.pretrain_budget, resume=resume,
                                          callback=on_generation)  # fmt: skip
            return both.outcome, both.pretrain_env_steps
        return train(config, learner_dir, resume=resume, callback=on_generation), 0

    try:
        outcome, pretrain_env_steps = run(resume)
    except CheckpointError:
        if not resume:
            raise
        # The interrupted run's checkpoint is not one this job can continue (refused
        # before anything was written): its files disagree, so the job starts over.
        rows.clear()
        started = time.perf_counter()
        next_point[0] = next_after(0)
        outcome, pretrain_env_steps = run(False)
    write_bytes_atomic(request.run_dir / FUZZY_ACTOR_FILE, outcome.best_actor_path.read_bytes())
    write_csv_atomic(curve, rows, CURVE_FIELDS)
    return TrainOutcome(env_steps=outcome.env_steps_with_validation, learning_curve=curve,
                        pretrain_env_steps=pretrain_env_steps)  # fmt: skip


def _saved_curve(curve: Path) -> list[dict[str, Any]] | None:
    """The rows of an interrupted fuzzy job's learning curve as written, or None if unusable.

    The file must be the curve this trainer writes (:data:`CURVE_FIELDS`, every value a
    number, whole env steps); the rows are kept as text, so the file is rewritten byte
    for byte. Anything else is a folder whose files disagree: the job starts over.
    """
    try:
        rows = read_csv(curve, CURVE_FIELDS)
        for row in rows:
            if set(row) != set(CURVE_FIELDS):
                return None
            int(row["env_steps"])
            for value in row.values():
                if value != "":
                    float(value)
    except (OSError, InvalidFileError, ValueError):
        return None
    return rows


def load_fuzzy_ahc_policy(run_dir: Path, seed: int) -> Policy:
    """The best controller of a finished fuzzy AHC run folder."""
    del seed
    from fuzzy_agent.learner import load_policy

    return load_policy(run_dir / FUZZY_ACTOR_FILE)


AGENTS: dict[str, AgentSpec] = {}
"""Registered agents by name, in the order tables and plots list them."""


def register_agent(spec: AgentSpec, *, replace: bool = False) -> AgentSpec:
    """Add ``spec`` to :data:`AGENTS`.

    Args:
        spec: The agent.
        replace: Allow replacing an agent of the same name.

    Returns:
        ``spec``.

    Raises:
        ValueError: If the name is taken (and not ``replace``) or not ``[a-z0-9_]+``.
    """
    if not spec.name or not all(c.isascii() and (c.isalnum() or c == "_") for c in spec.name):
        raise ValueError(f"agent names are [a-z0-9_]+, got {spec.name!r}")
    if spec.name != spec.name.lower():
        raise ValueError(f"agent names are lower case, got {spec.name!r}")
    if spec.name in AGENTS and not replace:
        raise ValueError(f"agent {spec.name!r} is already registered")
    AGENTS[spec.name] = spec
    return spec


def get_agent(name: str) -> AgentSpec:
    """The registered agent ``name``.

    Raises:
        KeyError: With the registered names if there is none.
    """
    if name not in AGENTS:
        raise KeyError(f"unknown agent {name!r}; registered: {', '.join(AGENTS)}")
    return AGENTS[name]


_FIXED = (
    AgentSpec("random", "Random", "uniformly random commands (a floor: what no learning gives)",
              load_random_policy),
    AgentSpec("handcrafted", "Handcrafted FLC",
              "the paper's handcrafted fuzzy controller (fuzzy_agent.handcrafted)",
              load_handcrafted_policy, seeded=False),
    AgentSpec("remembering", "Remembering FLC",
              "the handcrafted controller with a memory input, commands since the last "
              "sighting (fuzzy_agent.handcrafted.remembering_actor): after a full turn "
              "without the ball it walks on, arcing toward the side last seen",
              load_remembering_policy, seeded=False),
    AgentSpec("oracle_search", "Privileged: handcrafted + search oracle",
              "the handcrafted controller, told the ball's true side until it first sees it "
              "(envs.scripted.with_search_oracle): what the unobservable start costs",
              load_search_oracle_policy, seeded=False,
              eval_env_kwargs=dict(PRIVILEGED_ENV_KWARGS), privileged=True),
    AgentSpec("privileged_bearing", "Privileged: true bearing",
              "steers by the ball's true bearing (envs.scripted.bearing_policy): a "
              "reference for what full state allows",
              load_bearing_policy, seeded=False,
              eval_env_kwargs=dict(PRIVILEGED_ENV_KWARGS), privileged=True),
)  # fmt: skip

FUZZY_PRETRAIN_BUDGET = 50_000
"""Kinematic-twin env steps of ``fuzzy_ga_twin`` when a preset names none."""

# (name, label, description, LearnerConfig settings, default pre-training budget on the
# twin) of the fuzzy learner's variants.
_FUZZY: tuple[tuple[str, str, str, Mapping[str, Any], int], ...] = (
    ("fuzzy_ahc_paper", "Fuzzy AHC (paper)",
     "fuzzy actor-critic + GA as in the paper: fitness 1/TD error, roulette, 24 genes",
     PAPER_SETTINGS, 0),
    ("fuzzy_ga_speed", "Fuzzy GA, speed fitness",
     "GA over the actor's free breakpoints, fitness minus commands to the ball (the "
     "learner's defaults; its critic influences nothing, so it is a GA, not an AHC)",
     {}, 0),
    ("fuzzy_ga_twin", "Fuzzy GA, twin pre-trained",
     "the speed-fitness GA trained on the kinematic twin first "
     "(fuzzy_agent.learner.train_with_pretraining), then on MuJoCo from the twin's "
     "best actor",
     {}, FUZZY_PRETRAIN_BUDGET),
    ("fuzzy_ga_memory", "Fuzzy GA, remembering",
     "the speed-fitness GA over the remembering controller's breakpoints (rules "
     "fuzzy_agent.handcrafted.REMEMBERING_RULES, a memory input d_or_lost: the ball size, "
     "or minus the commands since the last sighting)",
     {"controller": "remembering"}, 0),
)  # fmt: skip


for _spec in _FIXED:
    register_agent(_spec)
for _name, _label, _description, _settings, _pretrain in _FUZZY:
    register_agent(
        AgentSpec(_name, _label, _description, load_fuzzy_ahc_policy,
                  train=partial(train_fuzzy_ahc, _settings), kind="fuzzy",
                  default_budget=50_000, resumable=True, default_pretrain_budget=_pretrain)
    )  # fmt: skip
for _algo in ALGOS:
    register_agent(sb3_agent(_algo))


_MOVED = {
    "check_training_seed": "baselines.harness.contract",
    "TRAINING_SEED_LIMIT": "baselines.harness.contract",
}
"""Names this module held before 0.2.0, and where they are now."""


def __getattr__(name: str) -> Any:
    if name in _MOVED:
        return warn_moved_name(__name__, name, _MOVED[name])
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
