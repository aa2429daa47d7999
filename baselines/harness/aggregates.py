r"""rliable's aggregate metrics over runs and tasks, on one normalised score per episode.

**The normalised score.** On each task, an episode's commands to the ball :math:`C`
(a failure counted as the 200-command time limit, as in :mod:`baselines.harness.paired`)
is mapped to

.. math::

    s = \frac{\bar C_{\text{random}} - C}{\bar C_{\text{random}} - \bar C_{\text{privileged}}},

where :math:`\bar C_{\text{random}}` is the uniformly random agent's mean over its
final-evaluation episodes on that task (all runs) and :math:`\bar C_{\text{privileged}}`
the better (fewer mean commands) of the two privileged references on that task, which see
the ball's true bearing: ``privileged_bearing`` (steers by it all the way: on the default
task the fastest) and ``oracle_search`` (the handcrafted controller told which way to
search: with obstacles, where steering straight at the ball runs into them, the better).
So 0 is the random agent, 1 the best privileged reference; a failure scores :math:`(\bar C_{\text{random}} - 200) / (\ldots)`, a little
below 0; an episode faster than the reference's mean scores above 1. The map is linear,
so a run's mean score is the score of its mean commands. A run's score on a task is the
mean over its final-evaluation episodes.

**The metrics** come from `rliable <https://github.com/google-research/rliable>`_
(Agarwal et al., NeurIPS 2021), on the matrix of run scores (runs x tasks) of each agent:

- IQM, mean, median and optimality gap (:mod:`rliable.metrics`), each with a 95 %
  stratified bootstrap interval (:func:`rliable.library.get_interval_estimates`: runs
  resampled with replacement within each task; rliable's ``StratifiedBootstrap``, built
  on ``arch``'s ``IIDBootstrap``);
- the probability of improvement of every agent over every other (rliable's statistic,
  :func:`rliable.metrics.probability_of_improvement`: the Mann-Whitney U over ``n_x n_y``
  averaged over tasks), its interval resampled as rliable's
  ``StratifiedIndependentBootstrap`` does, by :func:`scipy.stats.bootstrap` (vectorised;
  see :func:`probabilities_of_improvement` for why);
- performance profiles (:func:`rliable.library.create_performance_profile`): the fraction
  of (run, task, episode) scores above each threshold :math:`\tau`, with intervals; here
  on the episodes' scores, so a run that fails in 3 % of its episodes shows it;
- sample-efficiency curves: the IQM of the normalised learning-curve score over runs and
  tasks at each env-step point, with the same intervals. A learning-curve point scores
  its mean commands with failures, :math:`\text{rate}\cdot\bar T + (1-\text{rate})\cdot 200`.

A deterministic controller has one run, so its intervals over runs have zero width: its
uncertainty is the episodes', which the paired table shows. rliable draws its resamples
from NumPy's global generator (not from the ``random_state`` it is passed), so every call
here seeds that generator (:data:`RLIABLE_SEED`) and restores its state afterwards: the
same data give the same intervals.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from aibo_common.spec import MAX_EPISODE_STEPS
from baselines.harness.paired import FAILURE_COMMANDS, EpisodeMatrix
from baselines.harness.stats import Interval

RANDOM_AGENT = "random"
"""The agent whose mean commands score 0."""
TOP_REFERENCES: tuple[str, ...] = ("privileged_bearing", "oracle_search")
"""The privileged references; the one with fewer mean commands on a task scores 1 there."""
METRICS: tuple[str, ...] = ("median", "iqm", "mean", "optimality_gap")
"""The aggregate metrics, in rliable's usual order."""
METRIC_LABELS: Mapping[str, str] = {"median": "Median", "iqm": "IQM", "mean": "Mean",
                                    "optimality_gap": "Optimality gap"}  # fmt: skip
RLIABLE_REPS = 2000
"""Bootstrap replications of every rliable interval."""
RLIABLE_SEED = 0
"""Seed of NumPy's global generator during rliable's bootstraps."""
PROFILE_TAUS: NDArray[np.float64] = np.linspace(-0.1, 1.2, 27)
"""Thresholds of the performance profiles (normalised score)."""


@contextmanager
def seeded_global_numpy(seed: int = RLIABLE_SEED) -> Iterator[None]:
    """Seed NumPy's global generator (which rliable draws from), then restore its state."""
    state = np.random.get_state()  # noqa: NPY002  (rliable uses np.random.choice)
    np.random.seed(seed)  # noqa: NPY002
    try:
        yield
    finally:
        np.random.set_state(state)  # noqa: NPY002


@dataclass(frozen=True)
class ScoreScale:
    """The normalised score of one task (module docstring).

    Attributes:
        task: The task (env id).
        random_commands: The random agent's mean commands (failures at the limit): score 0.
        top_commands: The best privileged reference's: score 1.
        top_agent: Which reference that is.
    """

    task: str
    random_commands: float
    top_commands: float
    top_agent: str = TOP_REFERENCES[0]

    def __post_init__(self) -> None:
        if not self.random_commands > self.top_commands:
            raise ValueError(
                f"task {self.task!r}: the random agent's mean commands "
                f"({self.random_commands:.2f}) must exceed the privileged reference's "
                f"({self.top_commands:.2f}) for a normalised score"
            )

    def score(self, commands: NDArray[np.float64] | float) -> NDArray[np.float64]:
        """The normalised score of commands (failures as :data:`FAILURE_COMMANDS`)."""
        span = self.random_commands - self.top_commands
        return (self.random_commands - np.asarray(commands, dtype=float)) / span


def score_scale(task: str, matrices: Mapping[str, EpisodeMatrix]) -> ScoreScale | None:
    """The task's :class:`ScoreScale` from its random and privileged agents (None if absent)."""
    tops = [a for a in TOP_REFERENCES if a in matrices]
    if RANDOM_AGENT not in matrices or not tops:
        return None
    top = min(tops, key=lambda a: (float(matrices[a].commands.mean()), TOP_REFERENCES.index(a)))
    return ScoreScale(
        task,
        float(matrices[RANDOM_AGENT].commands.mean()),
        float(matrices[top].commands.mean()),
        top,
    )


@dataclass
class Scores:
    """Normalised scores of every agent over the tasks.

    Attributes:
        tasks: The tasks, in column order.
        runs: Per agent, the run seeds (rows) it has on every task.
        run_scores: Per agent, (runs x tasks) mean scores.
        episode_scores: Per agent, (runs x tasks x episodes) scores, on the episodes all
            its runs played on every task (the performance profiles' input).
    """

    tasks: tuple[str, ...]
    runs: dict[str, tuple[int, ...]] = field(default_factory=dict)
    run_scores: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    episode_scores: dict[str, NDArray[np.float64]] = field(default_factory=dict)


def normalised_scores(
    by_task: Mapping[str, Mapping[str, EpisodeMatrix]],
    scales: Mapping[str, ScoreScale],
    agents: Sequence[str],
) -> Scores:
    """The score matrices of ``agents`` on the tasks of ``scales``.

    An agent enters with the run seeds it finished on every task (a deterministic
    controller: its one run); an agent missing on a task is left out.
    """
    tasks = tuple(scales)
    scores = Scores(tasks)
    for agent in agents:
        if not all(agent in by_task[task] for task in tasks):
            continue
        seeds = set.intersection(*(set(by_task[t][agent].run_seeds) for t in tasks))
        if not seeds:
            continue
        runs = tuple(sorted(seeds))
        per_task = []
        for task in tasks:
            matrix = by_task[task][agent]
            rows = [matrix.run_seeds.index(seed) for seed in runs]
            per_task.append(scales[task].score(matrix.commands[rows]))
        episodes = min(part.shape[1] for part in per_task)
        scores.runs[agent] = runs
        scores.episode_scores[agent] = np.stack([p[:, :episodes] for p in per_task], axis=1)
        scores.run_scores[agent] = np.stack([p.mean(axis=1) for p in per_task], axis=1)
    return scores


def _metric_functions() -> dict[str, Callable[[NDArray[np.float64]], float]]:
    from rliable import metrics

    return {
        "median": metrics.aggregate_median,
        "iqm": metrics.aggregate_iqm,
        "mean": metrics.aggregate_mean,
        "optimality_gap": metrics.aggregate_optimality_gap,
    }


def aggregate_metrics(
    run_scores: Mapping[str, NDArray[np.float64]], reps: int = RLIABLE_REPS
) -> dict[str, dict[str, Interval]]:
    """IQM, mean, median and optimality gap of each agent with stratified bootstrap 95 % CIs.

    Args:
        run_scores: Per agent, its (runs x tasks) score matrix.
        reps: Bootstrap replications.

    Returns:
        Per agent, per metric of :data:`METRICS`, the estimate and interval.
    """
    from rliable import library

    functions = _metric_functions()

    def aggregate(scores: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.array([functions[name](scores) for name in METRICS])

    with seeded_global_numpy():
        points, intervals = library.get_interval_estimates(dict(run_scores), aggregate, reps=reps)
    return {
        agent: {
            name: Interval(float(points[agent][i]), float(intervals[agent][0, i]),
                           float(intervals[agent][1, i]), int(run_scores[agent].size))
            for i, name in enumerate(METRICS)
        }
        for agent in run_scores
    }  # fmt: skip


def probabilities_of_improvement(
    run_scores: Mapping[str, NDArray[np.float64]],
    reps: int = RLIABLE_REPS,
    seed: int = RLIABLE_SEED,
) -> dict[tuple[str, str], Interval]:
    """P(X > Y) for every ordered pair of agents, with a stratified bootstrap 95 % CI.

    The statistic is rliable's (:func:`rliable.metrics.probability_of_improvement`): per
    task the Mann-Whitney U of X's runs over Y's divided by ``n_x n_y`` (ties count
    half), averaged over tasks. The interval resamples each agent's runs within each task
    independently, as rliable's ``StratifiedIndependentBootstrap`` does, but with
    :func:`scipy.stats.bootstrap` on :func:`scipy.stats.mannwhitneyu` vectorised over the
    resamples: rliable's per-resample call costs about 4 ms here, which for every pair of
    ten agents would be minutes. A test checks the point estimates against rliable's.
    ``P(Y > X) = 1 - P(X > Y)`` exactly, so each unordered pair is bootstrapped once.

    Returns:
        ``{(x, y): interval}`` for every ``x != y``.
    """
    from scipy.stats import bootstrap, mannwhitneyu

    names = list(run_scores)
    result: dict[tuple[str, str], Interval] = {}
    for i, x in enumerate(names):
        for y in names[i + 1 :]:
            sx, sy = run_scores[x], run_scores[y]
            tasks = sx.shape[1]
            columns = [sx[:, t] for t in range(tasks)] + [sy[:, t] for t in range(tasks)]
            moving = [k for k, column in enumerate(columns) if column.size > 1]

            def statistic(*samples: NDArray[np.float64], axis: int = -1,
                          columns: list[NDArray[np.float64]] = columns,
                          moving: list[int] = moving, tasks: int = tasks,
                          ) -> NDArray[np.float64]:  # fmt: skip
                del axis
                parts = list(columns)
                for k, sample in zip(moving, samples, strict=True):
                    parts[k] = sample
                batch = np.broadcast_shapes(*(p.shape[:-1] for p in parts))
                total = np.zeros(batch)
                for t in range(tasks):
                    a, b = parts[t], parts[tasks + t]
                    a = np.broadcast_to(a, (*batch, a.shape[-1]))
                    b = np.broadcast_to(b, (*batch, b.shape[-1]))
                    u = mannwhitneyu(a, b, alternative="greater", axis=-1, method="asymptotic")
                    total = total + u.statistic / (a.shape[-1] * b.shape[-1])
                return np.asarray(total / tasks)

            point = float(statistic(*(columns[k] for k in moving)))
            low = high = point
            if moving:
                ci = bootstrap(
                    tuple(columns[k] for k in moving), statistic, n_resamples=reps,
                    vectorized=True, paired=False, method="percentile",
                    rng=np.random.default_rng(seed),
                ).confidence_interval  # fmt: skip
                low, high = float(ci.low), float(ci.high)
            runs = sx.shape[0]
            result[(x, y)] = Interval(point, low, high, runs)
            result[(y, x)] = Interval(1.0 - point, 1.0 - high, 1.0 - low, sy.shape[0])
    return result


@dataclass(frozen=True)
class Profile:
    """A performance profile with its 95 % band.

    Attributes:
        taus: The thresholds.
        fraction: Fraction of scores above each threshold.
        low: Lower end of the band.
        high: Upper end of the band.
    """

    taus: NDArray[np.float64]
    fraction: NDArray[np.float64]
    low: NDArray[np.float64]
    high: NDArray[np.float64]


def performance_profiles(
    episode_scores: Mapping[str, NDArray[np.float64]],
    taus: NDArray[np.float64] = PROFILE_TAUS,
    reps: int = RLIABLE_REPS,
) -> dict[str, Profile]:
    """Rliable's score-distribution profiles of each agent's episode scores."""
    from rliable import library

    if not episode_scores:
        return {}
    with seeded_global_numpy():
        profiles, bands = library.create_performance_profile(dict(episode_scores), taus, reps=reps)
    return {agent: Profile(taus, np.asarray(profiles[agent], dtype=float),
                           np.asarray(bands[agent][0], dtype=float),
                           np.asarray(bands[agent][1], dtype=float))
            for agent in episode_scores}  # fmt: skip


def curve_commands(rate: float, mean_commands: float) -> float:
    """A learning-curve point's mean commands with failures at the time limit."""
    if rate <= 0 or math.isnan(mean_commands):
        return FAILURE_COMMANDS
    return rate * mean_commands + (1.0 - rate) * float(MAX_EPISODE_STEPS)


@dataclass(frozen=True)
class EfficiencyCurve:
    """An agent's IQM normalised score against env steps, with its 95 % band.

    Attributes:
        steps: Env steps of the points.
        iqm: IQM over runs and tasks at each point.
        low: Lower end of the band.
        high: Upper end of the band.
        runs: Runs per task it rests on.
    """

    steps: NDArray[np.float64]
    iqm: NDArray[np.float64]
    low: NDArray[np.float64]
    high: NDArray[np.float64]
    runs: int


def sample_efficiency(
    curves: Mapping[str, Mapping[str, Sequence[Sequence[Mapping[str, float]]]]],
    scales: Mapping[str, ScoreScale],
    points: int = 16,
    reps: int = RLIABLE_REPS,
) -> dict[str, EfficiencyCurve]:
    """IQM of the normalised learning-curve score at each env-step point (rliable).

    Args:
        curves: Per agent, per task, the runs' learning curves (rows with ``env_steps``,
            ``success_rate`` and ``mean_commands_to_ball``).
        scales: Each task's score scale.
        points: Env-step points of the common grid (evenly spaced from 0 to the shortest
            task's last point); runs are interpolated onto it (:func:`curves_on_grid`).
        reps: Bootstrap replications.

    Returns:
        Per agent with a curve on every task, its curve; others are left out.
    """
    from rliable import library
    from scipy.stats import trim_mean

    matrices: dict[str, NDArray[np.float64]] = {}
    grids: dict[str, NDArray[np.float64]] = {}
    for agent, by_task in curves.items():
        if not all(by_task.get(task) for task in scales):
            continue
        runs = min(len(by_task[task]) for task in scales)
        end = min(max(row["env_steps"] for run in by_task[t] for row in run) for t in scales)
        grid = np.linspace(0.0, float(end), points)
        table = np.empty((runs, len(scales), points))
        for column, task in enumerate(scales):
            for row_index, run in enumerate(by_task[task][:runs]):
                steps = np.array([row["env_steps"] for row in run], dtype=float)
                commands = [curve_commands(row["success_rate"], row["mean_commands_to_ball"])
                            for row in run]  # fmt: skip
                # A run keeps its last value beyond its end (as curves_on_grid does).
                table[row_index, column] = np.interp(
                    grid, steps, scales[task].score(np.asarray(commands))
                )
        matrices[agent], grids[agent] = table, grid
    if not matrices:
        return {}

    def iqm_per_point(scores: NDArray[np.float64]) -> NDArray[np.float64]:
        # rliable's aggregate_iqm (trim_mean over runs and tasks) at every point in one call.
        return np.asarray(trim_mean(scores.reshape(-1, scores.shape[-1]), 0.25, axis=0))

    with seeded_global_numpy():
        estimates, bands = library.get_interval_estimates(matrices, iqm_per_point, reps=reps)
    return {agent: EfficiencyCurve(grids[agent], np.asarray(estimates[agent], dtype=float),
                                   np.asarray(bands[agent][0], dtype=float),
                                   np.asarray(bands[agent][1], dtype=float),
                                   matrices[agent].shape[0])
            for agent in matrices}  # fmt: skip


def interval_text(value: Interval, digits: int = 2) -> str:
    """``"0.97 (0.95-0.99)"``, or the value alone without an interval, ``"n/a"`` for none."""
    if math.isnan(value.value):
        return "n/a"
    if not value.has_interval:
        return f"{value.value:.{digits}f}"
    return f"{value.value:.{digits}f} ({value.low:.{digits}f} to {value.high:.{digits}f})"


def overlapping(a: Interval, b: Interval) -> bool:
    """Whether two intervals overlap (an interval without bounds overlaps everything)."""
    if not (a.has_interval and b.has_interval):
        return True
    return a.low <= b.high and b.low <= a.high
