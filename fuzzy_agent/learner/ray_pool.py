"""A generation's individuals as tasks of Ray actors: ``python -m fuzzy_agent train --backend ray``.

:class:`RayTrialPool` is a :class:`~fuzzy_agent.learner.trials.TrialPool` whose workers
are ``workers`` Ray actors, each a :class:`~fuzzy_agent.learner.trials.TrialRunner` that
keeps one trial env for the whole run (as a local worker process does). The run's
:class:`~fuzzy_agent.learner.trials.TrialSetup` is sent to each actor once. Results come
back in task order and an individual's trials depend only on its task (genes, critic
snapshot, seeds), so a run is bit-identical to ``--workers 1``. An actor that dies is
restarted and its task rerun, up to ``max_retries`` times. Pass it to
:func:`fuzzy_agent.learner.train` as ``pool_factory``; Ray is the optional extra
(``pip install -e ".[ray]"``, docs/ray.md).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Any

from aibo_common.ray_cluster import connect
from fuzzy_agent.learner.trials import (
    IndividualResult,
    TrialPool,
    TrialRunner,
    TrialSetup,
    TrialTask,
)


class RayTrialPool(TrialPool):
    """Evaluates tasks on ``workers`` Ray actors (one CPU each); a context manager.

    Args:
        setup: Sent to every actor once.
        workers: Actors (>= 1); also the CPUs of a local Ray instance started here.
        address: Ray cluster to join (:func:`aibo_common.ray_cluster.connect`); None starts a
            local instance unless Ray is already initialised in this process.
        max_retries: Restarts of a dead actor, and reruns of the task it was running.

    Raises:
        ValueError: For ``workers < 1``.
        aibo_common.ray_cluster.RayNotInstalledError: Without the ``ray`` extra.
        ConnectionError: If no Ray cluster answers at ``address``.
    """

    def __init__(
        self, setup: TrialSetup, workers: int = 1, address: str | None = None, max_retries: int = 2
    ) -> None:
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
        self._runner, self._executor = None, None
        self._ray: Any = connect(address, None if address else workers)
        from ray.util import ActorPool

        actor = self._ray.remote(
            num_cpus=1, max_restarts=max_retries, max_task_retries=max_retries
        )(TrialRunner)
        self._actors = [actor.remote(setup) for _ in range(workers)]
        self._pool = ActorPool(self._actors)

    def imap(self, tasks: Sequence[TrialTask]) -> Iterator[IndividualResult]:
        """Run every task on the actors; yield the results in task order as they come."""
        yield from self._pool.map(lambda runner, task: runner.run.remote(task), list(tasks))

    def close(self) -> None:
        """Close the actors' envs and stop the actors."""
        if self._actors:
            self._ray.get([runner.close.remote() for runner in self._actors])
            for runner in self._actors:
                self._ray.kill(runner)
            self._actors = []
