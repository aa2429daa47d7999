"""The training state between generations, and its checkpoint file (``checkpoint.json``).

The checkpoint holds everything the next generation depends on (the optimiser's
:meth:`~fuzzy_agent.optimizers.Optimizer.state_dict`, the critic, the archive, the
counters and the log rows), plus the config, the template actor and the initial
critic it belongs to, so a resumed run ends exactly like an uninterrupted one.

**Integrity.** The file carries a checksum of its content
(:func:`aibo_common.reading.with_checksum`), and :func:`load_checkpoint` checks all of it
before a resume writes anything: every field's type and range (:func:`check_fields`),
then that the fields agree with each other and with the run (:func:`check_consistency`:
every gene vector a valid actor of the template, the counters those of the log rows,
the best controller the archive's, the optimiser the one this config builds), and last
the checksum, so an edited or spliced file is refused even when it looks consistent. A
checkpoint written before checksums existed (no ``checksum`` field) is still read, after
the same checks, with an :class:`UnverifiedCheckpointWarning`.
"""

from __future__ import annotations

import json
import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from aibo_common import spec
from aibo_common.files import write_text_atomic
from aibo_common.reading import (
    CHECKSUM_FIELD,
    InvalidFileError,
    is_finite,
    read_json,
    verify_checksum,
    with_checksum,
)
from fuzzy_agent import io as fio
from fuzzy_agent.actor import FuzzyActor
from fuzzy_agent.critic import FuzzyCritic
from fuzzy_agent.learner.archive import Archive
from fuzzy_agent.learner.config import MAX_TRIAL_COMMANDS, LearnerConfig, fitness_bounds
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
        "controller": "handcrafted",
    }
)
"""Config fields newer than checkpoint version 2, with the behaviour before each existed:
a checkpoint without one ran like that, so it is compared as that value (not as today's
default, which changed to the speed options on 2026-12-16)."""


LOG_FIELDS: tuple[str, ...] = (
    "generation",
    "best_fitness",
    "mean_fitness",
    "best_so_far_fitness",
    "best_so_far_evaluations",
    "success_rate",
    "mean_commands_to_ball",
    "env_steps",
    "wall_time",
    "eval_success_rate",
    "eval_mean_commands_to_ball",
)
"""Columns of ``log.csv`` (and keys of the checkpoint's log rows): per generation, the
fitness of its best and mean individual, the mean fitness of the best-so-far controller
and its number of evaluations (see :mod:`~fuzzy_agent.learner.archive`), success rate and
mean commands-to-ball of all its trials, cumulative env steps and wall time (s), and
(every ``eval_every`` generations, else empty) the best-so-far actor on the held-out
evaluation."""


class CheckpointError(ValueError):
    """A checkpoint is missing, corrupted or belongs to a different run."""


class UnverifiedCheckpointWarning(UserWarning):
    """A checkpoint without a checksum (written before they existed) was read unverified."""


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
    """Write the checkpoint atomically (readers see the previous one or this one), with its checksum."""
    content = with_checksum(state.to_dict(config, template, critic))
    write_text_atomic(path, json.dumps(content) + "\n")


def _differing(saved: dict[str, Any], current: dict[str, Any], ignore: frozenset[str]) -> str:
    keys = sorted(k for k in set(saved) | set(current) if k not in ignore)
    return ", ".join(
        f"{k}: checkpoint {saved.get(k)!r} vs now {current.get(k)!r}"
        for k in keys
        if saved.get(k) != current.get(k)
    )


STOP_REASONS = (None, "generations", "budget", "patience")
"""Values of a checkpoint's ``stop_reason`` (None: the run was still going)."""

STATE_FIELDS = (
    "generation", "optimizer", "consequents", "best_genes", "best_fitness",
    "initial_best_genes", "archive", "best_evaluations", "record_fitness", "env_steps",
    "wall_time", "stale", "rows", "stop_reason",
)  # fmt: skip
"""The training-state fields of a checkpoint (besides format, version, config, template,
initial critic and checksum)."""
_FILE_FIELDS = ("format", "version", "config", "template", "initial_critic", CHECKSUM_FIELD)


def _shown(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _bad(name: str, wanted: str, value: Any) -> ValueError:
    return ValueError(f"field {name!r} must be {wanted}, got {_shown(value)}")


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _count(
    data: dict[str, Any],
    key: str,
    low: int = 0,
    high: int | None = None,
    *,
    where: str = "",
) -> int:
    value: Any = data.get(key)
    if not _is_int(value) or value < low or (high is not None and value > high):
        span = f">= {low}" if high is None else f"in [{low}, {high}]"
        raise _bad(where + key, f"an integer {span}", value)
    return int(value)


def _finite(
    name: str,
    value: Any,
    *,
    low: float | None = None,
    high: float | None = None,
    optional: bool = False,
) -> None:
    if value is None and optional:
        return
    if (
        not is_finite(value)
        or (low is not None and value < low)
        or (high is not None and value > high)
    ):
        wanted = "a finite number"
        if low is not None and high is not None:
            wanted += f" in [{low:g}, {high:g}]"
        elif low is not None:
            wanted += f" >= {low}"
        raise _bad(name, wanted + (" or null" if optional else ""), value)


def _numbers(name: str, value: Any, size: int, *, optional: bool = False) -> None:
    if value is None and optional:
        return
    if not isinstance(value, list) or len(value) != size:
        raise _bad(name, f"a list of {size} finite numbers" + (" or null" if optional else ""),
                   value)  # fmt: skip
    for k, item in enumerate(value):
        _finite(f"{name}[{k}]", item)


def _keys(name: str, value: dict[str, Any], wanted: Sequence[str]) -> None:
    missing = [key for key in wanted if key not in value]
    extra = sorted(key for key in value if key not in wanted)
    if missing:
        raise ValueError(f"field {(name + '.' if name else '') + missing[0]!r} is missing")
    if extra:
        raise ValueError(
            f"field {(name + '.' if name else '') + extra[0]!r} is not a field of a checkpoint"
            + (f" {name}" if name else "")
        )


def check_fields(data: dict[str, Any], template: FuzzyActor, critic: FuzzyCritic) -> None:
    """Check every training-state field of a checkpoint's content (types, ranges, finiteness).

    The checks tie the fields together as :func:`~fuzzy_agent.learner.procedure.train`
    writes them: one log row per completed generation (numbered from 0), the optimiser
    at the same generation, a best controller once a generation has finished, gene
    vectors of the template's size and critic consequents of the critic's.

    Raises:
        ValueError: Naming the first bad field, what it must be and what it is.
    """
    _keys("", {k: v for k, v in data.items() if k not in _FILE_FIELDS}, STATE_FIELDS)
    generation = _count(data, "generation")
    _count(data, "env_steps")
    _count(data, "stale", high=generation)
    _count(data, "best_evaluations", high=generation)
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
        _keys(f"rows[{k}]", row, LOG_FIELDS)
    archive = data.get("archive")
    if not isinstance(archive, list) or not all(isinstance(e, dict) for e in archive):
        raise _bad("archive", "a list of archive entries", archive)
    for k, entry in enumerate(archive):
        _keys(f"archive[{k}]", entry, ("genes", "sum", "count"))
        _numbers(f"archive[{k}].genes", entry.get("genes"), template.parameters.size)
        _finite(f"archive[{k}].sum", entry.get("sum"))
        _count(entry, "count", low=1, where=f"archive[{k}].")
    if data.get("stop_reason") not in STOP_REASONS:
        raise _bad("stop_reason", f"one of {list(STOP_REASONS)}", data.get("stop_reason"))
    optimizer = data.get("optimizer")
    if not isinstance(optimizer, dict) or optimizer.get("generation") != generation:
        shown = optimizer.get("generation") if isinstance(optimizer, dict) else optimizer
        raise _bad("optimizer.generation", f"the checkpoint's generation ({generation})", shown)
    _keys("optimizer", optimizer, ("kind", "seed", "generation", "settings", "progress"))


def _check_actor(name: str, genes: list[float] | None, template: FuzzyActor) -> None:
    if genes is None:
        return
    try:
        template.with_parameters(genes)
    except ValueError as error:
        raise ValueError(f"field {name!r} is not a valid actor of the template: {error}") from None


def _check_row(k: int, row: dict[str, Any], config: LearnerConfig, steps_before: int) -> None:
    low, high = fitness_bounds(config.fitness)
    for name in ("best_fitness", "mean_fitness", "best_so_far_fitness"):
        _finite(f"rows[{k}].{name}", row[name], low=low, high=high)
    if row["mean_fitness"] > row["best_fitness"] + 1e-9 * max(1.0, abs(row["best_fitness"])):
        raise _bad(f"rows[{k}].mean_fitness", f"<= its best_fitness {row['best_fitness']!r}",
                   row["mean_fitness"])  # fmt: skip
    _count(row, "best_so_far_evaluations", low=1, high=k + 1, where=f"rows[{k}].")
    _finite(f"rows[{k}].success_rate", row["success_rate"], low=0.0, high=1.0)
    commands = (1.0, float(MAX_TRIAL_COMMANDS))
    _finite(f"rows[{k}].mean_commands_to_ball", row["mean_commands_to_ball"], low=commands[0],
            high=commands[1], optional=True)  # fmt: skip
    if (row["mean_commands_to_ball"] is None) != (row["success_rate"] == 0):
        raise _bad(f"rows[{k}].mean_commands_to_ball",
                   "null exactly when the generation's success_rate is 0",
                   row["mean_commands_to_ball"])  # fmt: skip
    trials = config.population * config.trials
    _count(row, "env_steps", low=steps_before + trials,
           high=steps_before + trials * MAX_TRIAL_COMMANDS, where=f"rows[{k}].")  # fmt: skip
    _finite(f"rows[{k}].wall_time", row["wall_time"], low=0.0)
    _finite(f"rows[{k}].eval_success_rate", row["eval_success_rate"], low=0.0, high=1.0,
            optional=True)  # fmt: skip
    _finite(f"rows[{k}].eval_mean_commands_to_ball", row["eval_mean_commands_to_ball"],
            low=commands[0], high=commands[1], optional=True)  # fmt: skip
    if row["eval_success_rate"] is None and row["eval_mean_commands_to_ball"] is not None:
        raise _bad(f"rows[{k}].eval_mean_commands_to_ball", "null without an eval_success_rate",
                   row["eval_mean_commands_to_ball"])  # fmt: skip


def _json_form(value: Any) -> Any:
    """``value`` as it reads back from JSON (tuples become lists, ...)."""
    return json.loads(json.dumps(value))


def _check_optimizer(
    data: dict[str, Any], config: LearnerConfig, initial: Optimizer | None, generation: int
) -> None:
    saved = data["optimizer"]
    if saved["kind"] != config.optimizer:
        raise _bad("optimizer.kind", f"the config's optimizer {config.optimizer!r}", saved["kind"])
    if initial is not None:
        fresh = _json_form(initial.state_dict())
        # A checkpoint from before a setting existed lacks it (the config's ADDED_FIELDS
        # says what such runs used); every setting it has must be the config's.
        settings = saved["settings"]
        older = isinstance(settings, dict) and isinstance(fresh["settings"], dict)
        if older and set(settings) <= set(fresh["settings"]):
            fresh = {**fresh, "settings": {k: fresh["settings"][k] for k in settings}}
        for key in ("seed", "settings"):
            if saved[key] != fresh[key]:
                raise ValueError(
                    f"field 'optimizer.{key}' is not that of the optimiser this config builds "
                    f"(seed {config.seed}, init {config.init!r}, its settings)"
                )
    progress = saved["progress"]
    if not isinstance(progress, dict):
        raise _bad("optimizer.progress", "an object", progress)
    if config.optimizer == "cmaes":
        told = progress.get("told")
        if not isinstance(told, list) or len(told) != generation:
            raise _bad("optimizer.progress.told", f"a list of {generation} fitness lists", told)
        for g, fitness in enumerate(told):
            _numbers(f"optimizer.progress.told[{g}]", fitness, config.population)
            row = data["rows"][g]
            if (max(fitness), float(np.mean(fitness))) != (row["best_fitness"],
                                                           row["mean_fitness"]):  # fmt: skip
                raise ValueError(
                    f"field 'optimizer.progress.told[{g}]' disagrees with the log row of "
                    f"generation {g} (its best and mean fitness)"
                )
        if not isinstance(progress.get("cma_version"), str):
            raise _bad("optimizer.progress.cma_version", "a version string",
                       progress.get("cma_version"))  # fmt: skip
    else:
        population = progress.get("population")
        if not isinstance(population, list) or len(population) != config.population:
            raise _bad("optimizer.progress.population",
                       f"a list of {config.population} gene vectors", population)  # fmt: skip
        size = len(population[0]) if isinstance(population[0], list) else 0
        if initial is not None:
            size = len(initial.state_dict()["progress"]["population"][0])
        for i, genes in enumerate(population):
            _numbers(f"optimizer.progress.population[{i}]", genes, size)


def check_consistency(
    data: dict[str, Any],
    config: LearnerConfig,
    template: FuzzyActor,
    initial_optimizer: Optimizer | None = None,
) -> None:
    """Check that a checkpoint's fields (already :func:`check_fields`) agree with each other.

    - every gene vector (best, generation 0's best, the archive's) is a valid actor of the
      template (its inputs partitions);
    - the log rows are possible for the config (fitness in its kind's range,
      :func:`~fuzzy_agent.learner.config.fitness_bounds`; rates in [0, 1]; commands in
      [1, 200]; each generation's env steps between one and 200 commands per trial; wall
      times non-decreasing) and the counters are theirs: ``env_steps`` and ``wall_time``
      those of the last row, ``record_fitness`` and ``stale`` what the rows' best fitness
      give, ``best_fitness`` and ``best_evaluations`` the last row's best so far;
    - the best controller and generation 0's best are archived; the best one's mean and
      count are ``best_fitness`` and ``best_evaluations``; archive entries are distinct,
      evaluated at most once per generation, with a mean in the fitness range;
    - the optimiser is the config's (kind; with ``initial_optimizer``, the optimiser this
      config builds at generation 0, its seed and settings), with a progress of the
      config's population (CMA-ES: the fitness it was told are the log rows').

    Raises:
        ValueError: Naming the first field that disagrees and with what.
    """
    generation = data["generation"]
    rows = data["rows"]
    steps, wall = 0, 0.0
    for k, row in enumerate(rows):
        _check_row(k, row, config, steps)
        if row["wall_time"] < wall:
            raise _bad(f"rows[{k}].wall_time", f">= the previous row's {wall!r}", row["wall_time"])
        steps, wall = row["env_steps"], row["wall_time"]
    if data["env_steps"] != steps:
        raise _bad("env_steps", f"the last log row's env_steps ({steps})", data["env_steps"])
    if rows and data["wall_time"] != wall:
        raise _bad("wall_time", f"the last log row's wall_time ({wall!r})", data["wall_time"])
    record, stale = None, 0
    for row in rows:
        if record is None or row["best_fitness"] > record:
            record, stale = row["best_fitness"], 0
        else:
            stale += 1
    if data["record_fitness"] != record:
        raise _bad("record_fitness", f"the highest best_fitness of the log rows ({record!r})",
                   data["record_fitness"])  # fmt: skip
    if data["stale"] != stale:
        raise _bad("stale", f"the generations since the log rows' record ({stale})",
                   data["stale"])  # fmt: skip
    last = rows[-1] if rows else {"best_so_far_fitness": None, "best_so_far_evaluations": 0}
    if data["best_fitness"] != last["best_so_far_fitness"]:
        raise _bad("best_fitness", f"the last log row's best_so_far_fitness "
                   f"({last['best_so_far_fitness']!r})", data["best_fitness"])  # fmt: skip
    if data["best_evaluations"] != last["best_so_far_evaluations"]:
        raise _bad("best_evaluations", f"the last log row's best_so_far_evaluations "
                   f"({last['best_so_far_evaluations']})", data["best_evaluations"])  # fmt: skip
    for name in ("best_genes", "initial_best_genes"):
        _check_actor(name, data[name], template)
    low, high = fitness_bounds(config.fitness)
    seen: dict[tuple[float, ...], int] = {}
    evaluations = 0
    for k, entry in enumerate(data["archive"]):
        key = tuple(entry["genes"])
        if key in seen:
            raise ValueError(f"field 'archive[{k}].genes' repeats archive[{seen[key]}]")
        seen[key] = k
        _check_actor(f"archive[{k}].genes", entry["genes"], template)
        if entry["count"] > generation:
            raise _bad(f"archive[{k}].count", f"at most the {generation} generation(s) run",
                       entry["count"])  # fmt: skip
        mean = entry["sum"] / entry["count"]
        if not low <= mean <= high:
            raise _bad(f"archive[{k}].sum", f"count x a fitness in [{low:g}, {high:g}] "
                       f"(count {entry['count']})", entry["sum"])  # fmt: skip
        evaluations += entry["count"]
    if not generation <= evaluations <= generation * config.population:
        raise _bad("archive", f"between {generation} and {generation * config.population} "
                   f"evaluations in all for {generation} generation(s)", evaluations)  # fmt: skip
    if data["best_genes"] is not None:
        best = seen.get(tuple(data["best_genes"]))
        if best is None:
            raise ValueError("field 'best_genes' is not in the archive")
        entry = data["archive"][best]
        if (entry["sum"] / entry["count"], entry["count"]) != (
            data["best_fitness"],
            data["best_evaluations"],
        ):
            raise ValueError(
                f"field 'best_fitness' must be the archived mean of best_genes "
                f"(archive[{best}]: {entry['sum'] / entry['count']!r} over {entry['count']}), "
                f"got {data['best_fitness']!r} over {data['best_evaluations']}"
            )
    if data["initial_best_genes"] is not None and tuple(data["initial_best_genes"]) not in seen:
        raise ValueError("field 'initial_best_genes' is not in the archive")
    _check_optimizer(data, config, initial_optimizer, generation)


def _warn_unverified(path: Path) -> None:
    warnings.warn(
        f"checkpoint {path} has no checksum (written before checksums existed): its "
        "fields were checked, but an edit that keeps them consistent cannot be detected",
        UnverifiedCheckpointWarning,
        stacklevel=3,
    )


def load_checkpoint(
    path: Path,
    config: LearnerConfig,
    template: FuzzyActor,
    critic: FuzzyCritic,
    *,
    initial_optimizer: Optimizer | None = None,
) -> TrainingState:
    """Read a checkpoint and check all of it (module docstring) before anything uses it.

    Args:
        path: The ``checkpoint.json`` file.
        config: The config of the run being resumed.
        template: Its template actor.
        critic: Its initial critic.
        initial_optimizer: The optimiser this config builds at generation 0
            (:func:`~fuzzy_agent.learner.procedure.make_optimizer`); the checkpoint's
            must have its seed and settings (not checked if None).

    Returns:
        The training state to continue from.

    Raises:
        CheckpointError: If it is missing, unreadable or malformed (not a regular file,
            not strict JSON, a field of the wrong type, out of range or not finite:
            :func:`check_fields`), if its fields disagree (:func:`check_consistency`), if
            its checksum does not match its content, or if its config differs in a field
            outside :data:`RESUMABLE_FIELDS`, or its template or initial critic differ.
            The message names the file and the field.
    """
    try:
        data = read_json(path)
    except FileNotFoundError:
        raise CheckpointError(f"cannot resume: no checkpoint at {path}") from None
    except InvalidFileError as error:
        raise CheckpointError(f"checkpoint {path} is corrupted: the file {error.problem}") from None
    if not isinstance(data, dict) or data.get("format") != CHECKPOINT_FORMAT:
        raise CheckpointError(f"{path} is not a {CHECKPOINT_FORMAT} checkpoint")
    if data.get("version") != CHECKPOINT_VERSION:
        raise CheckpointError(
            f"checkpoint {path} has version {_shown(data.get('version'))}; this code reads "
            f"version {CHECKPOINT_VERSION}"
        )
    saved = data.get("config")
    if not isinstance(saved, dict):
        raise CheckpointError(f"checkpoint {path} has no config")
    saved = {**ADDED_FIELDS, **saved}
    details = _differing(saved, config.to_dict(), RESUMABLE_FIELDS)
    if details:
        raise CheckpointError(
            f"checkpoint {path} belongs to a different run ({details[:300]}); only "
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
        check_consistency(data, config, template, initial_optimizer)
        verified = verify_checksum(data, path, required=False)
    except InvalidFileError as error:  # the checksum
        raise CheckpointError(
            f"checkpoint {path} is corrupted: field {error.field!r} {error.problem}"
        ) from None
    except ValueError as error:
        raise CheckpointError(f"checkpoint {path} is corrupted: {error}") from None
    try:
        state = TrainingState.from_dict(data, template)
        genes = state.optimizer.ask()
        if genes.shape != (config.population, template.parameters.size):
            raise ValueError(f"population shape {genes.shape}")
        for row in genes:
            template.with_parameters(row)
        FuzzyCritic(critic.inputs, state.consequents)
    except (KeyError, TypeError, ValueError, OverflowError) as error:
        raise CheckpointError(
            f"checkpoint {path} is corrupted: field 'optimizer' does not restore ({error})"
        ) from None
    if not verified:
        _warn_unverified(path)
    return state
