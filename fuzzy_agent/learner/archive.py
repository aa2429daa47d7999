"""The best-controller archive: mean fitness over re-evaluations, champion of the generation.

Fitness is noisy (a few random balls per trial, and some generations meet easier
balls than others), so the learner keeps every distinct individual with the sum and
count of its fitness over the generations it took part in (elites and unchanged copies
are re-evaluated on new trials). After each generation the best controller is, among
the individuals *of that generation*, the one with the highest archived *mean* fitness
among those evaluated at least ``min(min_evaluations, most evaluations among them)``
times (first in population order on ties): the surviving champion, not an early lucky
individual that later generations never re-tested. It costs no extra env steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from fuzzy_agent.terms import FloatArray


@dataclass(frozen=True)
class Champion:
    """The selected best controller.

    Attributes:
        genes: Its genes.
        mean_fitness: Its archived mean fitness.
        evaluations: How many generations evaluated it.
    """

    genes: FloatArray
    mean_fitness: float
    evaluations: int


@dataclass
class Archive:
    """Every distinct individual's fitness sum and count (JSON-safe entries).

    Attributes:
        entries: ``{"genes": [...], "sum": float, "count": int}`` in order of first appearance.
    """

    entries: list[dict[str, Any]] = field(default_factory=list)

    def record(self, population: ArrayLike, fitness: ArrayLike, min_evaluations: int) -> Champion:
        """Add one generation's fitness and select its champion (module docstring).

        Args:
            population: ``(P, n)`` genes of the generation.
            fitness: ``(P,)`` their fitness.
            min_evaluations: Evaluations a champion needs (capped by the most any has).

        Returns:
            The generation's champion.
        """
        index = {tuple(entry["genes"]): k for k, entry in enumerate(self.entries)}
        alive: list[int] = []
        for row, value in zip(np.asarray(population), np.asarray(fitness), strict=True):
            key = tuple(float(v) for v in row)
            if key in index:
                entry = self.entries[index[key]]
                if index[key] not in alive:  # a duplicate in one generation counts once
                    entry["sum"] += float(value)
                    entry["count"] += 1
            else:
                index[key] = len(self.entries)
                self.entries.append({"genes": list(key), "sum": float(value), "count": 1})
            if index[key] not in alive:
                alive.append(index[key])
        most = max(self.entries[k]["count"] for k in alive)
        need = min(min_evaluations, most)
        best_k, best_mean = -1, -math.inf
        for k in alive:
            entry = self.entries[k]
            mean = entry["sum"] / entry["count"]
            if entry["count"] >= need and mean > best_mean:
                best_k, best_mean = k, mean
        chosen = self.entries[best_k]
        return Champion(
            np.array(chosen["genes"], dtype=np.float64), best_mean, int(chosen["count"])
        )


def final_candidates(archive: Archive, champion: FloatArray, count: int) -> list[FloatArray]:
    """The individuals the final validation re-evaluates: the champion, then the best means.

    The champion (the best controller of the archive rule) comes first, so it is never
    lost; then the other archived individuals by descending mean fitness (first appearance
    on ties), ``count`` in all (fewer if the archive is smaller).

    Args:
        archive: The run's archive.
        champion: The genes of the current best controller.
        count: Candidates wanted (>= 1).

    Returns:
        Gene vectors, the champion first.
    """
    key = tuple(float(v) for v in champion)
    means = [
        (-entry["sum"] / entry["count"], k)
        for k, entry in enumerate(archive.entries)
        if tuple(entry["genes"]) != key
    ]
    chosen = [np.array(champion, dtype=np.float64)]
    for _, k in sorted(means)[: max(count - 1, 0)]:
        chosen.append(np.array(archive.entries[k]["genes"], dtype=np.float64))
    return chosen


def pick_final(scores: ArrayLike) -> int:
    """The best-controller rule of the final validation: the highest validation fitness.

    Ties go to the earlier candidate, so the champion (candidate 0) keeps its place
    unless another candidate is strictly better on the validation seeds.

    Args:
        scores: One finite validation fitness per candidate, in candidate order.

    Returns:
        The index of the chosen candidate.

    Raises:
        ValueError: On an empty or non-finite score.
    """
    s = np.asarray(scores, dtype=np.float64)
    if s.ndim != 1 or s.size == 0 or not np.all(np.isfinite(s)):
        raise ValueError(f"scores must be a non-empty 1-D array of finite values, got {s!r}")
    return int(np.argmax(s))  # argmax returns the first maximum
