"""Actor (equation 2), critic (equation 6), rule table, output axis, and the actor as a policy."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aibo_common import spec
from fuzzy_agent import (
    FuzzyActor,
    FuzzyCritic,
    InputVariable,
    RuleTable,
    SingletonOutput,
    handcrafted_actor,
    load_policy,
    save,
)
from fuzzy_agent.policy import as_policy, check_observation_inputs
from fuzzy_agent.variables import repair_partition

FIRST = InputVariable.from_breakpoints("s1", 0.0, 1.0, ("A", "B"), [0.2, 0.6])
SECOND = InputVariable.from_breakpoints("s2", 0.0, 10.0, ("X", "Y", "Z"), [2.0, 4.0, 6.0, 8.0])
OUTPUT = SingletonOutput("out", ("low", "mid", "high"), np.array([-1.0, 0.0, 3.0]))
RULES = np.array([[0, 1, 2], [2, 2, 0]])


def small_actor() -> FuzzyActor:
    return FuzzyActor((FIRST, SECOND), OUTPUT, RULES)


def test_crisp_output_by_hand() -> None:
    actor = small_actor()
    # s1 = 0.4: mu_A = 0.5, mu_B = 0.5; s2 = 3: mu_X = 0.5, mu_Y = 0.5
    # alphas all 0.5 for rules (A,X)->-1, (A,Y)->0, (B,X)->3, (B,Y)->3: a = 5 / 4
    assert actor.crisp((0.4, 3.0)) == pytest.approx(1.25)
    # s1 = 0.3 (mu_A 0.75, mu_B 0.25), s2 = 5 (Y core): a = (0.75 * 0 + 0.25 * 3) / 1
    assert actor.crisp((0.3, 5.0)) == pytest.approx(0.75)
    # cores and clamping: s1 = -9 -> A, s2 = 99 -> Z
    assert actor.crisp((-9.0, 99.0)) == 3.0
    assert actor.command((-9.0, 99.0)) == 2
    assert actor.command((0.4, 3.0)) == 1  # 1.25 is nearer 0 than 3


def test_nearest_singleton_tie_goes_to_first_listed() -> None:
    output = SingletonOutput("out", ("b", "a"), np.array([1.0, 0.0]))
    assert output.nearest(0.5) == 0
    assert output.nearest_batch([0.5, 0.49, 0.51]).tolist() == [0, 1, 0]


def random_states(rng: np.random.Generator, actor: FuzzyActor, n: int) -> np.ndarray:
    columns = []
    for variable in actor.inputs:
        span = variable.maximum - variable.minimum
        column = rng.uniform(variable.minimum - 0.2 * span, variable.maximum + 0.2 * span, n)
        pick = rng.random(n) < 0.3
        column[pick] = rng.choice(variable.quadruples.ravel(), int(pick.sum()))
        columns.append(column)
    return np.stack(columns, axis=1)


@pytest.mark.parametrize("make", [small_actor, handcrafted_actor])
def test_scalar_and_batch_paths_agree_bitwise(make: object) -> None:
    actor = make()  # type: ignore[operator]
    states = random_states(np.random.default_rng(3), actor, 5000)
    batch = actor.crisp_batch(states)
    scalar = np.array([actor.crisp(state) for state in states])
    assert batch.tobytes() == scalar.tobytes()
    assert actor.command_batch(states).tolist() == [actor.command(s) for s in states]


@settings(max_examples=50, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_scalar_and_batch_agree_for_random_actors(seed: int) -> None:
    rng = np.random.default_rng(seed)
    actor = small_actor()
    actor = actor.with_parameters(rng.uniform(*actor.parameter_bounds), repair=True)
    actor = actor.with_rules(rng.integers(0, 3, (2, 3)))
    states = random_states(rng, actor, 200)
    assert (
        actor.crisp_batch(states).tobytes() == np.array([actor.crisp(s) for s in states]).tobytes()
    )


def test_output_is_the_weighted_average_over_all_rules() -> None:
    """The four-rule fast path equals the plain sum over all N rules of equation (2)."""
    actor = handcrafted_actor()
    states = random_states(np.random.default_rng(4), actor, 2000)
    mu1 = actor.inputs[0].memberships(states[:, 0])
    mu2 = actor.inputs[1].memberships(states[:, 1])
    alpha = np.minimum(mu1[:, :, None], mu2[:, None, :]).reshape(len(states), -1)
    values = actor.output.values[actor.rules.consequents].ravel()
    expected = alpha @ values / alpha.sum(axis=1)
    np.testing.assert_allclose(actor.crisp_batch(states), expected, rtol=0, atol=1e-13)
    assert np.all((alpha > 0).sum(axis=1) <= 4)


def test_parameters_round_trip_and_repair() -> None:
    actor = handcrafted_actor()
    vector = actor.parameters
    assert vector.shape == (24,)
    assert actor.with_parameters(vector) == actor
    vector[0] = 7.0  # a copy: the actor is unchanged
    assert actor.parameters[0] == -1.6
    with pytest.raises(ValueError, match="theta"):
        actor.with_parameters(vector)
    repaired = actor.with_parameters(vector, repair=True)
    assert repaired.rules == actor.rules and repaired.output == actor.output
    assert repaired.parameters[0] == -1.6


def test_rule_table_validation() -> None:
    with pytest.raises(ValueError, match=r"shape \(3, 2\) must be \(s1 sets, s2 sets\) = \(2, 3\)"):
        FuzzyActor((FIRST, SECOND), OUTPUT, RULES.T)
    with pytest.raises(ValueError, match="must be < 3"):
        FuzzyActor((FIRST, SECOND), OUTPUT, np.array([[0, 1, 3], [0, 0, 0]]))
    with pytest.raises(ValueError, match=">= 0"):
        RuleTable(np.array([[0, -1]]))
    with pytest.raises(ValueError, match="integers"):
        RuleTable(np.array([[0.5, 1.0]]))
    with pytest.raises(ValueError, match="2-D"):
        RuleTable(np.array([0, 1]))
    with pytest.raises(ValueError, match=r"no singleton 'fast'; allowed: \['low', 'mid', 'high'\]"):
        RuleTable.from_names([["low", "fast", "mid"], ["low"] * 3], FIRST, SECOND, OUTPUT)
    table = RuleTable.from_names(
        [["low", "mid", "high"], ["high", "high", "low"]], FIRST, SECOND, OUTPUT
    )
    assert table == RuleTable(RULES)
    assert small_actor().describe_rules()[2] == "if s1 is A and s2 is Z then out is high"


def test_actor_validation() -> None:
    with pytest.raises(ValueError, match="exactly two"):
        FuzzyActor((FIRST,), OUTPUT, RULES)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="differ"):
        FuzzyActor((FIRST, FIRST), OUTPUT, np.zeros((2, 2), dtype=int))
    with pytest.raises(ValueError, match="finite"):
        SingletonOutput("out", ("a", "b"), np.array([0.0, np.nan]))
    with pytest.raises(ValueError, match="unique"):
        SingletonOutput("out", ("a", "a"), np.array([0.0, 1.0]))


@pytest.mark.parametrize("bad", [(np.nan, 1.0), (0.1, np.inf), (0.1, -np.inf)])
def test_non_finite_states_raise(bad: tuple[float, float]) -> None:
    actor = small_actor()
    with pytest.raises(ValueError, match="finite"):
        actor.crisp(bad)
    with pytest.raises(ValueError, match=r"finite; row 1"):
        actor.crisp_batch([(0.1, 1.0), bad])
    critic = FuzzyCritic.constant((FIRST, SECOND), 1.0)
    with pytest.raises(ValueError, match="finite"):
        critic.value(np.array(bad))


@pytest.mark.parametrize("bad", [(1.0,), (1.0, 2.0, 3.0), "ab", None])
def test_malformed_single_state_raises(bad: object) -> None:
    with pytest.raises(ValueError, match="two numbers"):
        small_actor().crisp(bad)  # type: ignore[arg-type]


def test_malformed_batch_raises() -> None:
    with pytest.raises(ValueError, match=r"shape \(n, 2\)"):
        small_actor().crisp_batch(np.zeros((4, 3)))


def test_critic_strengths_and_value() -> None:
    rng = np.random.default_rng(5)
    values = rng.normal(size=6)
    critic = FuzzyCritic((FIRST, SECOND), values.reshape(2, 3))
    states = random_states(rng, small_actor(), 1000)
    q = critic.strengths(states)
    assert q.shape == (1000, 6)
    np.testing.assert_allclose(q.sum(axis=1), 1.0, atol=1e-15)
    assert np.all((q > 0).sum(axis=1) <= 4)
    np.testing.assert_allclose(critic.value(states), q @ values, atol=1e-13)
    # one state: shapes (N,) and ()
    assert critic.strengths(states[0]).shape == (6,)
    assert float(critic.value(states[0])) == pytest.approx(float(q[0] @ values))
    # by hand: s1 = 0.4 -> A, B at 0.5; s2 = 5 -> Y: q = 0.5 on rules (A,Y) = 1 and (B,Y) = 4
    np.testing.assert_allclose(critic.strengths(np.array([0.4, 5.0])), [0, 0.5, 0, 0, 0.5, 0])


def test_critic_consequents_update_in_place() -> None:
    critic = FuzzyCritic.constant((FIRST, SECOND), 0.0)
    state = np.array([0.4, 5.0])
    q = critic.strengths(state)
    critic.consequents += 2.0 * q  # a TD-style update
    assert float(critic.value(state)) == pytest.approx(1.0)
    assert critic.copy() == critic and critic.copy().consequents is not critic.consequents
    with pytest.raises(ValueError, match=r"shape \(6,\) or \(2, 3\)"):
        FuzzyCritic((FIRST, SECOND), np.zeros(5))
    with pytest.raises(ValueError, match="finite"):
        FuzzyCritic((FIRST, SECOND), np.full(6, np.nan))


def test_output_axis_stores_a_read_only_float_copy_and_checks_names() -> None:
    output = SingletonOutput("out", ["a", "b"], [1, 2])  # type: ignore[arg-type]
    assert output.names == ("a", "b") and output.values.dtype == np.float64
    with pytest.raises(ValueError, match="read-only"):
        output.values[0] = 5.0
    avoid = r"avoid \['and', 'any', 'extremely', 'false', 'if', 'inf', 'is', 'nan', 'none', 'not', 'or', 'seldom', 'somewhat', 'then', 'true', 'very', 'with'\]"  # noqa: E501
    with pytest.raises(ValueError, match=rf"^output variable name 'class' is reserved; {avoid}$"):
        SingletonOutput("class", ("a", "b"), np.array([0.0, 1.0]))
    with pytest.raises(
        ValueError, match=rf"^output 'out' singleton name 'lambda' is reserved; {avoid}$"
    ):
        SingletonOutput("out", ("a", "lambda"), np.array([0.0, 1.0]))
    assert output == SingletonOutput("out", ("a", "b"), np.array([1.0, 2.0]))
    assert output != SingletonOutput("out", ("a", "b"), np.array([1.0, 3.0]))
    assert output != SingletonOutput("out", ("a", "c"), np.array([1.0, 2.0]))
    assert output != SingletonOutput("other", ("a", "b"), np.array([1.0, 2.0]))


def test_nearest_agrees_with_the_batch_even_at_infinity() -> None:
    for crisp in (-np.inf, np.inf, np.nan, -2.0, 0.5, 7.0):
        assert OUTPUT.nearest(crisp) == int(OUTPUT.nearest_batch(np.array([crisp]))[0])


def test_critic_needs_two_input_variables() -> None:
    for inputs, shown in (
        ((FIRST, "d"), r"\(InputVariable\(name='s1'.*\), 'd'\)"),
        (("a", "b"), r"\('a', 'b'\)"),
    ):
        with pytest.raises(
            ValueError, match=rf"(?s)^a FuzzyCritic needs exactly two InputVariables, got {shown}$"
        ):
            FuzzyCritic(inputs, np.zeros(6))  # type: ignore[arg-type]


def test_critic_equality_and_scalar_value() -> None:
    critic = FuzzyCritic((FIRST, SECOND), np.arange(6.0))
    assert critic == FuzzyCritic((FIRST, SECOND), np.arange(6.0))
    assert critic != FuzzyCritic((FIRST, SECOND), np.arange(6.0) + 1.0)
    assert critic != FuzzyCritic(
        (FIRST, SECOND.with_quadruples(SECOND.quadruples * 0.5 + 0.0, repair=True)), np.arange(6.0)
    )
    value = critic.value([0.4, 3.0])  # one state: a scalar; a batch: one value per state
    assert np.ndim(value) == 0
    np.testing.assert_allclose(critic.value([[0.4, 3.0], [0.4, 3.0]]), [value, value])


def test_whole_float_rule_tables_are_integers() -> None:
    table = RuleTable(np.array([[1.0, 2.0], [0.0, 2.0]]))
    assert table.consequents.dtype == np.intp
    np.testing.assert_array_equal(table.consequents, [[1, 2], [0, 2]])
    with pytest.raises(ValueError, match="read-only"):
        table.consequents[0, 0] = 0
    for bad in (np.array([[1.0, np.inf]]), np.array([[1.0, np.nan]])):
        with pytest.raises(
            ValueError, match=r"^rule table entries must be integers, got \[\[1\.0, (inf|nan)\]\]$"
        ):
            RuleTable(bad)


def test_actor_keeps_its_inputs_as_a_tuple() -> None:
    actor = FuzzyActor([FIRST, SECOND], OUTPUT, RULES)  # type: ignore[arg-type]
    assert actor.inputs == (FIRST, SECOND) and isinstance(actor.inputs, tuple)


# An actor as an env policy (fuzzy_agent.policy): its inputs must read [theta, d].

HANDCRAFTED = handcrafted_actor()
THETA_HIGH, D_HIGH = spec.observation_high()


def with_range(index: int, minimum: float, maximum: float) -> FuzzyActor:
    """The handcrafted actor with input ``index``'s shoulders moved to a new range."""
    variable = HANDCRAFTED.inputs[index]
    quads = variable.quadruples.copy()
    quads[0, :2], quads[-1, 2:] = minimum, maximum
    quads = repair_partition(quads, minimum, maximum)  # a narrower range moves breakpoints
    moved = InputVariable(variable.name, minimum, maximum, variable.set_names, quads)
    inputs = list(HANDCRAFTED.inputs)
    inputs[index] = moved
    return FuzzyActor((inputs[0], inputs[1]), HANDCRAFTED.output, HANDCRAFTED.rules)


def refused(actor: FuzzyActor, message: str, **kwargs: object) -> None:
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        check_observation_inputs(actor, **kwargs)  # type: ignore[arg-type]


def test_ranges_within_the_observation_bounds_are_accepted() -> None:
    check_observation_inputs(HANDCRAFTED)  # exactly [-1.6, 1.6] and [0, 5280]
    check_observation_inputs(with_range(0, -1.0, 0.5))  # narrower: inputs beyond it clamp
    check_observation_inputs(with_range(1, 100.0, 200.0))
    # a relative tolerance of 1e-9 (of max(1, |high|)) for rounding, included
    tolerance = 1e-9 * THETA_HIGH
    check_observation_inputs(with_range(0, -THETA_HIGH - tolerance, THETA_HIGH + tolerance))
    check_observation_inputs(with_range(1, 0.0, D_HIGH + 1e-9 * D_HIGH))
    check_observation_inputs(with_range(1, -1e-9, 1000.0), observation_high=(THETA_HIGH, 1000.0))


@pytest.mark.parametrize(
    ("index", "minimum", "maximum", "message"),
    [
        (0, -1.7, 1.6, "controller: input 'theta' has range [-1.7, 1.6], outside the observation's [-1.6, 1.6]"),
        (0, -1.6, 1.7, "controller: input 'theta' has range [-1.6, 1.7], outside the observation's [-1.6, 1.6]"),
        (0, -1.6 - 2e-9, 1.6, "controller: input 'theta' has range [-1.6, 1.6], outside the observation's [-1.6, 1.6]"),
        (0, -1.6, 1.6 + 2e-9, "controller: input 'theta' has range [-1.6, 1.6], outside the observation's [-1.6, 1.6]"),
        (1, -1e-5, 5280.0, "controller: input 'd' has range [-1e-05, 5280], outside the observation's [0, 5280]"),
        (1, 0.0, 5280.01, "controller: input 'd' has range [0, 5280.01], outside the observation's [0, 5280]"),
    ],
)  # fmt: skip
def test_ranges_beyond_the_observation_are_refused(
    index: int, minimum: float, maximum: float, message: str
) -> None:
    refused(with_range(index, minimum, maximum), message)


def test_a_smaller_camera_and_wrong_input_names_are_refused() -> None:
    refused(
        HANDCRAFTED,
        "actor.json: input 'd' has range [0, 5280], outside the observation's [0, 1000]",
        observation_high=(THETA_HIGH, 1000.0),
        what="actor.json",
    )
    swapped = FuzzyActor(HANDCRAFTED.inputs[::-1], HANDCRAFTED.output, HANDCRAFTED.rules)  # type: ignore[arg-type]
    message = (
        "controller has inputs ['d', 'theta']; the env's observation is ['theta', 'd'] in this "
        "order (a remembering controller: ['theta', 'd_or_lost'])"
    )
    refused(swapped, message)
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        as_policy(swapped)


def test_policies_give_the_actors_command(tmp_path: Path) -> None:
    path = save(HANDCRAFTED, tmp_path / "actor.json")
    observations = np.array([[0.0, 0.0], [-1.2, 300.0], [0.9, 2500.0], [0.05, 5000.0]], np.float32)
    for policy in (as_policy(HANDCRAFTED), load_policy(path)):
        commands = [policy(obs) for obs in observations]
        assert commands == [HANDCRAFTED.command((float(t), float(d))) for t, d in observations]
    assert len({as_policy(HANDCRAFTED)(obs) for obs in observations}) > 1  # not a constant
    swapped = FuzzyActor(HANDCRAFTED.inputs[::-1], HANDCRAFTED.output, HANDCRAFTED.rules)  # type: ignore[arg-type]
    bad = save(swapped, tmp_path / "bad.json")
    with pytest.raises(
        ValueError, match=rf"^controller {re.escape(str(bad))} has inputs \['d', 'theta'\]"
    ):
        load_policy(bad)
