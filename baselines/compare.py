"""Compare agents x seeds on the shared held-out evaluation protocol.

Usage::

    python -m baselines.compare --preset quick --output-dir results/quick --workers 2

Each (agent, seed) is one job of the harness (:mod:`baselines.harness.jobs`): train the
agent (learners only) for its env-step budget on the preset's training env (MuJoCo, or
the kinematic twin: ``train_env``), with periodic held-out evaluations (the learning
curve), then evaluate the final policy with :func:`envs.evaluation.evaluate_policy`;
every evaluation is on MuJoCo. Jobs run in ``--workers`` processes, each single
threaded and seeded by its own seed only, so the results do not depend on the number of
workers or on the order jobs finish in. A job's folder is
``{output_dir}/runs/{env}__{agent}__{seed}/``; the harness's cache rule skips finished jobs
(same settings and code), resumes interrupted fuzzy runs and reruns the rest (``--force``
reruns all). A failed job is reported (``error.txt`` in its folder, a line in the summary
and a non-zero exit status) and the others go on. The report (:mod:`baselines.harness.report`) is
then written: ``summary.md``, ``summary.csv``, ``runs.csv``, ``learning_curves.csv``,
``episodes.csv``, ``learning_curves.png``, ``commands_to_ball.png`` and ``summary.txt``.

``--agents`` runs only some agents of a preset; the report still lists the preset's other
agents whose finished jobs are in the folder, and names those it leaves out.
Presets are data: ``baselines/presets.yml``.

The report also pairs every agent with a reference on the same held-out episodes
(``--reference``, default the handcrafted controller), computes rliable's aggregate
metrics on a normalised score, and writes ``comparison.md`` and one self-contained page,
``report.html``, with replays of a typical episode and each kind of failure
(:mod:`baselines.comparison_report`; ``--no-replays`` skips the slow rendering).
``--suite NAME`` runs a preset with several tasks (:mod:`envs.tasks`): every agent on
every task, one job folder per agent, seed and task under ``runs/``, each task's report
in ``{output_dir}/{task}/`` and the agents x tasks matrix and the aggregates over tasks
in ``{output_dir}``.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from importlib import resources
from pathlib import Path
from typing import Annotated, Any

import tyro
import yaml

from aibo_common.deprecation import RenamedFlag
from aibo_common.locks import DirectoryLock, DirectoryLockedError
from aibo_common.processes import INTERRUPTED_EXIT_STATUS
from aibo_common.spec import ENV_ID
from baselines.agents import AGENTS, AgentSpec, get_agent
from baselines.cost_model import job_estimate
from baselines.harness.cli import fail, parse
from baselines.harness.comparison import DEFAULT_REFERENCE
from baselines.harness.contract import (
    EVAL_SCHEDULES,
    EvalSchedule,
    TrainRequest,
    check_training_seed,
    eval_points,
)
from baselines.harness.jobs import (
    INTERRUPTED,
    Job,
    JobContext,
    JobOutput,
    collect_finished,
    evaluate_into,
    seeded_jobs,
)
from baselines.harness.local import Backend, LocalBackend
from baselines.harness.ray_backend import BackendKind, RayOptions, make_backend
from baselines.harness.run import RunSummary, run_jobs
from envs.tasks import TASKS, task_variant

PRESETS_FILE = "presets.yml"
"""The presets' file in the ``baselines`` package."""
RENAMED_FLAGS = {"--quiet": RenamedFlag(("--verbose", "0"), takes_value=False)}
"""Flags of 0.1 and their replacements (they warn; removed in 0.3.0)."""


@dataclass(frozen=True)
class Preset:
    """A named comparison setting (one entry of ``baselines/presets.yml``).

    Attributes:
        name: Its ``--preset`` name.
        description: What it is for, and how long it takes on a 2-core machine.
        agents: Agent names, in table order.
        seeds: Seeds of every seeded agent.
        budgets: Env-step budget per agent name or kind (a name wins); otherwise the
            agent's ``default_budget``.
        eval_freq: Env steps between periodic held-out evaluations of learners (with
            ``eval_schedule="doubling"``: the first one; then twice as many steps each).
        eval_episodes: Held-out episodes per periodic evaluation (the learning curve).
        final_eval_episodes: Held-out episodes of each job's final evaluation: a number,
            or one per agent name or kind with a ``default`` (:meth:`final_episodes`).
        pretrain_budget: Env steps on the pre-training env (the kinematic twin) of the
            agents that pre-train (None: each one's ``default_pretrain_budget``).
        tasks: The tasks (env ids of :mod:`envs.tasks`) every agent runs on; more than
            one makes the preset a suite (``--suite NAME``).
        train_env: The env the learners train on: ``AiboApproachBall-v0`` or its
            kinematic twin ``AiboApproachBallKinematic-v0``; every evaluation is on
            ``AiboApproachBall-v0``. Agents that pre-train on the twin (``ppo_twin``,
            ``fuzzy_ga_twin``) do that and then train on ``AiboApproachBall-v0`` whatever
            it says: that is what they are (:meth:`training_env`).
        eval_schedule: ``"linear"`` or ``"doubling"`` learning-curve points
            (:data:`baselines.harness.contract.EvalSchedule`).
    """

    name: str
    description: str
    agents: tuple[str, ...]
    seeds: tuple[int, ...]
    budgets: Mapping[str, int] = field(default_factory=dict)
    eval_freq: int = 2000
    eval_episodes: int = 20
    final_eval_episodes: int | Mapping[str, int] = 100
    pretrain_budget: int | None = None
    tasks: tuple[str, ...] = (ENV_ID,)
    train_env: str = ENV_ID
    eval_schedule: EvalSchedule = "linear"

    def __post_init__(self) -> None:
        from fuzzy_agent.learner.config import TRAINING_ENV_IDS

        if self.train_env not in TRAINING_ENV_IDS:
            raise ValueError(
                f"preset {self.name!r}: train_env must be one of {TRAINING_ENV_IDS}, "
                f"got {self.train_env!r}"
            )
        if self.eval_schedule not in EVAL_SCHEDULES:
            raise ValueError(
                f"preset {self.name!r}: eval_schedule must be one of {EVAL_SCHEDULES}, "
                f"got {self.eval_schedule!r}"
            )
        episodes = self.final_eval_episodes
        counts = dict(episodes) if isinstance(episodes, Mapping) else {"default": episodes}
        keys = {"default", "fixed", "fuzzy", "sb3", *AGENTS}
        bad = {k: v for k, v in counts.items() if k not in keys or isinstance(v, bool)
               or not isinstance(v, int) or v < 1}  # fmt: skip
        if bad or "default" not in counts:
            raise ValueError(
                f"preset {self.name!r}: final_eval_episodes must be a whole number >= 1, or "
                f"a mapping of agent names or kinds to one with a 'default'; got {episodes!r}"
            )

    @property
    def is_suite(self) -> bool:
        """Whether it runs agents over several tasks (``--suite``)."""
        return len(self.tasks) > 1

    def final_episodes(self, agent: AgentSpec) -> int:
        """Held-out episodes of ``agent``'s final evaluation: its name's, its kind's, or the default."""
        episodes = self.final_eval_episodes
        if not isinstance(episodes, Mapping):
            return int(episodes)
        return int(episodes.get(agent.name, episodes.get(agent.kind, episodes["default"])))

    def training_env(self, agent: AgentSpec) -> str:
        """The env ``agent`` spends its budget on.

        MuJoCo for agents that pre-train on the twin (that is what they are) and for those
        whose env kwargs the twin does not model (its options are the task's,
        :class:`envs.options.TaskOptions`: no pixel observation).
        """
        from envs.options import TaskOptions

        twin_models = set(agent.eval_env_kwargs) <= {f.name for f in fields(TaskOptions)}
        return ENV_ID if self.pretraining(agent) or not twin_models else self.train_env

    def curve_points(self, agent: AgentSpec) -> list[int]:
        """The learning curve's scheduled points of ``agent`` (none for fixed controllers)."""
        if not agent.is_learner:
            return []
        return eval_points(self.budget(agent), self.eval_freq, self.eval_schedule)

    def pretraining(self, agent: AgentSpec) -> int:
        """Pre-training env steps of ``agent`` in this preset (0 if it does not pre-train)."""
        if not agent.default_pretrain_budget:
            return 0
        return int(self.pretrain_budget or agent.default_pretrain_budget)

    def budget(self, agent: AgentSpec) -> int:
        """The env-step budget of ``agent`` in this preset (0 for fixed controllers)."""
        if not agent.is_learner:
            return 0
        return int(self.budgets.get(agent.name, self.budgets.get(agent.kind, agent.default_budget)))


def load_presets(path: str | Path | None = None) -> dict[str, Preset]:
    """The presets of a YAML file (default: the shipped ``baselines/presets.yml``).

    Raises:
        ValueError: For an entry with unknown keys or agents, or a budget below 1.
    """
    source = Path(path) if path else Path(str(resources.files("baselines") / PRESETS_FILE))
    content = yaml.safe_load(source.read_text()) or {}
    presets: dict[str, Preset] = {}
    for name, entry in content.items():
        entry = dict(entry)
        agents = entry.pop("agents", "all")
        names = tuple(AGENTS) if agents == "all" else tuple(agents)
        unknown = [a for a in names if a not in AGENTS]
        if unknown:
            raise ValueError(f"{source}: preset {name!r} names unknown agents {unknown}")
        budgets = entry.get("budgets", {})
        if entry.get("pretrain_budget") is not None:
            budgets = {**budgets, "pretrain_budget": entry["pretrain_budget"]}
        bad = {k: v for k, v in dict(budgets).items()
               if isinstance(v, bool) or not isinstance(v, int) or v < 1}  # fmt: skip
        if bad:
            raise ValueError(
                f"{source}: preset {name!r} has budgets {bad}; a budget is a whole number of "
                "env steps >= 1 (fixed controllers need none)"
            )
        tasks = tuple(entry.pop("tasks", (ENV_ID,)))
        unknown_tasks = [t for t in tasks if t not in TASKS]
        if unknown_tasks:
            raise ValueError(f"{source}: preset {name!r} names unknown tasks {unknown_tasks}; "
                             f"tasks: {', '.join(TASKS)}")  # fmt: skip
        try:
            presets[name] = Preset(name=name, agents=names, seeds=tuple(entry.pop("seeds")),
                                   budgets=dict(entry.pop("budgets", {})), tasks=tasks,
                                   **entry)  # fmt: skip
        except TypeError as error:
            raise ValueError(f"{source}: preset {name!r}: {error}") from error
        except ValueError as error:  # a bad value (the message names the preset)
            raise ValueError(f"{source}: {error}") from error
    return presets


PRESETS: dict[str, Preset] = load_presets()
"""The presets of ``--preset``."""

JOB_PRELOAD: tuple[str, ...] = (
    "envs.aibo_approach_ball_v0", "envs.kinematic.env", "fuzzy_agent.learner",
    "baselines.sb3.training", "baselines.sb3.policy", "sb3_contrib",
)  # fmt: skip
"""What the local backend's fork server imports once for every job (torch and SB3 among
them, about 4 CPU seconds a job otherwise; :class:`baselines.harness.local.LocalBackend`)."""


def _steps_text(steps: int) -> str:
    return f"{steps // 1000}k" if steps % 1000 == 0 else str(steps)


def run_agent_job(config: Mapping[str, Any], context: JobContext) -> JobOutput:
    """The runner of one comparison job: train (learners), then the final evaluation.

    ``config`` may hold ``"hyperparams"``: overrides of the agent's hyperparameters
    (:attr:`baselines.harness.contract.TrainRequest.hyperparams`, set by :mod:`baselines.sweep`).
    """
    agent = get_agent(config["agent"])
    env_steps, pretrain_env_steps, curve = 0, 0, None
    if agent.train is not None:
        outcome = agent.train(
            TrainRequest(
                seed=config["seed"],
                budget=config["budget"],
                run_dir=context.job_dir,
                eval_freq=config["eval_freq"],
                eval_episodes=config["eval_episodes"],
                verbose=context.verbose,
                resume=context.resume,
                hyperparams=config.get("hyperparams") or {},
                pretrain_budget=config.get("pretrain_budget", 0),
                env_id=config.get("env_id") or ENV_ID,
                # None: the task itself (the default task's configs say so explicitly).
                train_env=(
                    None
                    if config.get("train_env") in (None, config.get("env_id") or ENV_ID)
                    else config["train_env"]
                ),
                eval_schedule=config.get("eval_schedule", "linear"),
            )
        )
        env_steps, curve = outcome.env_steps, outcome.learning_curve
        pretrain_env_steps = outcome.pretrain_env_steps
    policy = agent.load_policy(context.job_dir, config["seed"])
    evaluation = evaluate_into(
        policy, context.job_dir, config["final_eval_episodes"], agent.eval_env_kwargs,
        env_id=config.get("env_id") or ENV_ID,
    )  # fmt: skip
    return JobOutput(
        evaluation=evaluation,
        env_steps=env_steps,
        learning_curve=str(curve.relative_to(context.job_dir)) if curve else None,
        pretrain_env_steps=pretrain_env_steps,
    )


def check_preset_agents(preset: Preset, agents: Sequence[str]) -> None:
    """Raise ``ValueError`` naming each of ``agents`` that ``preset`` does not list."""
    unknown = [name for name in agents if name not in preset.agents]
    if unknown:
        raise ValueError(
            f"unknown agent(s) {unknown}; preset {preset.name} has: {', '.join(preset.agents)}"
        )


def make_jobs(preset: Preset) -> list[Job]:
    """The jobs of a preset, in table order (agents as listed, then seeds).

    A job is named ``{env}__{agent}__{seed}`` and titled with its budget, e.g.
    ``"ppo seed 0, 10k steps"`` (``"10k twin steps"`` when it trains on the twin). Its
    cost is :func:`baselines.cost_model.job_estimate`.

    Raises:
        KeyError: For an agent name that is not registered.
        ValueError: For seeds that could reach the held-out evaluation seeds.
    """
    for seed in preset.seeds:
        check_training_seed(seed)
    jobs: list[Job] = []
    for task in preset.tasks:
        jobs += _task_jobs(preset, task)
    return jobs


def _task_jobs(preset: Preset, task: str) -> list[Job]:
    """The jobs of one task of a preset (the default task's configs name no env id, as before)."""
    jobs: list[Job] = []
    for name in preset.agents:
        agent = get_agent(name)
        budget, learner = preset.budget(agent), agent.is_learner
        pretrain = preset.pretraining(agent)
        config: dict[str, Any] = {
            "agent": agent.name,
            "budget": budget,
            "eval_freq": preset.eval_freq if learner else None,
            "eval_episodes": preset.eval_episodes if learner else None,
            "final_eval_episodes": preset.final_episodes(agent),
        }
        # The twin's steps cost what the default task's twin steps cost (cost_model).
        cost_env = preset.training_env(agent)
        twin = learner and cost_env != ENV_ID
        title = f"{_steps_text(budget)}{' twin' if twin else ''} steps" if learner else "fixed"
        if task != ENV_ID:
            config["env_id"] = task
            title += f" on {task}"
        if learner:
            # Training on the twin: this task's twin (the default task's config keeps
            # the id it had, AiboApproachBallKinematic-v0).
            config["train_env"] = task_variant(task).twin_id if twin else task
            config["eval_schedule"] = preset.eval_schedule
        if pretrain:
            config["pretrain_budget"] = pretrain
            title += f" after {_steps_text(pretrain)} on the twin"
        estimate = job_estimate(
            agent.name, agent.kind, budget=budget, train_env=cost_env,
            pretrain_budget=pretrain, curve_points=len(preset.curve_points(agent)),
            curve_episodes=preset.eval_episodes if learner else 0,
            final_episodes=preset.final_episodes(agent),
        )  # fmt: skip
        jobs += seeded_jobs(
            agent.name, agent.label, preset.seeds if agent.seeded else (0,), run_agent_job,
            config, title=title, cost=estimate.seconds, step_costs=estimate.step_costs,
            resumable=agent.resumable, prefix=f"{task}__",
        )  # fmt: skip
    return jobs


@dataclass(frozen=True)
class Comparison:
    """A finished :func:`run_comparison`.

    Attributes:
        run: What the harness did for the requested jobs.
        jobs: The jobs in the report (requested, then finished ones of other agents of
            the preset), in table order.
        records: Their result records.
        left_out: Titles of the preset's jobs the report does not include (not run
            here, and not finished with the current settings and code).
    """

    run: RunSummary
    jobs: list[Job]
    records: list[dict[str, Any]]
    left_out: list[str]


def run_comparison(
    preset: Preset,
    output_dir: str | Path,
    workers: int = 1,
    force: bool = False,
    verbose: int = 1,
    command: str | None = None,
    agents: Sequence[str] | None = None,
    backend: Backend | None = None,
    reference: str = DEFAULT_REFERENCE,
    replays: bool = True,
) -> Comparison:
    """Run (or reuse) the jobs of ``preset`` and write the report.

    Args:
        preset: What to compare.
        output_dir: The results folder.
        workers: Worker processes (1: run in this process).
        force: Rerun finished jobs.
        verbose: 0 quiet, 1 a progress bar and a line per job, 2 also the trainers' lines.
        command: The command line to record in the report.
        agents: Run only these agents of the preset (default: all); the report adds the
            other agents' jobs that are finished in ``output_dir``.
        backend: Where jobs run (default: ``LocalBackend(workers, preload=JOB_PRELOAD)``).
        reference: The agent the paired tables compare every other with.
        replays: Render the HTML page's replays (skipped after Ctrl-C).

    Returns:
        The run, and what the report holds and leaves out.

    Raises:
        aibo_common.locks.DirectoryLockedError: If another live process uses ``output_dir``.
    """
    output = Path(output_dir)
    # Held over the jobs and the report (the harness takes the same lock, re-entrant).
    with DirectoryLock(output, "results folder"):
        return _run_comparison(preset, output, workers, force, verbose, command, agents, backend,
                               reference, replays)  # fmt: skip


def _run_comparison(
    preset: Preset,
    output: Path,
    workers: int,
    force: bool,
    verbose: int,
    command: str | None,
    agents: Sequence[str] | None,
    backend: Backend | None,
    reference: str,
    replays: bool,
) -> Comparison:
    from baselines.comparison_report import write_reports
    from baselines.harness.report import ReportInfo

    every = make_jobs(preset)
    wanted = set(agents) if agents is not None else set(preset.agents)
    check_preset_agents(preset, agents or ())
    selected = [job for job in every if job.group in wanted]
    backend = backend or LocalBackend(workers, preload=JOB_PRELOAD)
    run = run_jobs(selected, output, backend, force=force, verbose=verbose,
                   description=f"preset {preset.name}")  # fmt: skip
    by_name = {job.name: record for job, record in zip(selected, run.records, strict=True)
               if record["status"] != INTERRUPTED}  # fmt: skip
    others, other_records, missing = collect_finished(
        [job for job in every if job.name not in by_name], output
    )
    by_name.update(zip((j.name for j in others), other_records, strict=True))
    left_out = [job.title for job in missing]
    jobs = [job for job in every if job.name in by_name]
    records = [by_name[job.name] for job in jobs]
    budgets = {a: preset.budget(get_agent(a)) for a in preset.agents if get_agent(a).is_learner}
    trained_on = (
        " on the kinematic twin (every evaluation on MuJoCo)" if preset.train_env != ENV_ID else ""
    )
    spacing = (
        f"at {preset.eval_freq} x 1, 2, 4, ... env steps and at the end"
        if preset.eval_schedule == "doubling"
        else f"every {preset.eval_freq} env steps"
    )
    finals = {a: preset.final_episodes(get_agent(a)) for a in preset.agents}
    usual = max(set(finals.values()), key=list(finals.values()).count)
    exceptions = ", ".join(f"{a} {n}" for a, n in finals.items() if n != usual)
    settings = (
        f"Seeds {list(preset.seeds)}; budgets (training env steps{trained_on}): "
        + ", ".join(f"{name} {budget}" for name, budget in budgets.items())
        + f"; learning-curve evaluation {spacing} on "
        f"{preset.eval_episodes} held-out episodes; final evaluation on "
        f"{usual} held-out episodes{f' ({exceptions})' if exceptions else ''} "
        "(seeds from EVAL_SEED_BASE)."
    )
    where = ENV_ID if not preset.is_suite else f"{len(preset.tasks)} tasks"
    info = ReportInfo(
        title=f"Agent comparison on {where} (preset `{preset.name}`)",
        description=f"Preset {preset.name}: {preset.description}.",
        settings=settings,
        command=command,
        workers=workers,
        wall_time_s=run.wall_time_s,
        curve_episodes=preset.eval_episodes,
        left_out=tuple(left_out),
    )
    write_reports(output, jobs, records, info, preset.tasks, reference=reference,
                  replays=replays and not run.interrupted)  # fmt: skip
    return Comparison(run=run, jobs=jobs, records=records, left_out=left_out)


@dataclass(frozen=True)
class CompareArgs:
    """Options of ``python -m baselines.compare``."""

    preset: str = "quick"
    """What to run: a preset of baselines/presets.yml (micro, quick or full)."""
    suite: str | None = None
    """Run a suite instead: a preset of baselines/presets.yml with several tasks (e.g. suite)."""
    reference: str = DEFAULT_REFERENCE
    """The agent every other is paired against in the paired tables."""
    replays: bool = True
    """Render replays of a typical episode and each kind of failure into report.html (slow)."""
    output_dir: str | None = None
    """Results folder (default: results/PRESET)."""
    workers: int = os.cpu_count() or 1
    """Parallel worker processes (results do not depend on it)."""
    force: bool = False
    """Rerun finished jobs too."""
    agents: tuple[str, ...] | None = None
    """Only these agents of the preset (names); the report adds finished jobs of the others."""
    seeds: tuple[int, ...] | None = None
    """Override the preset's seeds."""
    verbose: int = 1
    """0: quiet; 1: a progress bar and one line per job; 2: also the trainers' lines."""
    backend: BackendKind = "local"
    """Where jobs run: local (worker processes) or ray (Ray tasks; docs/ray.md)."""
    ray: Annotated[RayOptions, tyro.conf.arg(name="")] = RayOptions()
    """Ray backend options."""


def main(argv: Sequence[str] | None = None) -> int:
    """Command-line entry point; returns 0 if every job succeeded, 1 otherwise.

    Ctrl-C stops the running jobs, keeps the finished ones, writes the report of what
    finished and returns :data:`~aibo_common.processes.INTERRUPTED_EXIT_STATUS`; the same command
    continues.
    """
    prog = "python -m baselines.compare"
    description = (
        f"Compare agents x seeds on the held-out protocol of {ENV_ID}. Presets: "
        + "; ".join(f"{p.name}: {p.description}" for p in PRESETS.values() if not p.is_suite)
        + ". Suites (--suite): "
        + "; ".join(f"{p.name}: {p.description}" for p in PRESETS.values() if p.is_suite)
        + f". Agents: {', '.join(AGENTS)}."
    )
    args = parse(CompareArgs, argv, prog, description, renamed=RENAMED_FLAGS)
    suites = [p.name for p in PRESETS.values() if p.is_suite]
    if args.suite is not None and args.suite not in suites:
        fail(prog, f"unknown suite {args.suite!r}; suites: {', '.join(suites) or 'none'}")
    if args.suite is None and args.preset not in PRESETS:
        fail(prog, f"unknown preset {args.preset!r}; choose from {', '.join(PRESETS)}")
    if args.workers < 1:
        fail(prog, f"--workers must be >= 1, got {args.workers}")
    preset = PRESETS[args.suite or args.preset]
    if args.reference not in preset.agents:
        fail(prog, f"--reference {args.reference!r} is not an agent of preset {preset.name}; "
                   f"agents: {', '.join(preset.agents)}")  # fmt: skip
    try:
        check_preset_agents(preset, args.agents or ())
    except ValueError as error:
        fail(prog, str(error))
    if args.seeds is not None:
        try:
            for seed in args.seeds:
                check_training_seed(seed)
        except ValueError as error:
            fail(prog, f"--seeds: {error}")
        preset = replace(preset, seeds=tuple(dict.fromkeys(args.seeds)))
    output_dir = Path(args.output_dir or Path("results") / preset.name)
    command = (
        "python -m baselines.compare " + " ".join(argv if argv is not None else sys.argv[1:])
    ).strip()
    try:
        backend = make_backend(args.backend, args.workers, args.ray, preload=JOB_PRELOAD)
    except (ImportError, OSError, ValueError) as error:
        fail(prog, f"--backend {args.backend}: {error}")
    try:
        comparison = run_comparison(
            preset, output_dir, workers=args.workers, force=args.force, verbose=args.verbose,
            command=command, agents=args.agents, backend=backend, reference=args.reference,
            replays=args.replays,
        )  # fmt: skip
    except (DirectoryLockedError, OSError, ValueError) as error:
        fail(prog, str(error))
    except KeyboardInterrupt:  # Ctrl-C outside the jobs (e.g. while writing the report)
        print(f"\ninterrupted; to continue, run the same command again: {command}",
              file=sys.stderr)  # fmt: skip
        return INTERRUPTED_EXIT_STATUS
    if comparison.run.interrupted:
        done = len(comparison.run.finished)
        print(
            f"\ninterrupted (Ctrl-C): {done} of {len(comparison.run.records)} jobs finished and "
            f"are kept; the report covers what finished. To continue, run the same command "
            f"again (finished jobs are reused, interrupted fuzzy runs resume): {command}",
            file=sys.stderr,
        )
        print(f"results so far: {output_dir / 'summary.md'}")
        return INTERRUPTED_EXIT_STATUS
    failed = comparison.run.failed
    if failed:
        print(
            f"{len(failed)} of {len(comparison.run.records)} jobs failed: "
            + ", ".join(f"{r['group']} seed {r['seed']}" for r in failed),
            file=sys.stderr,
        )
    if comparison.left_out:
        print(f"not in the report (not finished here): {', '.join(comparison.left_out)}")
    print(f"results: {output_dir / 'summary.md'}")
    return 1 if failed else 0


if __name__ == "__main__":
    os.environ.setdefault("MPLBACKEND", "Agg")
    sys.exit(main())
