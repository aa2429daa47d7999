r"""The course's locked evaluation: grader-held seeds and an env that cannot be reseeded.

In the style of Charles University's NPFL139 ``EvaluationEnv``: the grader builds a
:class:`LockedEvaluationEnv` once, with its seeds; every ``reset()`` starts the next
evaluation episode from the next seed, a fixed number of episodes in all, and when the
last one ends the env prints the mean return :math:`\pm` its standard deviation, the
success rate and the commands to the ball. Reseeding (``reset(seed=...)``) and reaching
the env underneath (``.unwrapped``, ``.env``) are refused with a :class:`LockedEnvError`
that says why, so a policy cannot pick easier balls or read the simulator's state.

It guards against accidents and casual peeking within one process. The grader does not
rely on it against a determined student: it runs the locked env in its own process and
never lets the submission's code into that process (:mod:`course.sandbox`); the policies
it evaluates are rebuilt from data (a controller's JSON, a model's weights).

**Which seeds.** :func:`grader_seeds` reads, in this order:

1. an explicit file (``--seeds-file`` of ``python -m course.grade``);
2. the environment variable :data:`SEEDS_ENV_VAR` (``AIBO_GRADER_SEEDS``): either the
   seeds themselves (``"17,42,1001"``) or the path of a seed file;
3. the **public seeds** :func:`public_seeds`: the project's held-out evaluation seeds
   ``EVAL_SEED_BASE + i`` (:func:`envs.evaluation.evaluation_seeds`). Students develop
   against these; a teacher keeps the grading seeds private in a file or the variable.

A seed file holds integers separated by whitespace or commas; ``#`` starts a comment.
:func:`seeds_hash` (SHA-256 of the seeds as text) identifies a seed set in results files
without revealing it. Private seeds must lie outside :data:`TRAINING_SEEDS`, where the
assignments train (a2's recorded episodes, a3's tuning episodes, a student's training
resets) and outside the public seeds: :func:`seeds_problems` says which do not, and the
grader refuses such a set; :func:`private_seeds` draws a good one
(``python -m course.seeds``).
"""

from __future__ import annotations

import hashlib
import math
import os
import re
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

import envs
from aibo_common.spec import EVAL_SEED_BASE
from envs.evaluation import EpisodeResult, EvaluationResult, evaluation_seeds, start_episode

__all__ = [
    "PRIVATE_SEED_RANGE",
    "PUBLIC_SEED_COUNT",
    "SEEDS_ENV_VAR",
    "TRAINING_SEEDS",
    "LockedEnvError",
    "LockedEvaluationEnv",
    "evaluate_locked",
    "grader_seeds",
    "parse_seeds",
    "private_seeds",
    "public_seeds",
    "seeds_hash",
    "seeds_problems",
]

SEEDS_ENV_VAR = "AIBO_GRADER_SEEDS"
"""Environment variable holding the grader's seeds, or the path of a seed file."""

TRAINING_SEEDS = range(EVAL_SEED_BASE)
"""Reset seeds the assignments train on (every assignment: below ``EVAL_SEED_BASE``)."""
PUBLIC_SEED_COUNT = 1000
"""Public seeds ``EVAL_SEED_BASE .. EVAL_SEED_BASE + 999`` that students may evaluate on."""
PRIVATE_SEED_RANGE = range(EVAL_SEED_BASE + PUBLIC_SEED_COUNT, 2**31)
"""Where :func:`private_seeds` draws from: neither training nor public seeds."""

_SEED_SEPARATORS = re.compile(r"[\s,]+")


class LockedEnvError(RuntimeError):
    """An operation the locked evaluation env refuses (reseeding, unwrapping, extra episodes)."""


def public_seeds(n_episodes: int) -> list[int]:
    """The documented public seeds: the project's held-out evaluation seeds.

    Args:
        n_episodes: How many (``>= 1``).

    Returns:
        ``[EVAL_SEED_BASE, EVAL_SEED_BASE + 1, ...]``, ``n_episodes`` of them.
    """
    return evaluation_seeds(n_episodes)


def parse_seeds(text: str, where: str = "seeds") -> list[int]:
    """Parse integers separated by whitespace or commas (``#`` comments allowed).

    Args:
        text: The seeds as text.
        where: Names the source in error messages (a file name, the variable).

    Returns:
        The seeds, in order.

    Raises:
        ValueError: If a token is not a non-negative integer, a seed repeats, or there is none.
    """
    lines = [line.split("#", 1)[0] for line in text.splitlines()]
    tokens = [t for t in _SEED_SEPARATORS.split(" ".join(lines)) if t]
    seeds = []
    for token in tokens:
        if not token.isdigit():
            raise ValueError(f"{where}: {token!r} is not a seed; seeds are integers >= 0")
        seeds.append(int(token))
    if not seeds:
        raise ValueError(f"{where}: no seeds found (expected integers separated by , or spaces)")
    if len(set(seeds)) != len(seeds):
        repeated = sorted({s for s in seeds if seeds.count(s) > 1})
        raise ValueError(f"{where}: seeds must be distinct, repeated: {repeated}")
    return seeds


def seeds_problems(seeds: Sequence[int]) -> list[str]:
    """Why ``seeds`` make a poor private set (an empty list when they are fine).

    Args:
        seeds: Candidate grading seeds.

    Returns:
        One sentence per kind of problem: training seeds (:data:`TRAINING_SEEDS`, where
        every assignment trains), public seeds (which students evaluate on), seeds too
        large for ``reset``.
    """
    problems = []
    training = [s for s in seeds if s in TRAINING_SEEDS]
    if training:
        problems.append(
            f"{len(training)} seeds (first {training[0]}) are training seeds of the "
            f"assignments (0 .. {TRAINING_SEEDS.stop - 1})"
        )
    public = [s for s in seeds if EVAL_SEED_BASE <= s < PRIVATE_SEED_RANGE.start]
    if public:
        problems.append(
            f"{len(public)} seeds (first {public[0]}) are public seeds "
            f"({EVAL_SEED_BASE} .. {PRIVATE_SEED_RANGE.start - 1}) that students evaluate on"
        )
    large = [s for s in seeds if s >= 2**63]
    if large:
        problems.append(f"{len(large)} seeds (first {large[0]}) exceed 2**63 - 1")
    return problems


def private_seeds(count: int, rng: np.random.Generator | None = None) -> list[int]:
    """Draw ``count`` distinct private grading seeds from :data:`PRIVATE_SEED_RANGE`.

    Args:
        count: How many (``>= 1``).
        rng: The generator (default: seeded from the operating system's entropy).

    Returns:
        Distinct seeds, none a training or a public seed.
    """
    if count < 1:
        raise ValueError(f"count must be >= 1, got {count}")
    generator = rng if rng is not None else np.random.default_rng()
    drawn = generator.choice(
        PRIVATE_SEED_RANGE.stop - PRIVATE_SEED_RANGE.start, size=count, replace=False
    )
    return [int(PRIVATE_SEED_RANGE.start + d) for d in drawn]


def grader_seeds(
    n_episodes: int,
    seeds_file: str | os.PathLike[str] | None = None,
    *,
    guard: bool = False,
) -> list[int]:
    """The grader's evaluation seeds: the first ``n_episodes`` of the configured set.

    Args:
        n_episodes: Episodes to evaluate (``>= 1``).
        seeds_file: A seed file; overrides :data:`SEEDS_ENV_VAR`.
        guard: Also refuse a configured set that :func:`seeds_problems` finds training
            seeds in, and a seed file the sandbox would let submissions read (the grader's
            setting).

    Returns:
        ``n_episodes`` seeds from the file, else the variable, else :func:`public_seeds`.

    Raises:
        ValueError: If the configured set has fewer than ``n_episodes`` seeds, is
            malformed, or (with ``guard``) is unsafe.
        FileNotFoundError: If a named seed file does not exist.
    """
    if n_episodes < 1:
        raise ValueError(f"n_episodes must be >= 1, got {n_episodes}")
    value = os.environ.get(SEEDS_ENV_VAR, "").strip()
    path: Path | None = None
    if seeds_file is not None:
        path = Path(seeds_file)
        seeds = parse_seeds(_read_seed_file(path), str(seeds_file))
    elif value and not _SEED_SEPARATORS.sub("", value).isdigit():
        path = Path(value)
        if not path.is_file():
            raise FileNotFoundError(f"{SEEDS_ENV_VAR}={value!r}: neither seeds nor a seed file")
        seeds = parse_seeds(_read_seed_file(path), str(path))
    elif value:
        seeds = parse_seeds(value, SEEDS_ENV_VAR)
    else:
        return public_seeds(n_episodes)
    if len(seeds) < n_episodes:
        raise ValueError(f"{n_episodes} episodes need {n_episodes} seeds, the set has {len(seeds)}")
    if guard:
        from course.sandbox import check_outside_sandbox

        if path is not None:
            check_outside_sandbox(path, "the seeds file")
        training = [s for s in seeds[:n_episodes] if s in TRAINING_SEEDS]
        if training:
            raise ValueError(
                f"seed {training[0]} is a training seed of the assignments (0 .. "
                f"{TRAINING_SEEDS.stop - 1}): grade on seeds >= {EVAL_SEED_BASE} "
                "(python -m course.seeds new draws private ones)"
            )
    return seeds[:n_episodes]


def _read_seed_file(path: Path) -> str:
    if not path.is_file():
        raise FileNotFoundError(f"seed file {str(path)!r} does not exist or is not a file")
    if path.stat().st_size > 2**20:
        raise ValueError(f"seed file {str(path)!r} is over 1 MiB")
    try:
        return path.read_text()
    except UnicodeDecodeError:
        raise ValueError(f"seed file {str(path)!r} is not text") from None


def seeds_hash(seeds: Sequence[int]) -> str:
    """SHA-256 (hex) of the seeds written as ``"s1,s2,..."``: names a seed set, hides it."""
    return hashlib.sha256(",".join(str(int(s)) for s in seeds).encode()).hexdigest()


class LockedEvaluationEnv(gym.Env[NDArray[np.float32], np.int64]):
    """``AiboApproachBall-v0`` for grading: fixed seeds, fixed episode count, no unwrapping.

    Each ``reset()`` (without arguments) starts the next of ``len(seeds)`` episodes from
    its seed. When an episode ends the env records it; when the last one ends it prints
    the summary (see :meth:`summary_line`) unless ``verbose=False``.

    Args:
        seeds: One reset seed per evaluation episode (the grader's, see :func:`grader_seeds`).
        env_kwargs: ``gym.make`` keyword arguments (the standard protocol uses none).
        verbose: Print the summary after the last episode.
        env_id: The env (``AiboApproachBall-v0``; its twin for a4's learning check).

    Raises:
        ValueError: If ``seeds`` is empty.
    """

    def __init__(
        self,
        seeds: Sequence[int],
        env_kwargs: dict[str, Any] | None = None,
        *,
        verbose: bool = True,
        env_id: str = envs.ENV_ID,
    ) -> None:
        if len(seeds) == 0:
            raise ValueError("a LockedEvaluationEnv needs at least one seed")
        self.__env = gym.make(env_id, **(env_kwargs or {}))
        self.__seeds = tuple(int(s) for s in seeds)
        self.__verbose = verbose
        self.__episode = -1
        self.__running = False
        self.__return = 0.0
        self.__length = 0
        self.__results: list[EpisodeResult] = []
        self.observation_space = self.__env.observation_space
        self.action_space = self.__env.action_space
        self.metadata = dict(self.__env.metadata)
        self.spec = self.__env.spec

    def _refuse(self, what: str) -> NoReturn:
        raise LockedEnvError(
            f"{what} is refused: this is the locked evaluation env; the grader seeded it "
            f"once with {len(self.__seeds)} episodes. Call reset() without arguments and "
            "step(action) only; develop with gym.make(...) instead."
        )

    @property
    def unwrapped(self) -> NoReturn:
        """Refused: the simulator underneath is not for the policy to see."""
        self._refuse("access to .unwrapped")

    @property
    def env(self) -> NoReturn:
        """Refused: no wrapped env is exposed."""
        self._refuse("access to .env")

    @property
    def seeds_hash(self) -> str:
        """:func:`seeds_hash` of this env's seeds."""
        return seeds_hash(self.__seeds)

    @property
    def n_episodes(self) -> int:
        """The fixed number of evaluation episodes."""
        return len(self.__seeds)

    @property
    def results(self) -> EvaluationResult:
        """The finished episodes so far, in order."""
        return EvaluationResult(tuple(self.__results))

    @property
    def done(self) -> bool:
        """Whether every evaluation episode has finished."""
        return len(self.__results) == len(self.__seeds)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Start the next evaluation episode from its grader seed.

        Raises:
            LockedEnvError: With a ``seed`` or ``options``, before the running episode has
                ended, or after the last episode.
        """
        if seed is not None:
            self._refuse(f"reset(seed={seed!r}) (reseeding)")
        if options:
            self._refuse(f"reset(options={options!r})")
        if self.__running:
            raise LockedEnvError(
                f"episode {self.__episode + 1} of {len(self.__seeds)} is still running: "
                "step until terminated or truncated before reset()"
            )
        if self.done:
            raise LockedEnvError(f"all {len(self.__seeds)} evaluation episodes are done")
        self.__episode += 1
        self.__running, self.__return, self.__length = True, 0.0, 0
        return self.__env.reset(seed=self.__seeds[self.__episode])

    def step(self, action: Any) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """Execute one command of the running episode (records it when it ends).

        Raises:
            LockedEnvError: If no episode is running.
        """
        if not self.__running:
            raise LockedEnvError("no episode is running: call reset() first")
        observation, reward, terminated, truncated, info = self.__env.step(action)
        self.__return += float(reward)
        self.__length += 1
        if terminated or truncated:
            self.__running = False
            steps = int(info["commands_to_success"])
            self.__results.append(
                EpisodeResult(
                    seed=self.__seeds[self.__episode],
                    success=bool(info["is_success"]),
                    commands_to_ball=steps if steps >= 0 else None,
                    length=self.__length,
                    episode_return=self.__return,
                    fell=bool(info["fell"]),
                )
            )
            if self.done and self.__verbose:
                print(self.summary_line())
        return observation, float(reward), bool(terminated), bool(truncated), info

    def summary_line(self) -> str:
        """``"Evaluation of N episodes: mean return R +- S, success P %, commands C +- D"``."""
        result = self.results
        if not result.episodes:
            return "Evaluation: no episode finished yet"
        returns = [e.episode_return for e in result.episodes]
        commands = (
            f"{result.mean_commands_to_ball:.1f} +- {result.std_commands_to_ball:.1f}"
            if not math.isnan(result.mean_commands_to_ball)
            else "n/a (never reached)"
        )
        return (
            f"Evaluation of {len(returns)} episodes: mean return {np.mean(returns):.2f} "
            f"+- {np.std(returns):.2f}, success {100 * result.success_rate:.1f} %, "
            f"commands to ball {commands}"
        )

    def render(self) -> Any:
        """Render through the env underneath (only if it was made with a ``render_mode``)."""
        return self.__env.render()

    def close(self) -> None:
        """Close the env underneath."""
        self.__env.close()


def evaluate_locked(
    policy: Callable[[NDArray[np.float32]], Any],
    seeds: Sequence[int],
    env_kwargs: dict[str, Any] | None = None,
    *,
    verbose: bool = True,
    env_id: str = envs.ENV_ID,
) -> EvaluationResult:
    """Run a deterministic policy through a :class:`LockedEvaluationEnv` on ``seeds``.

    Args:
        policy: Observation ``[theta, d]`` -> command index; a policy with memory
            (a ``reset()`` method, e.g. :class:`envs.memory.MemoryPolicy`) is reset at
            each episode's start.
        seeds: The evaluation seeds (one episode each).
        env_kwargs: ``gym.make`` keyword arguments (none for the standard protocol).
        verbose: Print the summary line at the end.
        env_id: The env to evaluate in.

    Returns:
        The per-episode results (the same as :func:`envs.evaluation.evaluate_policy` on
        those seeds).
    """
    env = LockedEvaluationEnv(seeds, env_kwargs, verbose=verbose, env_id=env_id)
    try:
        while not env.done:
            observation, _ = env.reset()
            start_episode(policy)  # a policy with memory (a reset() method) starts afresh
            while True:
                observation, _, terminated, truncated, _ = env.step(policy(observation))
                if terminated or truncated:
                    break
        return env.results
    finally:
        env.close()
