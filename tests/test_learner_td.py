"""TD(lambda) critic learning (equations 5, 7, 8, 9) against values computed by hand.

States on the handcrafted partition, rule index i = 3 j + k (theta Right/Zero/Left,
d Small/Middle/Large):

- B = (0, 100):  theta Zero, d Middle             -> q4 = 1
- A = (0, 500):  mu_Middle = 2/3, mu_Large = 1/3  -> q4 = 2/3, q5 = 1/3
- C = (0, 2000): theta Zero, d Large              -> q5 = 1

Episode B -(r=0.1)-> A -(r=0.2)-> C -(r=1, terminal)-> end, with v4 = 0.2, v5 = 0.6,
beta = 0.5, gamma = 0.9, lambda = 0.5 (gamma lambda = 0.45).

By hand, both forms:
  step 1: V(B) = 0.2, V(A) = 2/3 0.2 + 1/3 0.6 = 1/3, eps = 0.1 + 0.3 - 0.2 = 0.2;
          e4 = 1 (paper: triggered; textbook: q4 = 1); v4 = 0.2 + 0.5 0.2 = 0.3.
  step 2: V(A) = 2/3 0.3 + 1/3 0.6 = 0.4, V(C) = 0.6, eps = 0.2 + 0.54 - 0.4 = 0.34.
    paper:    e4 = 0.45 + 1 = 1.45, e5 = 1;
              v4 = 0.3 + 0.5 0.34 (2/3) 1.45 = 0.4643333, v5 = 0.6 + 0.17 (1/3) = 0.6566667
    textbook: e4 = 0.45 + 2/3 = 1.1166667, e5 = 1/3;
              v4 = 0.3 + 0.17 1.1166667 = 0.4898333, v5 = 0.6566667
  step 3: V(C) = 0.6566667, terminal so eps = 1 - 0.6566667 = 0.3433333.
    paper:    e4 = 0.6525, e5 = 0.45 + 1 = 1.45; q4 = 0 so v4 stays 0.4643333;
              v5 = 0.6566667 + 0.5 0.3433333 1.45 = 0.9055833
    textbook: e4 = 1.1166667 0.45 = 0.5025, e5 = 0.15 + 1 = 1.15;
              v4 = 0.4898333 + 0.1716667 0.5025 = 0.5760958, v5 = 0.6566667 + 0.1716667 1.15
              = 0.8540833
  TD(0) (lambda = 0), either form: v4 = 0.3 -> 0.3 + 0.17 (2/3) = 0.4133333, v5 = 0.6566667
          -> 0.6566667 + 0.1716667 = 0.8283333.
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np
import pytest

from fuzzy_agent import FuzzyCritic, handcrafted_inputs
from fuzzy_agent.td import TRACE_THRESHOLD, TDLearner, td_error

B, A, C = (0.0, 100.0), (0.0, 500.0), (0.0, 2000.0)
EPISODE = [(B, 0.1, A, False), (A, 0.2, C, False), (C, 1.0, C, True)]


def make_critic() -> FuzzyCritic:
    values = np.zeros(9)
    values[4], values[5] = 0.2, 0.6
    return FuzzyCritic(handcrafted_inputs(), values)


def test_states_fire_the_rules_the_hand_computation_assumes() -> None:
    critic = make_critic()
    np.testing.assert_allclose(critic.strengths(np.array(B)), np.eye(9)[4])
    np.testing.assert_allclose(critic.strengths(np.array(A))[[4, 5]], [2 / 3, 1 / 3])
    np.testing.assert_allclose(critic.strengths(np.array(C)), np.eye(9)[5])


@pytest.mark.parametrize(
    ("form", "lam", "expected"),
    [
        ("paper", 0.5, [(0.3, 0.6), (0.4643333333, 0.6566666667), (0.4643333333, 0.9055833333)]),
        ("textbook", 0.5, [(0.3, 0.6), (0.4898333333, 0.6566666667), (0.5760958333, 0.8540833333)]),
        ("paper", 0.0, [(0.3, 0.6), (0.4133333333, 0.6566666667), (0.4133333333, 0.8283333333)]),
        ("textbook", 0.0, [(0.3, 0.6), (0.4133333333, 0.6566666667), (0.4133333333, 0.8283333333)]),
    ],
)
def test_three_steps_match_hand_computation(
    form: str, lam: float, expected: list[tuple[float, float]]
) -> None:
    critic = make_critic()
    learner = TDLearner(critic, beta=0.5, gamma=0.9, lam=lam, form=form)  # type: ignore[arg-type]
    errors = []
    for (state, reward, next_state, terminal), (v4, v5) in zip(EPISODE, expected, strict=True):
        errors.append(learner.step(np.array(state), reward, np.array(next_state), terminal))
        np.testing.assert_allclose(critic.consequents[[4, 5]], [v4, v5], atol=1e-9)
        others = np.delete(critic.consequents, [4, 5])
        assert np.all(others == 0.0)
    np.testing.assert_allclose(errors, [0.2, 0.34, 1 - 0.6566666667], atol=1e-9)


def test_paper_traces_count_triggers_textbook_traces_sum_strengths() -> None:
    paper = TDLearner(make_critic(), beta=0.0, gamma=0.9, lam=0.5, form="paper")
    textbook = TDLearner(make_critic(), beta=0.0, gamma=0.9, lam=0.5, form="textbook")
    for state, reward, next_state, terminal in EPISODE[:2]:
        paper.step(np.array(state), reward, np.array(next_state), terminal)
        textbook.step(np.array(state), reward, np.array(next_state), terminal)
    np.testing.assert_allclose(paper.traces[[4, 5]], [1.45, 1.0])
    np.testing.assert_allclose(textbook.traces[[4, 5]], [0.45 + 2 / 3, 1 / 3])
    paper.reset()
    assert np.all(paper.traces == 0.0)


def test_truncation_bootstraps_termination_does_not() -> None:
    assert td_error(1.0, 0.5, 2.0, 0.9, terminal=False) == pytest.approx(1.0 + 1.8 - 0.5)
    assert td_error(1.0, 0.5, 2.0, 0.9, terminal=True) == pytest.approx(0.5)
    critic = make_critic()
    learner = TDLearner(critic, beta=0.0, gamma=0.9, lam=0.0)
    assert learner.step(np.array(C), 0.0, np.array(C), False) == pytest.approx(0.9 * 0.6 - 0.6)
    assert learner.step(np.array(C), 0.0, np.array(C), True) == pytest.approx(-0.6)


def test_traces_below_threshold_are_dropped() -> None:
    learner = TDLearner(make_critic(), beta=0.0, gamma=1.0, lam=0.5, form="textbook")
    learner.step(np.array(B), 0.0, np.array(C), False)  # e4 = 1
    for k in range(1, 14):  # 0.5 ** 13 = 1.2e-4 >= 1e-4: kept
        learner.step(np.array(C), 0.0, np.array(C), False)
        assert learner.traces[4] == pytest.approx(0.5**k)
    learner.step(np.array(C), 0.0, np.array(C), False)  # 0.5 ** 14 = 6.1e-5 < 1e-4
    assert TRACE_THRESHOLD > 0.5**14 and learner.traces[4] == 0.0


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"beta": -0.1}, "beta"),
        ({"gamma": 1.5}, "gamma"),
        ({"lam": -0.01}, "lam"),
        ({"form": "sutton"}, "td form must be one of"),
    ],
)
def test_bad_parameters_are_named(kwargs: dict[str, object], match: str) -> None:
    arguments: dict[str, object] = {"beta": 0.1, "gamma": 0.9, "lam": 0.5, "form": "paper"}
    arguments.update(kwargs)
    with pytest.raises(ValueError, match=match):
        TDLearner(make_critic(), **arguments)  # type: ignore[arg-type]


def test_parameter_limits_are_allowed_and_messages_are_exact() -> None:
    for gamma, lam, threshold in ((0.0, 0.0, 0.0), (1.0, 1.0, 1.0)):
        TDLearner(make_critic(), beta=0.0, gamma=gamma, lam=lam, trace_threshold=threshold)
    cases = [
        ({"beta": np.inf}, "beta (critic learning rate) must be finite and >= 0, got inf"),
        ({"gamma": -0.5}, "gamma (discount) must be in [0, 1], got -0.5"),
        ({"lam": 1.5}, "lam (trace decay lambda) must be in [0, 1], got 1.5"),
        ({"lam": 2.0}, "lam (trace decay lambda) must be in [0, 1], got 2.0"),
        ({"form": "sutton"}, "td form must be one of ('paper', 'textbook'), got 'sutton'"),
        ({"trace_threshold": np.inf}, "trace_threshold must be finite and >= 0, got inf"),
        ({"trace_threshold": -1e-3}, "trace_threshold must be finite and >= 0, got -0.001"),
    ]
    for kwargs, message in cases:
        arguments: dict[str, object] = {"beta": 0.1, "gamma": 0.9, "lam": 0.5}
        arguments.update(kwargs)
        with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
            TDLearner(make_critic(), **arguments)  # type: ignore[arg-type]


def test_a_terminal_next_state_is_never_evaluated() -> None:
    """V(S') = 0 at a termination, so even a next state the critic cannot read is fine."""
    learner = TDLearner(make_critic(), beta=0.5, gamma=0.9, lam=0.0)
    eps = learner.step(np.array(B), 1.0, np.array([np.nan, np.nan]), True)
    assert eps == pytest.approx(1.0 - float(make_critic().value(np.array(B))))


def test_a_trace_equal_to_the_threshold_is_kept() -> None:
    learner = TDLearner(
        make_critic(), beta=0.0, gamma=1.0, lam=0.5, form="textbook", trace_threshold=0.25
    )
    learner.step(np.array(B), 0.0, np.array(C), False)  # e4 = 1
    learner.step(np.array(C), 0.0, np.array(C), False)  # 0.5
    learner.step(np.array(C), 0.0, np.array(C), False)  # 0.25: not below the threshold
    assert learner.traces[4] == 0.25
    learner.step(np.array(C), 0.0, np.array(C), False)  # 0.125 < 0.25
    assert learner.traces[4] == 0.0


def checked_step(
    learner: TDLearner, state: Any, reward: float, next_state: Any, terminal: bool
) -> float:
    """The step through the critic's checked batch functions (the fast path's reference)."""
    critic = learner.critic
    q = critic.strengths(np.asarray(state, dtype=np.float64))
    value = float(q @ critic.consequents)
    next_value = 0.0 if terminal else float(critic.value(np.asarray(next_state, np.float64)))
    eps = td_error(reward, value, next_value, learner.gamma, terminal)
    traces = learner.traces
    traces *= learner.gamma * learner.lam
    traces[traces < learner.trace_threshold] = 0.0
    if learner.form == "paper":
        traces += q > 0.0
        step = learner.beta * eps * q * traces
    else:
        traces += q
        step = learner.beta * eps * traces
    critic.consequents += step
    return eps


@pytest.mark.parametrize("form", ["paper", "textbook"])
def test_the_scalar_step_gives_the_checked_steps_bits(form: str) -> None:
    """The learner's hot path (one state, finite) equals the batch functions bit for bit."""
    from fuzzy_agent.encodings import PaperEncoding
    from fuzzy_agent.handcrafted import handcrafted_actor

    rng = np.random.default_rng(5)
    encoding = PaperEncoding(handcrafted_actor())
    for trial in range(12):
        inputs = handcrafted_inputs() if trial == 0 else handcrafted_actor().with_parameters(
            encoding.decode(encoding.random(rng))).inputs  # fmt: skip
        critic = FuzzyCritic(inputs, rng.normal(0.0, 2.0, 9))
        fast = TDLearner(critic.copy(), beta=0.3, gamma=0.9, lam=0.7, form=form)  # type: ignore[arg-type]
        slow = TDLearner(critic.copy(), beta=0.3, gamma=0.9, lam=0.7, form=form)  # type: ignore[arg-type]
        # Observations as the env gives them (float32), edges included: the pan limits and
        # beyond, 0 pixels, breakpoints' neighbourhoods, the image size and beyond.
        states = np.stack([rng.choice([-1.7, -1.6, 0.0, 1.6, 1.7, *rng.uniform(-1.7, 1.7, 5)], 400),
                           rng.choice([0.0, 1.0, 5280.0, 6000.0, *rng.uniform(0, 5300, 5)], 400)],
                          axis=1).astype(np.float32)  # fmt: skip
        for i in range(len(states) - 1):
            terminal = i % 40 == 39
            reward = float(rng.uniform(0.0, 0.3))
            expected = checked_step(slow, states[i], reward, states[i + 1], terminal)
            assert fast.step(states[i], reward, states[i + 1], terminal) == expected
            assert fast.critic.consequents.tobytes() == slow.critic.consequents.tobytes()
            assert fast.traces.tobytes() == slow.traces.tobytes()
            if terminal:
                fast.reset()
                slow.reset()


def test_a_bad_state_still_gets_the_checked_paths_error() -> None:
    learner = TDLearner(make_critic(), beta=0.5, gamma=0.9, lam=0.5)
    with pytest.raises(ValueError, match="finite"):
        learner.step((0.0, float("nan")), 0.1, A, False)
    with pytest.raises(ValueError, match="finite"):
        learner.step(A, 0.1, (float("inf"), 0.0), False)
    with pytest.raises(ValueError, match="shape"):
        learner.step((0.0, 1.0, 2.0), 0.1, A, False)
