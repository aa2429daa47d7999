"""The handcrafted controller's behaviour, its plots, and the examples as subprocesses."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fuzzy_agent import Command, FuzzyActor, InputVariable, handcrafted_actor
from fuzzy_agent.handcrafted import COMMAND_AXIS, RULES, handcrafted_critic
from fuzzy_agent.plots import plot_controller, plot_membership_comparison

REPO = Path(__file__).resolve().parents[1]

BEHAVIOUR = [
    # (theta, d), command
    ((0.0, 0.0), Command.LEFT_TURN),  # lost, side unknown: search to the left
    ((0.8, 0.0), Command.LEFT_TURN),  # lost on the left
    ((-0.8, 0.0), Command.RIGHT_TURN),  # lost on the right
    ((0.0, 100.0), Command.FORWARD),
    ((0.05, 7.0), Command.FORWARD),
    ((0.8, 100.0), Command.LEFT_FORWARD),  # far-ish and to the left: arc
    ((-0.8, 100.0), Command.RIGHT_FORWARD),
    ((0.8, 2000.0), Command.LEFT_TURN),  # close and to the left: turn in place
    ((-0.8, 2000.0), Command.RIGHT_TURN),
    ((0.10, 2000.0), Command.FORWARD),  # below 0.12
    ((0.20, 2000.0), Command.LEFT_FORWARD),  # 0.12 - 0.35
    ((-0.20, 2000.0), Command.RIGHT_FORWARD),
    ((0.40, 2000.0), Command.LEFT_TURN),  # above 0.35
    ((1.6, 5280.0), Command.LEFT_TURN),
    ((9.0, 1e6), Command.LEFT_TURN),  # clamped
]


@pytest.mark.parametrize(("state", "command"), BEHAVIOUR)
def test_handcrafted_commands(state: tuple[float, float], command: Command) -> None:
    actor = handcrafted_actor()
    assert actor.command(state) == command
    assert actor.command_batch(np.array([state]))[0] == command


def test_thresholds_of_the_scripted_policy_in_the_large_row() -> None:
    actor = handcrafted_actor()
    theta = np.linspace(0.0, 1.6, 1601)
    commands = actor.command_batch(np.stack([theta, np.full_like(theta, 2000.0)], axis=1))
    assert np.all(commands[theta <= 0.12] == Command.FORWARD)
    assert np.all(commands[(theta > 0.121) & (theta <= 0.35)] == Command.LEFT_FORWARD)
    assert np.all(commands[theta > 0.351] == Command.LEFT_TURN)


def test_mirror_symmetry_while_visible() -> None:
    actor = handcrafted_actor()
    rng = np.random.default_rng(0)
    states = np.stack([rng.uniform(-1.6, 1.6, 2000), rng.uniform(3.0, 5280.0, 2000)], axis=1)
    mirrored = states * [-1.0, 1.0]
    np.testing.assert_allclose(actor.crisp_batch(mirrored), -actor.crisp_batch(states), atol=1e-12)


def test_tables_are_consistent_with_the_command_enum() -> None:
    assert [name.upper() for name, _ in COMMAND_AXIS] == [c.name for c in Command]
    assert len(RULES) == 3 and all(len(row) == 3 for row in RULES)
    assert len(handcrafted_actor().describe_rules()) == 9


def test_plots_are_written(tmp_path: Path) -> None:
    actor = handcrafted_actor()
    other = actor.with_parameters(actor.parameters * 0.9, repair=True)
    overview = plot_controller(actor, tmp_path / "a" / "overview.png", title="t")
    comparison = plot_membership_comparison(actor, other, tmp_path / "cmp.png")
    assert overview.stat().st_size > 10_000 and comparison.stat().st_size > 10_000
    with pytest.raises(ValueError, match="cannot compare"):
        renamed = type(actor)((actor.inputs[1], actor.inputs[0]), actor.output, actor.rules)
        plot_membership_comparison(actor, renamed, tmp_path / "x.png")


def run_example(*args: str) -> subprocess.CompletedProcess[str]:
    environment = {**os.environ, "MPLBACKEND": "Agg"}
    return subprocess.run(
        [sys.executable, *args],
        cwd=REPO,
        env=environment,
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_fuzzy_plots_example_runs(tmp_path: Path) -> None:
    result = run_example("examples/fuzzy_plots.py", "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    written = [Path(line) for line in result.stdout.splitlines()]
    assert {p.name for p in written} == {"handcrafted_controller.png", "membership_comparison.png"}
    assert all(p.is_file() for p in written)


def test_handcrafted_controller_example_runs() -> None:
    pytest.importorskip("mujoco")
    result = run_example("examples/handcrafted_controller.py", "--episodes", "2", "--seed", "0")
    assert result.returncode == 0, result.stderr
    assert "success rate: 100.0%" in result.stdout  # the handcrafted controller's figure


def test_inputs_and_commands_are_the_envs() -> None:
    pytest.importorskip("mujoco")
    import gymnasium as gym

    import envs  # noqa: F401  (registers the env)
    from aibo_common import spec

    env = gym.make(spec.ENV_ID)
    actor = handcrafted_actor()
    space = env.observation_space
    ranges = [(v.minimum, v.maximum) for v in actor.inputs]
    assert ranges == [pytest.approx(pair, rel=1e-6) for pair in zip(space.low, space.high)]
    assert actor.output.names == spec.COMMAND_NAMES
    assert actor.output.n_singletons == env.action_space.n
    env.close()


def test_handcrafted_critic_values_by_hand() -> None:
    """v_jk = w_j b_k, w = (0.7, 1, 0.7) over Right, Zero, Left; b = (0.01, 0.05, 0.3)."""
    critic = handcrafted_critic()
    expected = [0.007, 0.035, 0.21, 0.01, 0.05, 0.3, 0.007, 0.035, 0.21]
    np.testing.assert_allclose(critic.consequents, expected, rtol=1e-15)
    assert critic.inputs == handcrafted_actor().inputs
    h = handcrafted_actor()
    wider = InputVariable.from_breakpoints(
        "d", 0.0, 5280.0, ("Small", "Middle", "Large"), [10, 20, 30, 40]
    )
    own = handcrafted_critic(FuzzyActor((h.inputs[0], wider), h.output, h.rules))
    assert own.inputs == (h.inputs[0], wider)
    np.testing.assert_allclose(own.consequents, expected, rtol=1e-15)
    theta = InputVariable.from_breakpoints("theta", -1.6, 1.6, ("Right", "Left"), (-0.2, 0.2))
    two_by_three = FuzzyActor((theta, h.inputs[1]), h.output, np.zeros((2, 3), dtype=int))
    with pytest.raises(ValueError, match=r"^handcrafted_critic needs 3 x 3 sets, got 2 x 3$"):
        handcrafted_critic(two_by_three)
