r"""Paired comparisons: each agent against a reference on the same held-out episodes.

Every agent meets the same held-out episodes (reset seeds ``EVAL_SEED_BASE + i``), so the
question "is agent A faster than the reference R, by how much, and how sure are we?" is
answered episode by episode. For episode :math:`e` and run :math:`r` of an agent let

.. math::

    C_{r,e} = \begin{cases} T_{r,e} & \text{the episode reached the ball in } T_{r,e}
    \text{ commands} \\ 200 & \text{otherwise (the time limit)} \end{cases}

(:data:`~aibo_common.spec.MAX_EPISODE_STEPS`; the fuzzy GA's speed fitness). The
difference in commands is

.. math::

    \Delta = \frac{1}{E}\sum_{e=1}^{E}\Big(\bar C^{A}_{\cdot,e} - \bar C^{R}_{\cdot,e}\Big),
    \qquad \bar C_{\cdot,e} = \frac{1}{R}\sum_{r} C_{r,e},

negative when the agent is faster; the difference in success is the same with the
success indicator, and the **probability that the agent is faster on a random episode**
is :math:`P(C^{A}_{r,e} < C^{R}_{r',e}) + \tfrac12 P(C^{A}_{r,e} = C^{R}_{r',e})` over
episodes and pairs of runs (ties count half, as in rliable's probability of improvement).

**The interval** is a bootstrap 95 % percentile interval from
:func:`scipy.stats.bootstrap` with *independent* samples (``paired=False``) of three
index sets: the agent's runs, the reference's runs and the episodes. Each resample draws
runs of the agent (with replacement) from its own runs, runs of the reference from its
own, and one set of episodes that both then play (the pairing). So the interval covers
both what the training seed changes and what the episode draw changes (a two-way,
"pigeonhole" bootstrap over runs and episodes, stratified by agent); a deterministic
controller has one run and only its episodes are resampled. The statistic is vectorised
(``vectorized=True``) and its three outputs share one set of resamples.

A conclusion is stated only where the interval supports it (:meth:`PairedComparison.verdict`):
"faster" when the whole interval of :math:`\Delta` is below 0, "slower" when it is above,
otherwise "not resolved".
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from aibo_common.spec import MAX_EPISODE_STEPS
from baselines.harness.stats import Interval

BOOTSTRAP_RESAMPLES = 10_000
"""Bootstrap resamples of every paired interval (about 0.1-0.5 s per agent)."""
BOOTSTRAP_SEED = 0
"""Seed of the bootstrap's generator: the same episodes give the same interval."""
FAILURE_COMMANDS = float(MAX_EPISODE_STEPS)
"""Commands an episode that never reached the ball counts as (the time limit)."""

Verdict = Literal["faster", "slower", "not resolved"]


@dataclass(frozen=True)
class EpisodeMatrix:
    """One agent's final-evaluation episodes as runs x episodes arrays.

    Attributes:
        agent: The agent (report row) name.
        run_seeds: The run seeds, one per row.
        episode_seeds: The held-out reset seeds, one per column.
        commands: Commands to the ball, a failure counted as :data:`FAILURE_COMMANDS`.
        success: 1.0 where the episode reached the ball, else 0.0.
    """

    agent: str
    run_seeds: tuple[int, ...]
    episode_seeds: tuple[int, ...]
    commands: NDArray[np.float64]
    success: NDArray[np.float64]

    def on_episodes(self, seeds: Sequence[int]) -> EpisodeMatrix:
        """The same runs restricted to the episodes ``seeds`` (in that order)."""
        where = {seed: index for index, seed in enumerate(self.episode_seeds)}
        columns = [where[seed] for seed in seeds]
        return EpisodeMatrix(self.agent, self.run_seeds, tuple(seeds),
                             self.commands[:, columns], self.success[:, columns])  # fmt: skip


def commands_with_failures(row: Mapping[str, Any]) -> float:
    """An ``episodes.csv`` row's commands to the ball, a failure counted as the time limit."""
    if str(row["success"]) == "True":
        return float(row["commands_to_ball"])
    return FAILURE_COMMANDS


def episode_matrices(rows: Iterable[Mapping[str, Any]]) -> dict[str, EpisodeMatrix]:
    """Every agent's episode matrix from ``episodes.csv`` rows (``agent``, ``run_seed``, ...).

    Each agent's runs keep only the episodes that all its runs played (normally all), so
    the matrix is rectangular.

    Raises:
        ValueError: If an agent's run lists an episode seed twice.
    """
    runs: dict[str, dict[int, dict[int, tuple[float, float]]]] = defaultdict(dict)
    for row in rows:
        agent, run_seed, seed = str(row["agent"]), int(row["run_seed"]), int(row["seed"])
        episodes = runs[agent].setdefault(run_seed, {})
        if seed in episodes:
            raise ValueError(f"agent {agent!r} run {run_seed} has episode seed {seed} twice")
        reached = str(row["success"]) == "True"
        episodes[seed] = (commands_with_failures(row), float(reached))
    matrices = {}
    for agent, by_run in runs.items():
        run_seeds = tuple(sorted(by_run))
        common = set.intersection(*(set(by_run[r]) for r in run_seeds))
        seeds = tuple(sorted(common))
        commands = np.array([[by_run[r][s][0] for s in seeds] for r in run_seeds], dtype=float)
        success = np.array([[by_run[r][s][1] for s in seeds] for r in run_seeds], dtype=float)
        matrices[agent] = EpisodeMatrix(agent, run_seeds, seeds, commands, success)
    return matrices


@dataclass(frozen=True)
class PairedComparison:
    """An agent against a reference on the episodes both played.

    Attributes:
        agent: The agent.
        reference: The reference agent.
        runs: The agent's runs.
        reference_runs: The reference's runs.
        episodes: Episodes both played (the pairing).
        commands: Mean per-episode difference in commands (agent minus reference; a
            failure counts as the time limit) with its 95 % interval; negative = faster.
        success: Mean per-episode difference in success (fraction, agent minus reference).
        p_faster: Probability that the agent is faster on a random episode and pair of
            runs (ties count half).
        ties: Share of (episode, run pair) draws with equal commands.
    """

    agent: str
    reference: str
    runs: int
    reference_runs: int
    episodes: int
    commands: Interval
    success: Interval
    p_faster: Interval
    ties: float

    @property
    def verdict(self) -> Verdict:
        """What the commands interval supports: faster, slower, or not resolved."""
        if not self.commands.has_interval:
            return "not resolved"
        if self.commands.high < 0:
            return "faster"
        if self.commands.low > 0:
            return "slower"
        return "not resolved"

    @property
    def success_verdict(self) -> Verdict:
        """What the success interval supports (``faster`` here means more successes)."""
        if not self.success.has_interval:
            return "not resolved"
        if self.success.low > 0:
            return "faster"
        if self.success.high < 0:
            return "slower"
        return "not resolved"

    def sentence(self, label: str, reference_label: str) -> str:
        """The table's reading of the commands difference, with its interval and verdict.

        E.g. "PPO: 0.29 commands slower than Handcrafted FLC (95 % CI -0.48 to +0.92): not
        resolved (the interval includes 0)".
        """
        value = self.commands.value
        side = "slower" if value > 0 else "faster"
        text = f"{label}: {abs(value):.2f} commands {side} than {reference_label}"
        if value == 0:
            text = f"{label}: as fast as {reference_label}"
        if self.commands.has_interval:
            text += f" (95 % CI {signed_commands(self.commands.low)} to "
            text += f"{signed_commands(self.commands.high)})"
        if self.verdict == "not resolved":
            return text + ": not resolved (the interval includes 0)"
        return text + f": {self.verdict}"


def signed_commands(value: float) -> str:
    """A difference in commands with its sign spelled: ``"+0.88"``, ``"-0.49"``, ``"0.00"``."""
    if math.isnan(value):
        return "n/a"
    return f"{value:+.2f}" if round(value, 2) != 0 else "0.00"


def _statistic(
    agent: EpisodeMatrix, reference: EpisodeMatrix
) -> tuple[Callable[..., NDArray[np.float64]], list[NDArray[np.int64]]]:
    """The vectorised statistic over index samples, and those samples.

    The samples are ``[agent runs]`` (if more than one), ``[reference runs]`` (if more than
    one) and the episodes; the statistic returns (commands difference, success
    difference, P(faster), P(tie)) for each resample.
    """
    a_runs, r_runs = agent.commands.shape[0], reference.commands.shape[0]
    samples: list[NDArray[np.int64]] = []
    if a_runs > 1:
        samples.append(np.arange(a_runs))
    if r_runs > 1:
        samples.append(np.arange(r_runs))
    samples.append(np.arange(agent.commands.shape[1]))

    def pick(matrix: NDArray[np.float64], runs: NDArray[np.int64] | None, shape: tuple[int, ...]
             ) -> NDArray[np.float64]:  # fmt: skip
        # (..., runs, episodes): the resampled runs, or the single run broadcast.
        if runs is None:
            return np.broadcast_to(matrix, (*shape, *matrix.shape))
        return matrix[runs]

    def statistic(*indices: NDArray[np.int64], axis: int = -1) -> NDArray[np.float64]:
        del axis  # the samples' last axis (scipy's default for vectorised statistics)
        parts = list(indices)
        episodes = parts.pop()
        a_index = parts.pop(0) if a_runs > 1 else None
        r_index = parts.pop(0) if r_runs > 1 else None
        batch = episodes.shape[:-1]
        take = np.broadcast_to(episodes[..., None, :], (*batch, 1, episodes.shape[-1]))

        def resampled(matrix: NDArray[np.float64], runs: NDArray[np.int64] | None
                      ) -> NDArray[np.float64]:  # fmt: skip
            chosen = pick(matrix, runs, batch)  # (..., runs, all episodes)
            index = np.broadcast_to(take, (*batch, chosen.shape[-2], episodes.shape[-1]))
            return np.take_along_axis(chosen, index, axis=-1)  # (..., runs, resampled episodes)

        a_commands = resampled(agent.commands, a_index)
        r_commands = resampled(reference.commands, r_index)
        a_success = resampled(agent.success, a_index)
        r_success = resampled(reference.success, r_index)
        commands = (a_commands.mean(axis=-2) - r_commands.mean(axis=-2)).mean(axis=-1)
        success = (a_success.mean(axis=-2) - r_success.mean(axis=-2)).mean(axis=-1)
        # Every pair of an agent run and a reference run on each resampled episode.
        a_pairs, r_pairs = a_commands[..., :, None, :], r_commands[..., None, :, :]
        faster = (a_pairs < r_pairs).mean(axis=(-3, -2, -1))
        tie = (a_pairs == r_pairs).mean(axis=(-3, -2, -1))
        return np.stack([commands, success, faster + 0.5 * tie, tie])

    return statistic, samples


def compare_paired(
    agent: EpisodeMatrix,
    reference: EpisodeMatrix,
    n_resamples: int = BOOTSTRAP_RESAMPLES,
    seed: int = BOOTSTRAP_SEED,
) -> PairedComparison:
    """``agent`` against ``reference`` on the episodes both played (module docstring).

    Args:
        agent: The agent's episodes.
        reference: The reference's episodes.
        n_resamples: Bootstrap resamples.
        seed: Seed of the bootstrap's generator.

    Returns:
        The differences with their 95 % intervals (NaN bounds with fewer than two common
        episodes).

    Raises:
        ValueError: If the two have no episode in common.
    """
    from scipy.stats import bootstrap

    common = sorted(set(agent.episode_seeds) & set(reference.episode_seeds))
    if not common:
        raise ValueError(
            f"{agent.agent!r} and {reference.agent!r} share no held-out episode: compare "
            "agents evaluated on the same protocol"
        )
    a, r = agent.on_episodes(common), reference.on_episodes(common)
    statistic, samples = _statistic(a, r)
    point = statistic(*samples)
    low = high = np.full(point.shape, math.nan)
    if len(common) >= 2:
        result = bootstrap(
            tuple(samples), statistic, n_resamples=n_resamples, vectorized=True, paired=False,
            confidence_level=0.95, method="percentile", rng=np.random.default_rng(seed),
            batch=max(1, 2_000_000 // max(1, a.commands.size * r.commands.shape[0])),
        )  # fmt: skip
        low, high = result.confidence_interval.low, result.confidence_interval.high

    def interval(index: int) -> Interval:
        return Interval(float(point[index]), float(low[index]), float(high[index]), len(common))

    return PairedComparison(
        agent=agent.agent,
        reference=reference.agent,
        runs=a.commands.shape[0],
        reference_runs=r.commands.shape[0],
        episodes=len(common),
        commands=interval(0),
        success=interval(1),
        p_faster=interval(2),
        ties=float(point[3]),
    )


def compare_all(
    matrices: Mapping[str, EpisodeMatrix],
    reference: str,
    agents: Sequence[str] | None = None,
    n_resamples: int = BOOTSTRAP_RESAMPLES,
    seed: int = BOOTSTRAP_SEED,
) -> list[PairedComparison]:
    """Every agent (default: all but the reference, in ``matrices``' order) against ``reference``.

    Raises:
        KeyError: If ``reference`` has no episodes, naming those that have.
    """
    if reference not in matrices:
        raise KeyError(
            f"reference {reference!r} has no finished episodes here; agents with episodes: "
            f"{', '.join(matrices) or 'none'}"
        )
    names = [a for a in (agents if agents is not None else matrices) if a != reference]
    return [compare_paired(matrices[a], matrices[reference], n_resamples, seed)
            for a in names if a in matrices]  # fmt: skip


def mean_interval(
    matrix: EpisodeMatrix, n_resamples: int = BOOTSTRAP_RESAMPLES, seed: int = BOOTSTRAP_SEED
) -> Interval:
    """Mean commands (failures at the limit) over runs and episodes, with the same bootstrap.

    The 95 % percentile interval resamples the runs and the episodes independently
    (:func:`scipy.stats.bootstrap`, as :func:`compare_paired` does for one agent); NaN
    bounds with fewer than two episodes.
    """
    from scipy.stats import bootstrap

    commands = matrix.commands
    runs, episodes = commands.shape
    samples = ([np.arange(runs)] if runs > 1 else []) + [np.arange(episodes)]

    def statistic(*indices: NDArray[np.int64], axis: int = -1) -> NDArray[np.float64]:
        del axis
        picked = indices[-1]
        if runs > 1:
            per_episode = commands[indices[0]].mean(axis=-2)  # (..., episodes)
        else:
            per_episode = np.broadcast_to(commands[0], (*picked.shape[:-1], episodes))
        return np.take_along_axis(per_episode, picked, axis=-1).mean(axis=-1)

    value = float(commands.mean())
    if episodes < 2:
        return Interval(value, math.nan, math.nan, episodes)
    ci = bootstrap(tuple(samples), statistic, n_resamples=n_resamples, vectorized=True,
                   paired=False, method="percentile",
                   rng=np.random.default_rng(seed)).confidence_interval  # fmt: skip
    return Interval(value, float(ci.low), float(ci.high), episodes)
