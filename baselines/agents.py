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

Where the fuzzy actor-critic learner plugs in: see the section "Fuzzy AHC learner" at the
end of this module.
"""

from __future__ import annotations

import hashlib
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

# --- Fuzzy AHC learner (issue 4): the place to wire it ----------------------------------
#
# When the fuzzy actor-critic / GA learner exists, add two specs here, e.g.
#
#     def train_fuzzy_ahc_paper(request: TrainRequest) -> TrainOutcome:
#         # call the learner's training API with request.seed and request.budget (env
#         # steps = commands), writing under request.run_dir; evaluate every
#         # request.eval_freq steps with envs.evaluation.evaluate_policy(actor.command,
#         # n_episodes=request.eval_episodes) and write the learning-curve CSV
#         # (baselines.train.write_csv_atomic(path, rows, baselines.train.CURVE_FIELDS)).
#         ...
#
#     def load_fuzzy_ahc(run_dir: Path, seed: int) -> Policy:
#         return fuzzy_agent.load_actor(run_dir / "actor.json").command
#
#     register_agent(AgentSpec(name="fuzzy_ahc_paper", label="Fuzzy AHC (paper)", ...,
#                              load_policy=load_fuzzy_ahc, train=train_fuzzy_ahc_paper,
#                              default_budget=...))
#
# then delete the name from PLANNED_AGENTS and add it to the presets' agent lists in
# baselines/compare.py (PRESETS). Nothing else changes: tables, plots and the
# "env steps to 90 %" figure pick up any registered learner.

PLANNED_AGENTS: dict[str, str] = {
    "fuzzy_ahc_paper": "the fuzzy actor-critic + GA learner as in the paper (issue 4)",
    "fuzzy_ahc_best": "the best alternative variant of the fuzzy actor-critic (issue 4)",
}
"""Agent slots reserved for the fuzzy AHC learner, with why they are not registered yet."""
