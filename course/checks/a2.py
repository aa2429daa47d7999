r"""Assignment 2: the fuzzy critic, TD(:math:`\lambda`) with eligibility traces in both forms.

Submission: ``submission.py`` with

- ``td_step(critic, traces, state, reward, next_state, terminal, *, beta, gamma, lam,
  form) -> float``: one update of ``critic.consequents`` and ``traces`` in place, the
  paper's form (equations 8-9) or the textbook one, returning the TD error. Graded
  against :class:`fuzzy_agent.td.TDLearner` on fixed transitions, step by step, to
  :data:`ATOL`.
- ``train_critic(trajectories, *, gamma) -> FuzzyCritic``: a critic learned from
  recorded episodes of the handcrafted controller; on the grader's episodes its values
  must predict the discounted returns with a mean absolute error of at most
  :data:`RETURN_TOLERANCE`, and clearly better than the best constant.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from aibo_common.spec import CAMERA_PIXELS, PAN_LIMIT
from course.checks import critic_from
from course.grading import Assignment, Check, CheckFailed, Context
from course.trajectories import Trajectory, collect_trajectories, discounted_returns
from fuzzy_agent import FuzzyCritic, as_policy, handcrafted_actor
from fuzzy_agent.io import to_dict
from fuzzy_agent.td import TDLearner

ATOL = 1e-9
"""Largest allowed difference to the reference values (TD error, traces, consequents)."""
LAMBDAS = (0.0, 0.5, 0.9, 1.0)
"""Trace decays of the fixed-transition check."""
BETA = 0.1
"""Learning rate of the fixed-transition check."""
FIXED_GAMMA = 0.95
"""Discount of the fixed-transition check."""
FIXED_SEED = 2002
"""Seed of the fixed transitions."""
FIXED_EPISODES = (6, 30, 4)
"""Lengths of the fixed episodes (the last transition of each is terminal).

The second sweeps theta from right to left, so the rules on the right stop firing and
their traces decay below ``TRACE_THRESHOLD``."""

CRITIC_ENDING = "terminate"
"""Episode ending of the critic's episodes: the paper's trial, no absorbing bonus.

With the absorbing bonus the return is dominated by the overshoot of the last ball size,
which no critic of ``[theta, d]`` can predict."""
CRITIC_GAMMA = 0.9
"""Discount of the critic's returns: short enough that the return depends on the state."""
TRAINING_SEEDS = tuple(range(40))
"""Reset seeds of the training episodes handed to ``train_critic`` (below EVAL_SEED_BASE)."""
RETURN_TOLERANCE = 0.1
"""Largest mean absolute error of ``V(S_t)`` against ``G_t`` (the reference gets ~0.07)."""
CONSTANT_RATIO = 0.7
"""The critic's error must be below this share of the best constant predictor's."""


def fixed_transitions() -> list[list[tuple[np.ndarray, float, np.ndarray, bool]]]:
    """Deterministic synthetic episodes: states across the whole input space, many unseen balls."""
    rng = np.random.default_rng(FIXED_SEED)
    episodes = []
    for index, length in enumerate(FIXED_EPISODES):
        theta = rng.uniform(-PAN_LIMIT, PAN_LIMIT, length + 1)
        if index == 1:
            theta.sort()
        size = np.where(rng.random(length + 1) < 0.3, 0.0, np.exp(rng.uniform(0, 8, length + 1)))
        states = np.stack([theta, np.minimum(size, CAMERA_PIXELS)], axis=1)
        rewards = states[1:, 1] / CAMERA_PIXELS
        episodes.append(
            [(states[t], float(rewards[t]), states[t + 1], t == length - 1) for t in range(length)]
        )
    return episodes


def _start_critic() -> FuzzyCritic:
    values = np.random.default_rng(FIXED_SEED + 1).uniform(0.0, 1.0, 9)
    return FuzzyCritic(handcrafted_actor().inputs, values)


def _compare(name: str, got: Any, expected: Any, where: str) -> None:
    try:
        got_array = np.asarray(got, dtype=float)
    except (TypeError, ValueError):
        raise CheckFailed(f"{where}: {name} is not numbers") from None
    expected_array = np.asarray(expected, dtype=float)
    if got_array.shape != expected_array.shape:
        raise CheckFailed(
            f"{where}: {name} has shape {got_array.shape}, expected {expected_array.shape}"
        )
    difference = np.abs(got_array - expected_array)
    if not np.all(difference <= ATOL):
        worst = int(np.argmax(difference))
        raise CheckFailed(
            f"{where}: {name} off by {difference.max():.3g} (at index {worst}: got "
            f"{got_array.ravel()[worst]:.6g}, expected {expected_array.ravel()[worst]:.6g})"
        )


def _steps(answer: Any, expected: int, where: str) -> list[dict[str, Any]]:
    if not isinstance(answer, list) or len(answer) != expected:
        raise CheckFailed(f"{where}: expected {expected} steps back from td_step")
    for step in answer:
        if not isinstance(step, dict) or set(step) != {"eps", "traces", "consequents"}:
            raise CheckFailed(f"{where}: malformed step record")
    return answer


def check_form(form: str) -> Callable[[Context], str]:
    """The check that ``td_step`` reproduces :class:`TDLearner` in ``form``.

    The submission runs ``td_step`` over the fixed transitions in its process and sends
    back every step's TD error, traces and consequents; the grader computes the
    reference in its own and compares them step by step.
    """

    def run(context: Context) -> str:
        episodes = fixed_transitions()
        sent = [
            [
                {"state": s.tolist(), "reward": r, "next_state": n.tolist(), "terminal": d}
                for s, r, n, d in episode
            ]
            for episode in episodes
        ]
        total = sum(len(episode) for episode in episodes)
        steps = 0
        for lam in LAMBDAS:
            answer = context.call(
                "td_steps", form=form, start_critic=to_dict(_start_critic()), episodes=sent,
                beta=BETA, gamma=FIXED_GAMMA, lam=lam,
            )  # fmt: skip
            student = iter(_steps(answer, total, f"form {form!r}, lambda {lam}"))
            reference = TDLearner(_start_critic(), BETA, FIXED_GAMMA, lam, form)  # type: ignore[arg-type]
            for index, episode in enumerate(episodes):
                reference.reset()
                for t, (state, reward, next_state, terminal) in enumerate(episode):
                    where = f"form {form!r}, lambda {lam}, episode {index + 1}, step {t + 1}"
                    got = next(student)
                    expected = reference.step(state, reward, next_state, terminal)
                    if got["eps"] is None:
                        raise CheckFailed(f"{where}: td_step returned None, not the TD error")
                    _compare("the TD error", got["eps"], expected, where)
                    _compare("the traces", got["traces"], reference.traces, where)
                    _compare(
                        "the consequents", got["consequents"], reference.critic.consequents, where
                    )
                    steps += 1
        return f"{steps} steps match fuzzy_agent.td to {ATOL:g} (lambda in {list(LAMBDAS)})"

    return run


def _errors(critic: FuzzyCritic, trajectories: list[Trajectory]) -> tuple[np.ndarray, np.ndarray]:
    values, returns = [], []
    for trajectory in trajectories:
        if trajectory.terminated:  # a truncated episode's return is unknown past the cut
            values.append(np.atleast_1d(critic.value(trajectory.states[:-1])))
            returns.append(discounted_returns(trajectory, CRITIC_GAMMA))
    return np.concatenate(values), np.concatenate(returns)


def check_predicts_returns(context: Context) -> tuple[str, dict[str, float]]:
    """``train_critic`` learns values within :data:`RETURN_TOLERANCE` of the grader's returns."""
    policy = as_policy(handcrafted_actor())
    env_kwargs = {"episode_ending": CRITIC_ENDING}
    training = collect_trajectories(policy, TRAINING_SEEDS, env_kwargs)
    sent = [
        {"states": t.states.tolist(), "rewards": t.rewards.tolist(), "terminated": t.terminated}
        for t in training
    ]
    answer = context.call("train_critic", trajectories=sent, gamma=CRITIC_GAMMA)
    critic = critic_from(answer, "train_critic(...)'s critic")
    held_out = collect_trajectories(policy, context.seeds, env_kwargs)
    values, returns = _errors(critic, held_out)
    if returns.size == 0:
        raise CheckFailed("no grader episode terminated: cannot score the critic")
    mae = float(np.mean(np.abs(values - returns)))
    training_returns = np.concatenate([discounted_returns(t, CRITIC_GAMMA) for t in training])
    constant = float(np.mean(np.abs(returns - np.median(training_returns))))
    verdict = (
        f"mean |V(S_t) - G_t| = {mae:.3f} over {returns.size} states of {len(held_out)} "
        f"episodes (tolerance {RETURN_TOLERANCE}; the best constant: {constant:.3f})"
    )
    if mae > RETURN_TOLERANCE or mae > CONSTANT_RATIO * constant:
        raise CheckFailed(verdict)
    return verdict, {"critic mean absolute error": mae}


ASSIGNMENT = Assignment(
    id="a2",
    title="The fuzzy critic: TD(lambda) with eligibility traces",
    checks=(
        Check("td_step, the paper's form (equations 8-9)", 3, 60, check_form("paper")),
        Check("td_step, the textbook form", 3, 60, check_form("textbook")),
        Check("train_critic predicts the returns", 4, 300, check_predicts_returns),
    ),
    default_episodes=30,
)
# Assignment 2 evaluates no policy: it writes no results file.
