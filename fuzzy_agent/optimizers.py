r"""Optimisers of the actor's genes behind one ask/tell interface.

An :class:`Optimizer` proposes a generation and is told its fitness, one generation at
a time (higher fitness is better)::

    optimizer = GeneticOptimizer(template, seed, initial=population, ...)
    while not done:
        genes = optimizer.ask()          # (population, n_genes), every row a valid actor
        optimizer.tell(fitness(genes))   # (population,) finite values
    state = optimizer.state_dict()       # JSON-safe; optimizer_from_state_dict(state, template)

Both optimisers search the genes of an encoding (:mod:`fuzzy_agent.encodings`: the
paper's flat parameters, every quadruple of every input set, or only the free
breakpoints); :meth:`Optimizer.ask` always returns the decoded, *repaired* actor
parameters (:attr:`~fuzzy_agent.actor.FuzzyActor.parameters`), so each row is a valid
partition whatever the encoding.

**Randomness.** The draws of generation :math:`g` come from the Generator
``default_rng(SeedSequence(entropy, spawn_key=(*spawn_key, g)))`` of the optimiser's
seed sequence: no global state, and the state to save is the generation counter plus
the optimiser's own numbers, never a bit generator's internals. So the same seed gives
the same run, and :meth:`Optimizer.state_dict` / :func:`optimizer_from_state_dict`
continue a run bit for bit.

Two implementations:

- :class:`GeneticOptimizer` (``"ga"``): the paper's GA
  (:func:`~fuzzy_agent.genetic.next_generation`: elitism, roulette reproduction
  :math:`P(i) = f_i^+ / \sum_j f_j^+` or rank or tournament selection, one-point crossover with probability
  :math:`p_c`, Gaussian mutation :math:`x_i \leftarrow x_i + \sigma_i \mathcal{N}(0, 1)`
  with probability :math:`p_m`, repair after every operator).
- :class:`CMAESOptimizer` (``"cmaes"``): CMA-ES (Hansen's ``cma`` package) in the same
  repaired gene space, on genes scaled to :math:`[0, 1]` per input range,
  :math:`z = (x - x_{\min}) / (x_{\max} - x_{\min})`. Generation :math:`g` samples
  :math:`z_k \sim m_g + \sigma_g \mathcal{N}(0, C_g)`, which is repaired to
  :math:`\tilde z_k` (the genes actually evaluated). CMA-ES is told the repaired points
  :math:`\tilde z_k` with :math:`-f_k` (``cma`` minimises, and uses only the ranking):
  the distribution learns from what was evaluated, not from a point that would decode
  to another actor (and genes that repair pins, such as a shoulder's outer ends, take
  the same value in every told point, so their variance shrinks away). Points that ``ask`` did not generate are clipped by ``cma`` to a
  plausible Mahalanobis step length, the package's recommended handling of repaired
  solutions. Its state is restored by replaying the told fitness (deterministic, and
  JSON-safe; needs the same ``cma`` version).
"""

from __future__ import annotations

import abc
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from fuzzy_agent.actor import FuzzyActor
from fuzzy_agent.encodings import Encoding, PaperEncoding, encoding_from_settings
from fuzzy_agent.genetic import SELECTION_KINDS, check_probability, next_generation
from fuzzy_agent.terms import FloatArray

if TYPE_CHECKING:  # the config imports this module (its choices are this table's names)
    from fuzzy_agent.learner.config import LearnerConfig


def _check_fitness(fitness: ArrayLike, size: int) -> FloatArray:
    f = np.asarray(fitness, dtype=np.float64)
    if f.shape != (size,) or not np.all(np.isfinite(f)):
        raise ValueError(f"fitness must be {size} finite values (one per individual), got {f!r}")
    return f


class Optimizer(abc.ABC):
    """Ask/tell search over gene vectors (see the module docstring).

    Subclasses implement :meth:`ask`, :meth:`tell`, :meth:`settings` (their keyword
    arguments), :meth:`progress` / :meth:`restore` (what changes as they run) and
    :meth:`from_config` (how a learner run builds them), and are listed in
    :data:`OPTIMIZERS`; the state round trip is shared.

    Args:
        template: The encoding actor (ranges, set counts); genes are its parameters.
        seed: The optimiser's seed sequence; generation ``g`` draws from its child ``g``.
    """

    kind: ClassVar[str]
    """The name that selects this optimiser (``LearnerConfig.optimizer``)."""

    def __init__(self, template: FuzzyActor, seed: np.random.SeedSequence) -> None:
        self.template = template
        self.seed = seed
        self.generation = 0
        """Generations told so far (the generation :meth:`ask` proposes)."""

    def generator(self, generation: int) -> np.random.Generator:
        """The random source of ``generation``: child ``generation`` of :attr:`seed`."""
        key = (*self.seed.spawn_key, generation)
        return np.random.default_rng(np.random.SeedSequence(self.seed.entropy, spawn_key=key))

    @classmethod
    @abc.abstractmethod
    def from_config(
        cls,
        config: LearnerConfig,
        template: FuzzyActor,
        seed: np.random.SeedSequence,
        initial: FloatArray,
        encoding: Encoding,
    ) -> Optimizer:
        """The optimiser of a learner run at generation 0 (``LearnerConfig(optimizer=kind)``).

        Args:
            config: The run's settings (this optimiser reads its own fields of them).
            template: The encoding actor.
            seed: The run's optimiser seed sequence.
            initial: The run's generation 0, ``(population, n_parameters)`` valid actor
                parameters (``LearnerConfig.init``).
            encoding: The run's gene encoding.
        """

    @classmethod
    def check_config(cls, config: LearnerConfig) -> None:
        """Raise ``ValueError`` if ``config`` cannot drive this optimiser (default: it can)."""
        return None

    @abc.abstractmethod
    def ask(self) -> FloatArray:
        """The current generation's genes, ``(population, n_genes)``, each row valid.

        Asking again before :meth:`tell` returns the same genes.
        """

    @abc.abstractmethod
    def tell(self, fitness: ArrayLike) -> None:
        """Report the fitness of :meth:`ask`'s genes and move to the next generation.

        Args:
            fitness: One finite value per row of :meth:`ask` (higher is better).

        Raises:
            ValueError: On a wrong length or a NaN or infinite value.
        """

    @abc.abstractmethod
    def settings(self) -> dict[str, Any]:
        """The JSON-safe keyword arguments that rebuild this optimiser (with template, seed)."""

    @abc.abstractmethod
    def progress(self) -> dict[str, Any]:
        """The JSON-safe part of the state that changes from generation to generation."""

    @abc.abstractmethod
    def restore(self, progress: dict[str, Any], generation: int) -> None:
        """Continue from :meth:`progress` output after ``generation`` generations."""

    def state_dict(self) -> dict[str, Any]:
        """JSON-safe state; :func:`optimizer_from_state_dict` restores it exactly."""
        return {
            "kind": self.kind,
            "seed": {
                "entropy": int(self.seed.entropy),  # type: ignore[arg-type]
                "spawn_key": [int(k) for k in self.seed.spawn_key],
            },
            "generation": self.generation,
            "settings": self.settings(),
            "progress": self.progress(),
        }

    @classmethod
    def from_state_dict(cls, state: dict[str, Any], template: FuzzyActor) -> Optimizer:
        """Rebuild from :meth:`state_dict` output and the same template.

        Raises:
            ValueError: If the state is malformed or does not fit the template.
            KeyError: If a part of the state is missing.
        """
        seed = np.random.SeedSequence(
            int(state["seed"]["entropy"]), spawn_key=tuple(state["seed"]["spawn_key"])
        )
        optimizer = cls(template, seed, **state["settings"])
        optimizer.restore(state["progress"], int(state["generation"]))
        return optimizer


def _encoding(template: FuzzyActor, encoding: Encoding | dict[str, Any] | None) -> Encoding:
    if isinstance(encoding, Encoding):
        return encoding
    return encoding_from_settings(template, encoding)


class GeneticOptimizer(Optimizer):
    """The paper's real-coded GA (:func:`fuzzy_agent.genetic.next_generation`).

    The GA breeds in the encoding's gene space (:mod:`fuzzy_agent.encodings`); :meth:`ask`
    returns the decoded actor parameters.

    Args:
        template: The encoding actor.
        seed: Seed sequence of the GA draws.
        initial: Generation 0, ``(population, n_parameters)`` valid actor parameters.
        p_c: Crossover probability per parent pair.
        p_m: Mutation probability per gene.
        sigma_fraction: Mutation standard deviation as a fraction of each gene's axis.
        elite: Fittest individuals copied unchanged (``0 <= elite < population``).
        selection: ``"roulette"`` (the paper's), ``"rank"`` or ``"tournament"``.
        tournament_size: Entrants per tournament (``"tournament"`` only, >= 1).
        encoding: The gene encoding (or its settings; default: the paper's).
    """

    kind = "ga"

    def __init__(
        self,
        template: FuzzyActor,
        seed: np.random.SeedSequence,
        *,
        initial: ArrayLike,
        p_c: float,
        p_m: float,
        sigma_fraction: float,
        elite: int,
        selection: str = "roulette",
        tournament_size: int = 2,
        encoding: Encoding | dict[str, Any] | None = None,
    ) -> None:
        super().__init__(template, seed)
        self.encoding = _encoding(template, encoding)
        self.initial = self._valid_population(initial)
        self.population = np.stack([self.encoding.encode(row) for row in self.initial])
        if selection not in SELECTION_KINDS:
            raise ValueError(f"selection must be one of {SELECTION_KINDS}, got {selection!r}")
        if isinstance(tournament_size, bool) or not isinstance(tournament_size, int):
            raise ValueError(f"tournament_size must be an integer >= 1, got {tournament_size!r}")
        if tournament_size < 1:
            raise ValueError(f"tournament_size must be an integer >= 1, got {tournament_size!r}")
        self.selection, self.tournament_size = selection, tournament_size
        check_probability("p_c", p_c)
        check_probability("p_m", p_m)
        if not 0 <= elite < self.population.shape[0]:
            raise ValueError(f"elite must be in 0..{self.population.shape[0] - 1}, got {elite}")
        self.p_c, self.p_m, self.elite = p_c, p_m, elite
        self.sigma_fraction = sigma_fraction
        self._sigma = self.encoding.sigmas(sigma_fraction)

    @classmethod
    def from_config(  # noqa: D102
        cls,
        config: LearnerConfig,
        template: FuzzyActor,
        seed: np.random.SeedSequence,
        initial: FloatArray,
        encoding: Encoding,
    ) -> GeneticOptimizer:
        return cls(
            template,
            seed,
            initial=initial,
            p_c=config.p_c,
            p_m=config.p_m,
            sigma_fraction=config.sigma_fraction,
            elite=config.elite,
            selection=config.selection,
            tournament_size=config.tournament_size,
            encoding=encoding,
        )

    def _valid_population(self, parameters: ArrayLike) -> FloatArray:
        population = np.array(parameters, dtype=np.float64)
        n_genes = self.template.parameters.size
        if population.ndim != 2 or population.shape[1] != n_genes:
            raise ValueError(
                f"initial population must be (population, {n_genes}), got {population.shape}"
            )
        for row in population:
            self.template.with_parameters(row)  # raises on an invalid actor
        return population

    def ask(self) -> FloatArray:  # noqa: D102
        if isinstance(self.encoding, PaperEncoding):
            return self.population.copy()  # genes are the parameters
        return np.stack([self.encoding.decode(row) for row in self.population])

    def tell(self, fitness: ArrayLike) -> None:  # noqa: D102
        f = _check_fitness(fitness, self.population.shape[0])
        self.population = next_generation(
            self.population,
            f,
            self.encoding,
            self.generator(self.generation),
            p_c=self.p_c,
            p_m=self.p_m,
            sigma=self._sigma,
            elite=self.elite,
            selection=self.selection,
            tournament_size=self.tournament_size,
        )
        self.generation += 1

    def settings(self) -> dict[str, Any]:  # noqa: D102
        return {
            "initial": [[float(v) for v in row] for row in self.initial],
            "p_c": self.p_c,
            "p_m": self.p_m,
            "sigma_fraction": self.sigma_fraction,
            "elite": self.elite,
            "selection": self.selection,
            "tournament_size": self.tournament_size,
            "encoding": self.encoding.settings(),
        }

    def progress(self) -> dict[str, Any]:  # noqa: D102
        return {"population": [[float(v) for v in row] for row in self.population]}

    def restore(self, progress: dict[str, Any], generation: int) -> None:  # noqa: D102
        population = np.array(progress["population"], dtype=np.float64)
        if population.shape != self.population.shape:
            raise ValueError(f"population shape {population.shape} != {self.population.shape}")
        for row in population:
            self.encoding.decode(row)  # raises on genes that are not a valid actor
        self.population, self.generation = population, generation


class _Normal:
    """``randn(*shape)`` for ``cma``, drawing from the Generator of the current generation."""

    def __init__(self) -> None:
        self.generator: np.random.Generator | None = None

    def __call__(self, *shape: int) -> FloatArray:
        if self.generator is None:
            raise RuntimeError("CMA-ES drew a random number outside ask() and tell()")
        return self.generator.standard_normal(shape)


class CMAESOptimizer(Optimizer):
    r"""CMA-ES in the repaired gene space, scaled to :math:`[0, 1]` per gene (module docstring).

    Args:
        template: The encoding actor.
        seed: Seed sequence of the sampling draws.
        mean: Initial distribution mean :math:`m_0`, as actor parameters (repaired first).
        population: Samples per generation, :math:`\lambda` (>= 3, as ``cma`` requires).
        sigma0: Initial step size :math:`\sigma_0` as a fraction of each gene's axis, in (0, 1].
        encoding: The gene encoding (or its settings; default: the paper's); CMA-ES
            searches its genes, scaled to [0, 1] by their bounds.
    """

    kind = "cmaes"

    def __init__(
        self,
        template: FuzzyActor,
        seed: np.random.SeedSequence,
        *,
        mean: ArrayLike,
        population: int,
        sigma0: float,
        encoding: Encoding | dict[str, Any] | None = None,
    ) -> None:
        import cma

        super().__init__(template, seed)
        self.encoding = _encoding(template, encoding)
        start = np.array(mean, dtype=np.float64)
        if start.shape != template.parameters.shape:
            raise ValueError(
                f"mean must have {template.parameters.size} genes, got shape {start.shape}"
            )
        start = PaperEncoding(template).repair(start)
        if isinstance(population, bool) or not isinstance(population, int) or population < 3:
            raise ValueError(f"CMA-ES population must be an integer >= 3, got {population!r}")
        if not (math.isfinite(sigma0) and 0 < sigma0 <= 1):
            raise ValueError(f"sigma0 must be in (0, 1], got {sigma0!r}")
        self.mean0, self.population_size, self.sigma0 = start, population, float(sigma0)
        self._low, self._high = self.encoding.bounds
        self._normal = _Normal()
        options = {
            "popsize": population,
            "CMA_mirrors": 0,  # mirrored samples are tracked by identity, which repair breaks
            "randn": self._normal,
            "seed": math.nan,  # never touch numpy's global random state
            "verbose": -10,  # silent, and no reading of a signals file in the working folder
            "verb_log": 0,  # no output files
            "verb_disp": 0,
        }
        genes0 = self.encoding.encode(start)
        self._es = cma.CMAEvolutionStrategy(self._scale(genes0), self.sigma0, options)
        self._version = str(cma.__version__)
        self._asked: FloatArray | None = None
        self.told: list[list[float]] = []
        """The fitness told for every generation so far (the state to replay)."""

    @classmethod
    def from_config(
        cls,
        config: LearnerConfig,
        template: FuzzyActor,
        seed: np.random.SeedSequence,
        initial: FloatArray,
        encoding: Encoding,
    ) -> CMAESOptimizer:
        """CMA-ES centred on the init actor, or on the random generation 0's centroid.

        With ``init="random"`` the mean is the centroid of ``initial``'s rows (repaired),
        else the init actor (its first row); the step size is ``config.cmaes_sigma0``.
        """
        mean = initial.mean(axis=0) if config.init == "random" else initial[0]
        return cls(
            template,
            seed,
            mean=mean,
            population=config.population,
            sigma0=config.cmaes_sigma0,
            encoding=encoding,
        )

    @classmethod
    def check_config(cls, config: LearnerConfig) -> None:  # noqa: D102
        if config.population < 3:
            raise ValueError(f"population must be >= 3 with CMA-ES, got {config.population}")

    def _scale(self, genes: FloatArray) -> FloatArray:
        return (genes - self._low) / (self._high - self._low)

    def ask(self) -> FloatArray:  # noqa: D102
        if self._asked is None:
            self._normal.generator = self.generator(self.generation)
            try:
                samples = self._es.ask()
            finally:
                self._normal.generator = None
            genes = [self._low + np.asarray(z) * (self._high - self._low) for z in samples]
            self._asked = np.stack([self.encoding.repair(x) for x in genes])
        if isinstance(self.encoding, PaperEncoding):
            return self._asked.copy()  # genes are the parameters
        return np.stack([self.encoding.decode(x) for x in self._asked])

    def tell(self, fitness: ArrayLike) -> None:  # noqa: D102
        f = _check_fitness(fitness, self.population_size)
        self.ask()
        assert self._asked is not None
        repaired = self._asked
        self._normal.generator = self.generator(self.generation)
        try:
            self._es.tell([self._scale(x) for x in repaired], (-f).tolist())
        finally:
            self._normal.generator = None
        self.told.append([float(v) for v in f])
        self._asked = None
        self.generation += 1

    @property
    def distribution_mean(self) -> FloatArray:
        """The current mean :math:`m_g` in gene units of the encoding (not repaired)."""
        return self._low + np.asarray(self._es.mean) * (self._high - self._low)

    def settings(self) -> dict[str, Any]:  # noqa: D102
        return {
            "mean": [float(v) for v in self.mean0],
            "population": self.population_size,
            "sigma0": self.sigma0,
            "encoding": self.encoding.settings(),
        }

    def progress(self) -> dict[str, Any]:  # noqa: D102
        return {"told": self.told, "cma_version": self._version}

    def restore(self, progress: dict[str, Any], generation: int) -> None:  # noqa: D102
        if progress["cma_version"] != self._version:
            raise ValueError(
                f"the state was written with cma {progress['cma_version']}, this is cma "
                f"{self._version}: CMA-ES cannot be restored exactly"
            )
        told: Sequence[Sequence[float]] = progress["told"]
        if generation != len(told) or self.generation != 0:
            raise ValueError(f"generation {generation} != {len(told)} told generations")
        for fitness in told:  # replaying is exact: the same draws and the same updates
            self.tell(fitness)


OPTIMIZERS: dict[str, type[Optimizer]] = {
    cls.kind: cls for cls in (GeneticOptimizer, CMAESOptimizer)
}
"""Optimiser classes by :attr:`Optimizer.kind`: the one list of optimisers (the config's
choices, ``--optimizer``, the checkpoint's kinds and the tests follow it)."""


def optimizer_from_state_dict(state: dict[str, Any], template: FuzzyActor) -> Optimizer:
    """Restore any optimiser from its :meth:`~Optimizer.state_dict`.

    Args:
        state: The saved state (its ``"kind"`` selects the class).
        template: The encoding actor the optimiser was built with.

    Returns:
        The optimiser, ready to :meth:`~Optimizer.ask` the next generation.

    Raises:
        ValueError: On an unknown kind or a malformed state.
    """
    kind = state.get("kind") if isinstance(state, dict) else None
    if kind not in OPTIMIZERS:
        raise ValueError(f"optimizer state kind must be one of {sorted(OPTIMIZERS)}, got {kind!r}")
    return OPTIMIZERS[kind].from_state_dict(state, template)
