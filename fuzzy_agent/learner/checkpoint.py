"""The training state between generations, and its checkpoint file (``checkpoint.json``).

The checkpoint holds everything the next generation depends on (the optimiser's
:meth:`~fuzzy_agent.optimizers.Optimizer.state_dict`, the critic, the archive, the
counters and the log rows), plus the config, the template actor and the initial
critic it belongs to, so a resumed run ends exactly like an uninterrupted one.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from envs.files import write_text_atomic
from fuzzy_agent import io as fio
from fuzzy_agent.actor import FuzzyActor
from fuzzy_agent.critic import FuzzyCritic
from fuzzy_agent.learner.archive import Archive
from fuzzy_agent.learner.config import LearnerConfig
from fuzzy_agent.optimizers import Optimizer, optimizer_from_state_dict
from fuzzy_agent.terms import FloatArray

CHECKPOINT_FORMAT = "fuzzy_agent.ahc_checkpoint"
CHECKPOINT_VERSION = 2
"""Version 2 stores the optimiser's state (version 1, the GA's population only, is not read)."""
RESUMABLE_FIELDS = frozenset({"generations", "budget_steps", "patience", "workers"})
"""Config fields that may change when a run is resumed (they do not change its course)."""
ADDED_FIELDS: Mapping[str, Any] = MappingProxyType(
    {
        "selection": "roulette",
        "tournament_size": 2,
        "encoding": "paper",
        "log_ball_size": False,
        "final_candidates": 0,
        "validation_episodes": 40,
    }
)
"""Config fields newer than checkpoint version 2, with the behaviour before each existed:
a checkpoint without one ran like that, so it is compared as that value (not as today's
default, which changed to the speed options on 2026-12-16)."""


class CheckpointError(ValueError):
    """A checkpoint is missing, corrupted or belongs to a different run."""


def _vector(x: FloatArray | None) -> list[float] | None:
    return None if x is None else [float(v) for v in x]


def _array(x: Any) -> FloatArray | None:
    return None if x is None else np.array(x, dtype=np.float64)


def _finite_or_none(value: float) -> float | None:
    return value if math.isfinite(value) else None


@dataclass
class TrainingState:
    """Everything a run carries from one generation to the next.

    Attributes:
        generation: Generations completed.
        optimizer: Proposes the next generation's genes.
        consequents: The critic snapshot the next generation starts from.
        archive: The best-controller archive.
        best_genes: The current best controller (None before generation 0 ends).
        best_fitness: Its archived mean fitness.
        best_evaluations: Its number of evaluations.
        initial_best_genes: Generation 0's fittest individual.
        record_fitness: Highest generation-best fitness so far (for ``patience``).
        stale: Generations since that record was set.
        env_steps: Env steps used.
        wall_time: Training seconds, summed over sessions.
        rows: The log rows.
        stop_reason: Why the run stopped (None while running).
    """

    generation: int
    optimizer: Optimizer
    consequents: FloatArray
    archive: Archive = field(default_factory=Archive)
    best_genes: FloatArray | None = None
    best_fitness: float = -math.inf
    best_evaluations: int = 0
    initial_best_genes: FloatArray | None = None
    record_fitness: float = -math.inf
    stale: int = 0
    env_steps: int = 0
    wall_time: float = 0.0
    rows: list[dict[str, Any]] = field(default_factory=list)
    stop_reason: str | None = None

    def to_dict(
        self, config: LearnerConfig, template: FuzzyActor, critic: FuzzyCritic
    ) -> dict[str, Any]:
        """The checkpoint's JSON content (``critic`` is the run's initial critic)."""
        return {
            "format": CHECKPOINT_FORMAT,
            "version": CHECKPOINT_VERSION,
            "config": config.to_dict(),
            "template": fio.to_dict(template),
            "initial_critic": fio.to_dict(critic),
            "generation": self.generation,
            "optimizer": self.optimizer.state_dict(),
            "consequents": _vector(self.consequents),
            "best_genes": _vector(self.best_genes),
            "best_fitness": _finite_or_none(self.best_fitness),
            "initial_best_genes": _vector(self.initial_best_genes),
            "archive": self.archive.entries,
            "best_evaluations": self.best_evaluations,
            "record_fitness": _finite_or_none(self.record_fitness),
            "env_steps": self.env_steps,
            "wall_time": self.wall_time,
            "stale": self.stale,
            "rows": self.rows,
            "stop_reason": self.stop_reason,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any], template: FuzzyActor) -> TrainingState:
        """Rebuild from :meth:`to_dict` output (raises KeyError/TypeError/ValueError)."""
        best = data["best_fitness"]
        record = data["record_fitness"]
        consequents = _array(data["consequents"])
        if consequents is None:
            raise ValueError("no critic consequents")
        return cls(
            generation=int(data["generation"]),
            optimizer=optimizer_from_state_dict(data["optimizer"], template),
            consequents=consequents,
            archive=Archive(list(data["archive"])),
            best_genes=_array(data["best_genes"]),
            best_fitness=-math.inf if best is None else float(best),
            best_evaluations=int(data["best_evaluations"]),
            initial_best_genes=_array(data["initial_best_genes"]),
            record_fitness=-math.inf if record is None else float(record),
            stale=int(data["stale"]),
            env_steps=int(data["env_steps"]),
            wall_time=float(data["wall_time"]),
            rows=list(data["rows"]),
            stop_reason=data["stop_reason"],
        )


def save_checkpoint(
    path: Path,
    state: TrainingState,
    config: LearnerConfig,
    template: FuzzyActor,
    critic: FuzzyCritic,
) -> None:
    """Write the checkpoint atomically (readers see the previous one or this one)."""
    write_text_atomic(path, json.dumps(state.to_dict(config, template, critic)) + "\n")


def _differing(saved: dict[str, Any], current: dict[str, Any], ignore: frozenset[str]) -> str:
    keys = sorted(k for k in set(saved) | set(current) if k not in ignore)
    return ", ".join(
        f"{k}: checkpoint {saved.get(k)!r} vs now {current.get(k)!r}"
        for k in keys
        if saved.get(k) != current.get(k)
    )


def load_checkpoint(
    path: Path, config: LearnerConfig, template: FuzzyActor, critic: FuzzyCritic
) -> TrainingState:
    """Read a checkpoint and check that it belongs to this run.

    Args:
        path: The ``checkpoint.json`` file.
        config: The config of the run being resumed.
        template: Its template actor.
        critic: Its initial critic.

    Returns:
        The training state to continue from.

    Raises:
        CheckpointError: If it is missing, unreadable or malformed, or its config differs
            in a field outside :data:`RESUMABLE_FIELDS`, or its template or initial
            critic differ.
    """
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise CheckpointError(f"cannot resume: no checkpoint at {path}") from None
    except (OSError, json.JSONDecodeError, UnicodeDecodeError) as error:
        raise CheckpointError(f"checkpoint {path} is corrupted (not valid JSON: {error})") from None
    if not isinstance(data, dict) or data.get("format") != CHECKPOINT_FORMAT:
        raise CheckpointError(f"{path} is not a {CHECKPOINT_FORMAT} checkpoint")
    if data.get("version") != CHECKPOINT_VERSION:
        raise CheckpointError(
            f"checkpoint {path} has version {data.get('version')!r}; this code reads "
            f"version {CHECKPOINT_VERSION}"
        )
    saved = data.get("config")
    if not isinstance(saved, dict):
        raise CheckpointError(f"checkpoint {path} has no config")
    saved = {**ADDED_FIELDS, **saved}
    details = _differing(saved, config.to_dict(), RESUMABLE_FIELDS)
    if details:
        raise CheckpointError(
            f"checkpoint {path} belongs to a different run ({details}); only "
            f"{sorted(RESUMABLE_FIELDS)} may change on resume"
        )
    for key, controller in (("template", template), ("initial_critic", critic)):
        if data.get(key) != fio.to_dict(controller):
            raise CheckpointError(
                f"checkpoint {path} belongs to a different run: its {key.replace('_', ' ')} "
                "differs from this one"
            )
    try:
        state = TrainingState.from_dict(data, template)
        genes = state.optimizer.ask()
        if genes.shape != (config.population, template.parameters.size):
            raise ValueError(f"population shape {genes.shape}")
        FuzzyCritic(critic.inputs, state.consequents)
    except (KeyError, TypeError, ValueError) as error:
        raise CheckpointError(f"checkpoint {path} is corrupted ({error!r})") from None
    return state
