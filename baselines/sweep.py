"""Hyperparameter sweeps: a YAML sweep file run on the harness, locally or on Ray Tune with ASHA.

Usage::

    python -m baselines.sweep examples/sweeps/ppo_lr.yml --output-dir results/sweeps/ppo_lr
    python -m baselines.sweep examples/sweeps/ppo_lr.yml --backend ray --workers 2

A sweep file (:class:`SweepSpec`) names agents, seeds, a budget, the learning-curve
evaluation and, per agent, the hyperparameters to search: a list of values (grid search:
every combination) or a distribution (random search, ``samples`` draws from
``random_seed``)::

    name: ppo_lr
    agents: [ppo]
    seeds: [0]
    budget: 4096              # env steps per run
    eval_freq: 1024           # the held-out learning curve ASHA reads
    eval_episodes: 5
    final_eval_episodes: 20
    metric: mean_return       # success_rate, mean_return (max) or mean_commands_to_ball (min)
    search: grid              # or random
    params:
      ppo: {learning_rate: [0.0001, 0.0003, 0.001], n_steps: [128, 256]}
    asha: {grace_period: 2048, reduction_factor: 2}

Distributions for ``search: random``: ``{loguniform: [low, high]}``, ``{uniform: [low,
high]}``, ``{randint: [low, high]}`` (high excluded) or ``{choice: [a, b, ...]}``. SB3
agents take constructor arguments of ``baselines/sb3/<algo>.yml`` (``learning_rate``,
``n_steps``, ``exploration_fraction``, ...); the fuzzy learners take
:class:`~fuzzy_agent.learner.LearnerConfig` fields (``population``, ``p_m``,
``sigma_fraction``, ``trials``, ...).

The configurations are drawn here, once, so both backends run the same ones. Each
(configuration, seed) is one job of :mod:`baselines.harness.jobs` (folder
``runs/{env}__{agent}__c{k}__{seed}/``, the cache rule, :mod:`baselines.compare`'s
runner with the configuration as ``hyperparams``), so a sweep writes the per-run outputs
of a comparison. The backends:

- ``local``: every job runs to the end on :class:`~baselines.harness.local.LocalBackend`.
- ``ray``: every job is a Ray Tune trial; a trial reports each new learning-curve point
  (``env_steps``, the metric), and ASHA (:class:`ray.tune.schedulers.ASHAScheduler`,
  ``time_attr="env_steps"``) stops the trials whose curve falls behind at its rungs.
  A stopped job has its curve but no final evaluation.

Then :func:`write_ranking` ranks the configurations: the finished ones by the mean over
seeds of the metric of their final held-out evaluation, then those stopped early by their
last learning-curve point; ``ranking.csv`` and ``ranking.md`` in the output folder, plus
the harness's report (``summary.md``, ...) over the finished jobs.
"""

from __future__ import annotations

import itertools
import math
import os
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import tyro
import yaml

from aibo_common.deprecation import warn_moved_name
from aibo_common.files import write_csv_atomic, write_text_atomic
from aibo_common.ray_cluster import require_ray
from aibo_common.spec import ENV_ID, MAX_EPISODE_STEPS
from baselines.agents import get_agent
from baselines.compare import run_agent_job
from baselines.harness.cli import fail, parse
from baselines.harness.contract import check_training_seed, read_curve
from baselines.harness.jobs import (
    Job,
    job_dir,
    job_fingerprint,
    load_finished,
)
from baselines.harness.local import Backend
from baselines.harness.ray_backend import BackendKind, RayBackend, RayOptions, make_backend
from baselines.harness.run import run_jobs
from baselines.harness.tune import AshaSettings, run_tune

METRICS: dict[str, Literal["max", "min"]] = {
    "success_rate": "max",
    "mean_return": "max",
    "mean_commands_to_ball": "min",
}
"""Metrics a sweep can rank by (learning-curve and final-evaluation columns) and their mode."""

DISTRIBUTIONS: tuple[str, ...] = ("loguniform", "uniform", "randint", "choice")
"""The distributions of ``search: random``."""

RANKING_FIELDS: tuple[str, ...] = (
    "rank", "config", "agent", "params", "status", "seeds", "env_steps", "metric",
)  # fmt: skip
"""Columns of ``ranking.csv``."""

RESERVED_PARAMS: tuple[str, ...] = ("seed", "budget_steps", "n_timesteps", "generations")
"""Hyperparameters a sweep sets itself (from ``seeds`` and ``budget``), so none may be swept."""


@dataclass(frozen=True)
class SweepSpec:
    """A sweep file (see the module docstring).

    Attributes:
        name: The sweep's name (Tune's experiment name).
        agents: Agent names of :data:`baselines.agents.AGENTS` (learners).
        seeds: Training seeds of every configuration.
        budget: Env-step budget of every run.
        eval_freq: Env steps between learning-curve evaluations.
        eval_episodes: Held-out episodes per learning-curve point.
        final_eval_episodes: Held-out episodes of each run's final evaluation.
        metric: What configurations are ranked (and ASHA stops) by: a key of :data:`METRICS`.
        search: ``"grid"`` (every combination of the listed values) or ``"random"``.
        samples: Configurations per agent drawn by random search.
        random_seed: Seed of the random search's draws.
        params: Per agent, its hyperparameters: value lists (grid) or distributions.
        asha: Early stopping on Ray.
    """

    name: str
    agents: tuple[str, ...]
    seeds: tuple[int, ...] = (0,)
    budget: int = 10_000
    eval_freq: int = 1000
    eval_episodes: int = 10
    final_eval_episodes: int = 50
    metric: str = "mean_return"
    search: Literal["grid", "random"] = "grid"
    samples: int = 4
    random_seed: int = 0
    params: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    asha: AshaSettings = field(default_factory=AshaSettings)

    def __post_init__(self) -> None:
        if not self.agents:
            raise ValueError("a sweep needs at least one agent")
        for name in self.agents:
            if not get_agent(name).is_learner:
                raise ValueError(f"agent {name!r} is a fixed controller: nothing to sweep")
        unknown = sorted(set(self.params) - set(self.agents))
        if unknown:
            raise ValueError(f"params name agents {unknown} that are not in agents {self.agents}")
        for seed in self.seeds:
            check_training_seed(seed)
        for key in ("budget", "eval_freq", "eval_episodes", "final_eval_episodes", "samples"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{key} must be an integer >= 1, got {value!r}")
        if self.metric not in METRICS:
            raise ValueError(f"metric must be one of {sorted(METRICS)}, got {self.metric!r}")
        if self.search not in ("grid", "random"):
            raise ValueError(f"search must be 'grid' or 'random', got {self.search!r}")
        for agent, space in self.params.items():
            for key, domain in space.items():
                if key in RESERVED_PARAMS:
                    raise ValueError(
                        f"params.{agent}.{key}: set by the sweep's seeds and budget, not swept"
                    )
                _check_domain(self.search, f"params.{agent}.{key}", domain)

    @property
    def mode(self) -> Literal["max", "min"]:
        """Whether a higher or a lower metric is better."""
        return METRICS[self.metric]


def _check_domain(search: str, where: str, domain: Any) -> None:
    if search == "grid":
        if not isinstance(domain, list) or not domain:
            raise ValueError(
                f"{where}: grid search needs a non-empty list of values, got {domain!r}"
            )
        return
    if isinstance(domain, list):
        return  # a list in random search: a uniform choice
    if not (isinstance(domain, dict) and len(domain) == 1 and next(iter(domain)) in DISTRIBUTIONS):
        raise ValueError(
            f"{where}: random search needs a list or one of {{{', '.join(DISTRIBUTIONS)}: ...}}, "
            f"got {domain!r}"
        )
    kind, values = next(iter(domain.items()))
    if kind != "choice" and not (isinstance(values, list) and len(values) == 2):
        raise ValueError(f"{where}: {kind} needs [low, high], got {values!r}")


def load_sweep(path: str | Path) -> SweepSpec:
    """Read a sweep file.

    Raises:
        FileNotFoundError: If there is no such file.
        ValueError: For unknown keys or bad values (naming them).
    """
    source = Path(path)
    if not source.is_file():
        raise FileNotFoundError(f"sweep file not found: {source}")
    content = yaml.safe_load(source.read_text()) or {}
    if not isinstance(content, dict):
        raise ValueError(f"{source}: a sweep file is a mapping, got {type(content).__name__}")
    allowed = {f.name for f in fields(SweepSpec)}
    unknown = sorted(set(content) - allowed)
    if unknown:
        raise ValueError(f"{source}: unknown keys {unknown}; allowed: {sorted(allowed)}")
    entry = dict(content)
    entry.setdefault("name", source.stem)
    try:
        asha = AshaSettings(**(entry.pop("asha", None) or {}))
        return SweepSpec(
            agents=tuple(entry.pop("agents", ())),
            seeds=tuple(entry.pop("seeds", (0,))),
            asha=asha,
            **entry,
        )
    except (TypeError, KeyError) as error:
        raise ValueError(f"{source}: {error}") from error


def _draw(domain: Any, rng: np.random.Generator) -> Any:
    if isinstance(domain, list):
        return domain[int(rng.integers(len(domain)))]
    kind, values = next(iter(domain.items()))
    if kind == "choice":
        return values[int(rng.integers(len(values)))]
    low, high = values
    if kind == "randint":
        return int(rng.integers(low, high))
    if kind == "uniform":
        return float(rng.uniform(low, high))
    return float(math.exp(rng.uniform(math.log(low), math.log(high))))


def configurations(spec: SweepSpec) -> list[tuple[str, dict[str, Any]]]:
    """The sweep's ``(agent, hyperparams)`` configurations, in a fixed order.

    Grid: every combination of the listed values (an agent without params: one
    configuration, its defaults). Random: ``samples`` draws per agent from
    ``random_seed``.
    """
    rng = np.random.default_rng(spec.random_seed)
    found: list[tuple[str, dict[str, Any]]] = []
    for agent in spec.agents:
        space = dict(spec.params.get(agent, {}))
        if spec.search == "grid":
            for values in itertools.product(*space.values()):
                found.append((agent, dict(zip(space, values, strict=True))))
        else:
            for _ in range(spec.samples if space else 1):
                found.append((agent, {key: _draw(d, rng) for key, d in space.items()}))
    return found


def _params_text(params: Mapping[str, Any]) -> str:
    return ", ".join(f"{key}={value:.4g}" if isinstance(value, float) else f"{key}={value}"
                     for key, value in params.items()) or "defaults"  # fmt: skip


def make_jobs(spec: SweepSpec) -> list[Job]:
    """The sweep's jobs: one per (configuration, seed).

    A job's group is ``{agent}__c{k}``; its runner :func:`baselines.compare.run_agent_job`
    gets the configuration as ``hyperparams``.
    """
    jobs: list[Job] = []
    points = spec.budget // spec.eval_freq + 1
    for k, (agent, params) in enumerate(configurations(spec)):
        group = f"{agent}__c{k}"
        for seed in spec.seeds:
            config = {
                "agent": agent, "budget": spec.budget, "eval_freq": spec.eval_freq,
                "eval_episodes": spec.eval_episodes,
                "final_eval_episodes": spec.final_eval_episodes, "hyperparams": params,
                "seed": seed,
            }  # fmt: skip
            jobs.append(
                Job(name=f"{ENV_ID}__{group}__{seed}", group=group,
                    label=f"{agent} c{k} ({_params_text(params)})", seed=seed,
                    title=f"{group} seed {seed}, {_params_text(params)}", runner=run_agent_job,
                    config=config, resumable=get_agent(agent).resumable,
                    cost=spec.budget + MAX_EPISODE_STEPS / 2 * (
                        spec.final_eval_episodes + points * spec.eval_episodes))
            )  # fmt: skip
    return jobs


@dataclass(frozen=True)
class RankedConfig:
    """One configuration of a finished sweep.

    Attributes:
        rank: 1 is the best.
        config: Its group name, ``{agent}__c{k}``.
        agent: Its agent.
        params: Its hyperparameters.
        status: ``"finished"`` (every seed's final evaluation), ``"stopped"`` (ASHA, or
            a failed seed: ranked by the learning curve) or ``"missing"`` (no curve).
        seeds: Seeds with a final evaluation.
        env_steps: Env steps reached (the minimum over seeds of the last curve point).
        metric: Mean over seeds of the final evaluation's metric (finished) or of the
            last learning-curve point's (stopped).
    """

    rank: int
    config: str
    agent: str
    params: Mapping[str, Any]
    status: str
    seeds: int
    env_steps: int
    metric: float


def rank(spec: SweepSpec, jobs: Sequence[Job], output_dir: Path) -> list[RankedConfig]:
    """Rank the sweep's configurations from what is on disk (see the module docstring)."""
    groups: dict[str, list[Job]] = {}
    for job in jobs:
        groups.setdefault(job.group, []).append(job)
    sign = -1.0 if spec.mode == "max" else 1.0
    entries: list[tuple[tuple[int, float, int], RankedConfig]] = []
    for order, (group, members) in enumerate(groups.items()):
        finals, lasts, steps = [], [], []
        for job in members:
            folder = job_dir(output_dir, job)
            record = load_finished(folder, job_fingerprint(job))
            if record is not None and record["status"] == "ok":
                finals.append(float(record["evaluation"][spec.metric]))
            rows = read_curve(folder)
            if rows:
                lasts.append(float(rows[-1][spec.metric]))
                steps.append(int(rows[-1]["env_steps"]))
        if len(finals) == len(members):
            status, values = "finished", finals
        elif lasts:
            status, values = "stopped", lasts
        else:
            status, values = "missing", []
        value = float(np.nanmean(values)) if values and not np.all(np.isnan(values)) else math.nan
        tier = {"finished": 0, "stopped": 1, "missing": 2}[status]
        key = (tier, math.inf if math.isnan(value) else sign * value, order)
        first = members[0]
        entries.append((key, RankedConfig(0, group, first.config["agent"],
                                          first.config["hyperparams"], status, len(finals),
                                          min(steps) if steps else 0, value)))  # fmt: skip
    entries.sort(key=lambda item: item[0])
    return [
        RankedConfig(i + 1, *(getattr(c, f.name) for f in fields(RankedConfig)[1:]))
        for i, (_, c) in enumerate(entries)
    ]


def write_ranking(spec: SweepSpec, ranking: Sequence[RankedConfig], output_dir: Path) -> None:
    """Write ``ranking.csv`` and ``ranking.md`` into ``output_dir``."""
    rows = [
        {**{f.name: getattr(r, f.name) for f in fields(RankedConfig)},
         "params": _params_text(r.params)}
        for r in ranking
    ]  # fmt: skip
    write_csv_atomic(output_dir / "ranking.csv", rows, RANKING_FIELDS)
    better = "higher" if spec.mode == "max" else "lower"
    lines = [
        f"# Sweep `{spec.name}` on {ENV_ID}",
        "",
        f"Ranked by `{spec.metric}` ({better} is better): the mean over seeds "
        f"{list(spec.seeds)} of the final held-out evaluation ({spec.final_eval_episodes} "
        f"episodes) for finished configurations, of the last learning-curve point "
        f"({spec.eval_episodes} episodes) for those stopped early; budget {spec.budget} env "
        "steps.",
        "",
        "| rank | config | params | status | env steps | " + spec.metric + " |",
        "|---:|---|---|---|---:|---:|",
    ]
    lines += [f"| {r['rank']} | {r['config']} | {r['params']} | {r['status']} | "
              f"{r['env_steps']} | {r['metric']:.4g} |" for r in rows]  # fmt: skip
    write_text_atomic(output_dir / "ranking.md", "\n".join(lines) + "\n")


@dataclass(frozen=True)
class SweepResult:
    """A finished :func:`run_sweep`.

    Attributes:
        jobs: The sweep's jobs.
        ranking: The configurations, best first.
        wall_time_s: The sweep's wall time.
    """

    jobs: list[Job]
    ranking: list[RankedConfig]
    wall_time_s: float


def run_sweep(
    spec: SweepSpec,
    output_dir: str | Path,
    backend: Backend | None = None,
    verbose: int = 1,
    command: str | None = None,
) -> SweepResult:
    """Run a sweep and write its ranking and the report over its finished jobs.

    Args:
        spec: The sweep.
        output_dir: The results folder.
        backend: :class:`~baselines.harness.ray_backend.RayBackend`: Ray Tune with ASHA; anything
            else (default: one local process): every job to the end through
            :func:`baselines.harness.run.run_jobs`.
        verbose: 0 quiet, 1 progress (local backend).
        command: The command line to record in the report.

    Returns:
        The jobs and the ranking.
    """
    from baselines.harness.report import ReportInfo, write_report

    start = time.perf_counter()
    output = Path(output_dir)
    jobs = make_jobs(spec)
    if isinstance(backend, RayBackend):
        run_tune(jobs, output, backend, name=spec.name, metric=spec.metric, mode=spec.mode,
                 budget=spec.budget, asha=spec.asha)  # fmt: skip
    else:
        run_jobs(jobs, output, backend, verbose=verbose, description=f"sweep {spec.name}")
    ranking = rank(spec, jobs, output)
    write_ranking(spec, ranking, output)
    finished = [(j, load_finished(job_dir(output, j), job_fingerprint(j))) for j in jobs]
    done = [(j, r) for j, r in finished if r is not None]
    if done:
        info = ReportInfo(
            title=f"Sweep `{spec.name}` on {ENV_ID}: finished runs",
            description=f"Configurations of the sweep {spec.name}; ranking in ranking.md.",
            settings=f"Seeds {list(spec.seeds)}; budget {spec.budget} env steps; learning "
            f"curve every {spec.eval_freq} env steps on {spec.eval_episodes} held-out "
            f"episodes; final evaluation on {spec.final_eval_episodes} held-out episodes.",
            command=command,
            wall_time_s=time.perf_counter() - start,
            curve_episodes=spec.eval_episodes,
            row_title="Configuration",
        )
        write_report(output, [j for j, _ in done], [r for _, r in done], info)
    return SweepResult(jobs=jobs, ranking=ranking, wall_time_s=time.perf_counter() - start)


@dataclass(frozen=True)
class SweepArgs:
    """Options of ``python -m baselines.sweep``."""

    sweep_file: tyro.conf.Positional[Path]
    """The sweep file (YAML; see the module docstring)."""
    output_dir: Path | None = None
    """Results folder (default: results/sweeps/NAME)."""
    backend: BackendKind = "local"
    """local: every configuration to the end in worker processes; ray: Ray Tune with ASHA."""
    workers: int = 1
    """Local worker processes, or the CPUs of a local Ray instance."""
    verbose: int = 1
    """0: quiet; 1: progress lines (local backend)."""
    ray: Annotated[RayOptions, tyro.conf.arg(name="")] = RayOptions()
    """Ray backend options."""


def main(argv: Sequence[str] | None = None) -> int:
    """Command-line entry point; prints the ranking; returns 0, or 2 on bad input."""
    prog = "python -m baselines.sweep"
    args = parse(SweepArgs, argv, prog, "Hyperparameter sweep on the experiment harness.")
    try:
        spec = load_sweep(args.sweep_file)
    except (OSError, ValueError, KeyError) as error:
        fail(prog, str(error))
    if args.workers < 1:
        fail(prog, f"--workers must be >= 1, got {args.workers}")
    try:
        backend = make_backend(args.backend, args.workers, args.ray)
        if args.backend == "ray":
            require_ray(tune=True)
    except (ImportError, OSError, ValueError) as error:
        fail(prog, f"--backend {args.backend}: {error}")
    output_dir = args.output_dir or Path("results") / "sweeps" / spec.name
    command = f"{prog} " + " ".join(argv if argv is not None else sys.argv[1:])
    result = run_sweep(spec, output_dir, backend, verbose=args.verbose, command=command.strip())
    for entry in result.ranking:
        print(f"{entry.rank}. {entry.config} ({_params_text(entry.params)}): {spec.metric} "
              f"{entry.metric:.4g}, {entry.status} at {entry.env_steps} env steps")  # fmt: skip
    print(f"ranking: {Path(output_dir) / 'ranking.md'}")
    return 0


_MOVED = {
    "job_process": "baselines.harness.tune",
    "tune_trial": "baselines.harness.tune",
    "CURVE_POLL_S": "baselines.harness.tune",
}
"""Names this module held before 0.2.0, and where they are now."""


def __getattr__(name: str) -> Any:
    if name in _MOVED:
        return warn_moved_name(__name__, name, _MOVED[name])
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


if __name__ == "__main__":
    os.environ.setdefault("MPLBACKEND", "Agg")
    sys.exit(main())
