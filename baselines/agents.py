"""The registry of agents that :mod:`baselines.compare` puts side by side.

An agent is an :class:`AgentSpec`: a name, how to train it for a seed and an env-step
budget into a folder (``None`` for fixed controllers), and how to load what that folder
holds as a policy ``[theta, d] -> command``. Every agent is then evaluated the same way,
by :func:`envs.evaluation.evaluate_policy` on the held-out seeds.

A trainer receives a :class:`TrainRequest` and returns a :class:`TrainOutcome`. Its
contract:

- write everything under ``request.run_dir`` (it may be deleted and rerun);
- train only on reset seeds below :data:`envs.evaluation.EVAL_SEED_BASE`;
- use at most ``request.budget`` env steps (commands), rounding up only to whole
  batches/rollouts, and report the number used;
- every ``request.eval_freq`` env steps, evaluate with
  ``evaluate_policy(policy, n_episodes=request.eval_episodes)`` and write a learning-curve
  CSV with at least the columns ``env_steps``, ``success_rate``, ``mean_return`` (see
  :data:`baselines.train.CURVE_FIELDS`), with a row at step 0 and one at the end;
- be deterministic for a given seed, single-threaded (``torch.set_num_threads(1)``).

The fuzzy actor-critic learner is registered twice at the end of this module: as in the
paper (fitness 1/TD error) and with the best measured alternative (return fitness).
"""

from __future__ import annotations

import hashlib
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from envs.evaluation import Policy

N_COMMANDS = 5
"""Size of the env's ``Discrete`` command space."""


@dataclass(frozen=True)
class TrainRequest:
    """What a trainer is asked to do.

    Attributes:
        seed: The run's seed (training env seeds derive from it, all < EVAL_SEED_BASE).
        budget: Training budget in env steps (commands).
        run_dir: Folder the trainer owns for this run.
        eval_freq: Env steps between periodic held-out evaluations.
        eval_episodes: Held-out episodes per periodic evaluation.
        verbose: 0 silent, 1 progress lines.
    """

    seed: int
    budget: int
    run_dir: Path
    eval_freq: int
    eval_episodes: int
    verbose: int = 1


@dataclass(frozen=True)
class TrainOutcome:
    """What a trainer produced.

    Attributes:
        env_steps: Env steps actually used for training.
        learning_curve: The learning-curve CSV (None if the trainer writes none).
    """

    env_steps: int
    learning_curve: Path | None


Trainer = Callable[[TrainRequest], TrainOutcome]
"""Train one agent as described by a :class:`TrainRequest`."""
PolicyLoader = Callable[[Path, int], Policy]
"""``(run_dir, seed) -> policy``: the agent's evaluation policy."""


@dataclass(frozen=True)
class AgentSpec:
    """One comparable agent.

    Attributes:
        name: Registry key and command-line name (``[a-z0-9_]+``).
        label: Name in tables and plots.
        description: One line for the results' summary.
        load_policy: Returns the agent's policy for a run folder and seed. Functions must
            be module-level (specs are pickled into worker processes).
        train: Trains one run; None for fixed controllers (nothing to train).
        default_budget: Env-step budget when a preset names none (learners only).
        seeded: Whether the seed changes the agent; a deterministic fixed controller is
            run once, with seed 0, whatever the seeds of the comparison.
        fingerprint: Returns a short digest of the agent's configuration (e.g. of its
            hyperparameter file); a stored result with another digest is rerun.
    """

    name: str
    label: str
    description: str
    load_policy: PolicyLoader
    train: Trainer | None = None
    default_budget: int = 0
    seeded: bool = True
    fingerprint: Callable[[], str] | None = None

    @property
    def is_learner(self) -> bool:
        """Whether the agent is trained."""
        return self.train is not None


# --- fixed controllers ---------------------------------------------------------------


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


# --- Stable-Baselines3 learners --------------------------------------------------------


def _train_sb3(algo: str, request: TrainRequest) -> TrainOutcome:
    from baselines.train import Args, train

    result = train(
        Args(
            algo=algo,
            timesteps=request.budget,
            seed=request.seed,
            run_dir=str(request.run_dir),
            eval_freq=request.eval_freq,
            eval_episodes=request.eval_episodes,
            final_eval_episodes=0,
            verbose=request.verbose,
        )
    )
    return TrainOutcome(env_steps=result.env_steps, learning_curve=result.learning_curve_path)


def train_dqn(request: TrainRequest) -> TrainOutcome:
    """Train SB3 DQN with ``baselines/dqn.yml`` (see :func:`baselines.train.train`)."""
    return _train_sb3("dqn", request)


def train_ppo(request: TrainRequest) -> TrainOutcome:
    """Train SB3 PPO with ``baselines/ppo.yml`` (see :func:`baselines.train.train`)."""
    return _train_sb3("ppo", request)


def _file_digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()[:12]


def dqn_fingerprint() -> str:
    """Digest of the shipped ``baselines/dqn.yml``."""
    from baselines.train import default_conf_file

    return _file_digest(default_conf_file("dqn"))


def ppo_fingerprint() -> str:
    """Digest of the shipped ``baselines/ppo.yml``."""
    from baselines.train import default_conf_file

    return _file_digest(default_conf_file("ppo"))


def load_sb3_policy(run_dir: Path, seed: int) -> Policy:
    """The deterministic policy of a finished :mod:`baselines.train` run folder."""
    del seed
    from baselines.train import load_policy

    return load_policy(run_dir)


# --- the registry ----------------------------------------------------------------------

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
        KeyError: With the registered and planned names if there is none.
    """
    if name in AGENTS:
        return AGENTS[name]
    if name in PLANNED_AGENTS:
        raise KeyError(f"agent {name!r} is not available yet: {PLANNED_AGENTS[name]}")
    raise KeyError(f"unknown agent {name!r}; registered: {', '.join(AGENTS)}")


register_agent(
    AgentSpec(
        name="random",
        label="Random",
        description="uniformly random commands (a floor: what no learning gives)",
        load_policy=load_random_policy,
    )
)
register_agent(
    AgentSpec(
        name="handcrafted",
        label="Handcrafted FLC",
        description="the paper's handcrafted fuzzy controller (fuzzy_agent.handcrafted)",
        load_policy=load_handcrafted_policy,
        seeded=False,
    )
)
register_agent(
    AgentSpec(
        name="dqn",
        label="DQN",
        description="SB3 DQN, baselines/dqn.yml, fixed observation scaling",
        load_policy=load_sb3_policy,
        train=train_dqn,
        default_budget=30_000,
        fingerprint=dqn_fingerprint,
    )
)
register_agent(
    AgentSpec(
        name="ppo",
        label="PPO",
        description="SB3 PPO, baselines/ppo.yml, fixed observation scaling",
        load_policy=load_sb3_policy,
        train=train_ppo,
        default_budget=30_000,
        fingerprint=ppo_fingerprint,
    )
)

# --- the fuzzy actor-critic + GA learner (fuzzy_agent.learner) -------------------------

FUZZY_GENERATION_CAP = 10_000
"""Generations allowed to fuzzy runs: high enough that the env-step budget always binds."""


def _train_fuzzy_ahc(request: TrainRequest, fitness: str, td_form: str) -> TrainOutcome:
    """Train the fuzzy AHC learner; its learning curve on the shared env-step grid.

    The learner evaluates nothing itself here; after every generation whose cumulative
    env steps pass the next multiple of ``request.eval_freq``, the best controller so far
    is evaluated on the held-out protocol and the point is labelled with that multiple
    (generations end at varying step counts, so the grid makes seeds comparable; a point
    can be up to one generation late).
    """
    from baselines.train import CURVE_FIELDS, write_csv_atomic
    from envs.evaluation import evaluate_policy
    from fuzzy_agent.learner import LearnerConfig, as_policy, train

    config = LearnerConfig(
        generations=FUZZY_GENERATION_CAP,
        population=fuzzy_population(request.budget),
        seed=request.seed,
        budget_steps=request.budget,
        fitness=fitness,  # type: ignore[arg-type]
        td_form=td_form,  # type: ignore[arg-type]
    )
    rows: list[dict[str, float]] = []
    started = time.perf_counter()
    next_point = [request.eval_freq]

    def on_generation(row: dict[str, object], best: object) -> None:
        steps = int(row["env_steps"])  # type: ignore[call-overload]
        if steps < next_point[0]:
            return
        point = request.eval_freq * (steps // request.eval_freq)
        next_point[0] = point + request.eval_freq
        result = evaluate_policy(as_policy(best), n_episodes=request.eval_episodes)  # type: ignore[arg-type]
        rows.append({"env_steps": point, "wall_time_s": time.perf_counter() - started,
                     **result.summary()})  # fmt: skip
        if request.verbose:
            print(f"  fuzzy_ahc seed {request.seed}: {point} steps, held-out success "
                  f"{100 * result.success_rate:.0f} %", flush=True)  # fmt: skip

    outcome = train(config, request.run_dir / "learner", callback=on_generation)
    (request.run_dir / FUZZY_ACTOR_FILE).write_bytes(outcome.best_actor_path.read_bytes())
    curve = request.run_dir / "learning_curve.csv"
    write_csv_atomic(curve, rows, CURVE_FIELDS)
    return TrainOutcome(env_steps=outcome.env_steps, learning_curve=curve)


FUZZY_ACTOR_FILE = "actor.json"


def fuzzy_population(budget: int) -> int:
    """Population for an env-step budget: the learner's default 10, fewer for tiny budgets.

    A generation starts only if its worst case (population x 2 trials x 200 commands)
    fits the remaining budget; ``budget // 1000`` (3..10, above the 2 elites) leaves room
    for a few.
    """
    return max(3, min(10, budget // 1000))


def train_fuzzy_ahc_paper(request: TrainRequest) -> TrainOutcome:
    """The paper's learner: fitness 1 / TD error, TD(lambda) as printed (equation 8)."""
    return _train_fuzzy_ahc(request, fitness="td", td_form="paper")


def train_fuzzy_ahc_best(request: TrainRequest) -> TrainOutcome:
    """The best measured alternative: return fitness (docs/learner.md), paper TD form."""
    return _train_fuzzy_ahc(request, fitness="return", td_form="paper")


def load_fuzzy_ahc_policy(run_dir: Path, seed: int) -> Policy:
    """The best controller of a finished fuzzy AHC run folder."""
    del seed
    from fuzzy_agent.learner import load_policy

    return load_policy(run_dir / FUZZY_ACTOR_FILE)


def fuzzy_fingerprint() -> str:
    """Digest of the learner's source: a changed learner reruns stored results."""
    from fuzzy_agent import learner

    return _file_digest(Path(learner.__file__))


register_agent(
    AgentSpec(
        name="fuzzy_ahc_paper",
        label="Fuzzy AHC (paper)",
        description="fuzzy actor-critic + GA as in the paper: fitness 1/TD error",
        load_policy=load_fuzzy_ahc_policy,
        train=train_fuzzy_ahc_paper,
        default_budget=50_000,
        fingerprint=fuzzy_fingerprint,
    )
)
register_agent(
    AgentSpec(
        name="fuzzy_ahc_best",
        label="Fuzzy AHC (return fitness)",
        description="fuzzy actor-critic + GA with the return fitness (the best alternative)",
        load_policy=load_fuzzy_ahc_policy,
        train=train_fuzzy_ahc_best,
        default_budget=50_000,
        fingerprint=fuzzy_fingerprint,
    )
)

PLANNED_AGENTS: dict[str, str] = {}
"""Agent slots reserved for agents not registered yet, with why (none at present)."""
