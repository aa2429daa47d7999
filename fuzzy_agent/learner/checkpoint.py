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

from aibo_common import spec
from aibo_common.files import write_text_atomic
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
        "env_id": spec.ENV_ID,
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


STOP_REASONS = (None, "generations", "budget", "patience")
"""Values of a checkpoint's ``stop_reason`` (None: the run was still going)."""


def _bad(name: str, wanted: str, value: Any) -> ValueError:
    shown = repr(value) if len(repr(value)) <= 60 else repr(value)[:57] + "..."
    return ValueError(f"field {name!r} must be {wanted}, got {shown}")


def _count(data: dict[str, Any], name: str, low: int = 0, high: int | None = None) -> int:
    value = data.get(name)
    if (
        isinstance(value, bool)
        or not isinstance(value, int)
        or value < low
        or (high is not None and value > high)
    ):
        span = f">= {low}" if high is None else f"in [{low}, {high}]"
        raise _bad(name, f"an integer {span}", value)
    return value


def _finite(name: str, value: Any, *, low: float | None = None, optional: bool = False) -> None:
    if value is None and optional:
        return
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if not ok or (low is not None and value < low):
        wanted = "a finite number" + (f" >= {low}" if low is not None else "")
        raise _bad(name, wanted + (" or null" if optional else ""), value)


def _numbers(name: str, value: Any, size: int, *, optional: bool = False) -> None:
    if value is None and optional:
        return
    if not isinstance(value, list) or len(value) != size:
        raise _bad(name, f"a list of {size} finite numbers", value)
    for k, item in enumerate(value):
        _finite(f"{name}[{k}]", item)


def check_fields(data: dict[str, Any], template: FuzzyActor, critic: FuzzyCritic) -> None:
    """Check every training-state field of a checkpoint's content (types, ranges, finiteness).

    The checks tie the fields together as :func:`~fuzzy_agent.learner.procedure.train`
    writes them: one log row per completed generation (numbered from 0), the optimiser
    at the same generation, a best controller once a generation has finished, gene
    vectors of the template's size and critic consequents of the critic's.

    Raises:
        ValueError: Naming the first bad field, what it must be and what it is.
    """
    generation = _count(data, "generation")
    _count(data, "env_steps")
    _count(data, "stale", high=generation)
    _count(data, "best_evaluations")
    _finite("wall_time", data.get("wall_time"), low=0.0)
    for name in ("best_fitness", "record_fitness"):
        _finite(name, data.get(name), optional=True)
    _numbers("consequents", data.get("consequents"), critic.consequents.size)
    for name in ("best_genes", "initial_best_genes"):
        if generation > 0 and data.get(name) is None:
            raise _bad(name, f"a gene vector after {generation} generation(s)", None)
        _numbers(name, data.get(name), template.parameters.size, optional=True)
    rows = data.get("rows")
    if not isinstance(rows, list) or len(rows) != generation:
        raise _bad("rows", f"a list of {generation} log rows (one per generation)", rows)
    for k, row in enumerate(rows):
        if not isinstance(row, dict) or row.get("generation") != k:
            raise _bad(f"rows[{k}]", f"a log row of generation {k}", row)
    archive = data.get("archive")
    if not isinstance(archive, list) or not all(isinstance(e, dict) for e in archive):
        raise _bad("archive", "a list of archive entries", archive)
    for k, entry in enumerate(archive):
        _numbers(f"archive[{k}].genes", entry.get("genes"), template.parameters.size)
        _finite(f"archive[{k}].sum", entry.get("sum"))
        _count(entry, "count", low=1)
    if data.get("stop_reason") not in STOP_REASONS:
        raise _bad("stop_reason", f"one of {list(STOP_REASONS)}", data.get("stop_reason"))
    optimizer = data.get("optimizer")
    if not isinstance(optimizer, dict) or optimizer.get("generation") != generation:
        shown = optimizer.get("generation") if isinstance(optimizer, dict) else optimizer
        raise _bad("optimizer.generation", f"the checkpoint's generation ({generation})", shown)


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
        CheckpointError: If it is missing, unreadable or malformed (a field of the wrong
            type, out of range or not finite: :func:`check_fields`), or its config differs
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
        check_fields(data, template, critic)
    except ValueError as error:
        raise CheckpointError(f"checkpoint {path} is corrupted: {error}") from None
    try:
        state = TrainingState.from_dict(data, template)
        genes = state.optimizer.ask()
        if genes.shape != (config.population, template.parameters.size):
            raise ValueError(f"population shape {genes.shape}")
        FuzzyCritic(critic.inputs, state.consequents)
    except (KeyError, TypeError, ValueError) as error:
        raise CheckpointError(f"checkpoint {path} is corrupted ({error!r})") from None
    return state
