"""The task works: the gait does what it claims, never falls, and the ball can be reached."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import envs
from aibo_common import spec
from envs import constants as C
from envs.gait_table import GaitTable, fit_commanded_steps, measure_gait
from envs.gait_table import main as gait_table_main
from envs.scripted import ARC_ANGLE, TURN_ANGLE, greedy_policy

# Tolerances of the gait table (2000 random commands), from what the calibration
# guarantees: over seeds 0-7 the mean forward motion of the walking commands stayed
# within 0.0009 m of nominal, the in-place turns' forward drift below 0.0035 m, the mean
# yaw within 0.15 deg and the lateral drift below 0.008 m (docs/testing.md). A 5 % stride
# error (0.004 m forward, 0.75-1.25 deg yaw) is outside them.
FORWARD_TOLERANCE_M = 0.002
"""Mean forward motion of the walking commands (forward and the two arcs)."""
TURN_DRIFT_M = 0.005
"""Mean forward drift of the in-place turns (nominal 0)."""
YAW_TOLERANCE_DEG = 0.5
"""Mean yaw of every command."""
LATERAL_TOLERANCE_M = 0.01
"""Mean sideways drift of every command (nominal 0)."""


@pytest.fixture(scope="module")
def gait_table():  # noqa: ANN201
    return measure_gait(n_commands=2000, seed=0)


def test_gait_table_holds(gait_table) -> None:  # noqa: ANN001
    assert gait_table.counts.min() > 300
    nominal = C.NOMINAL_DISPLACEMENT
    walking = nominal[:, 0] > 0
    forward_error = np.abs(gait_table.mean[:, 0] - nominal[:, 0])
    assert np.all(forward_error[walking] < FORWARD_TOLERANCE_M), forward_error
    assert np.all(forward_error[~walking] < TURN_DRIFT_M), forward_error
    np.testing.assert_allclose(gait_table.mean[:, 2], nominal[:, 2], atol=YAW_TOLERANCE_DEG)
    assert np.all(np.abs(gait_table.mean[:, 1]) < LATERAL_TOLERANCE_M)  # no sideways walk
    assert np.all(gait_table.std[:, 2] < 2.0)  # repeatable, start-stop cycles


def test_no_falls_in_2000_random_commands(gait_table) -> None:  # noqa: ANN001
    assert gait_table.falls == 0
    assert gait_table.max_tilt_deg < 15.0


def test_no_falls_under_domain_randomisation() -> None:
    table = measure_gait(n_commands=2000, seed=1, randomize_dynamics=True)
    assert table.falls == 0
    np.testing.assert_allclose(table.mean[:, 2], C.NOMINAL_DISPLACEMENT[:, 2], atol=3.0)


def test_no_falls_at_the_fine_timestep() -> None:
    table = measure_gait(n_commands=500, seed=2, physics_timestep=0.0025)
    assert table.falls == 0
    np.testing.assert_allclose(table.mean[:, 2], C.NOMINAL_DISPLACEMENT[:, 2], atol=2.0)


def test_greedy_policy_on_observation_alone_reaches_the_ball() -> None:
    env = gym.make(envs.ENV_ID)
    successes, commands = 0, []
    for episode in range(50):
        obs, _ = env.reset(seed=episode)
        while True:
            # The pan angle holds where the ball was last seen: its sign is the side.
            obs, _, terminated, truncated, info = env.step(greedy_policy(obs))
            if terminated or truncated:
                break
        successes += info["is_success"]
        if info["is_success"]:
            commands.append(info["commands_to_success"])
    assert successes >= 48  # >= 95 % of 50
    assert 10 < np.mean(commands) < 60


@pytest.mark.parametrize(
    ("theta", "pixels", "command"),
    [
        (0.0, 0.0, spec.LEFT_TURN),  # not seen: search toward the side it was last seen
        (0.3, 0.0, spec.LEFT_TURN),
        (-0.3, 0.0, spec.RIGHT_TURN),
        (0.7, 40.0, spec.LEFT_TURN),  # far to the side: turn in place
        (-0.7, 40.0, spec.RIGHT_TURN),
        (TURN_ANGLE, 40.0, spec.LEFT_FORWARD),  # the thresholds themselves: the milder move
        (-TURN_ANGLE, 40.0, spec.RIGHT_FORWARD),
        (0.4, 40.0, spec.LEFT_FORWARD),  # a little off: arc toward it
        (-0.4, 40.0, spec.RIGHT_FORWARD),
        (ARC_ANGLE, 40.0, spec.FORWARD),
        (-ARC_ANGLE, 40.0, spec.FORWARD),
        (0.05, 1.0, spec.FORWARD),  # ahead: walk
        (0.0, 3000.0, spec.FORWARD),
    ],
)
def test_greedy_policy_commands(theta: float, pixels: float, command: int) -> None:
    assert greedy_policy(np.array([theta, pixels])) == command


def hand_made_table(mean: np.ndarray) -> GaitTable:
    counts = np.full(spec.N_COMMANDS, 100)
    return GaitTable(mean=mean, std=np.zeros_like(mean), counts=counts, falls=0, max_tilt_deg=1.0)


def test_fit_commanded_steps_is_a_proportional_correction() -> None:
    measured = C.NOMINAL_DISPLACEMENT.copy()
    measured[:, 0] *= 1.25  # every walking command 25 % too long
    measured[1:, 2] *= 0.8  # every turning command 20 % short
    measured[0, 2] = 1.5  # forward drifts 1.5 deg to the left
    commanded = np.array([[0.07, -0.5], [0.05, 12.0], [0.05, -13.0], [0.0, 20.0], [0.0, -21.0]])
    fitted = fit_commanded_steps(hand_made_table(measured), commanded)
    expected = np.array([[0.056, -2.0], [0.04, 15.0], [0.04, -16.25], [0.0, 25.0], [0.0, -26.25]])
    np.testing.assert_allclose(fitted, expected, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(commanded[0], [0.07, -0.5])  # the input is left alone


def test_fit_commanded_steps_reduces_a_calibration_error(monkeypatch: pytest.MonkeyPatch) -> None:
    """Miscalibrate the gait by 15 %, measure a small sample, fit: the error shrinks."""

    def error(table: GaitTable) -> float:
        nominal = C.NOMINAL_DISPLACEMENT
        forward = np.abs(table.mean[:, 0] - nominal[:, 0]) / 0.08  # relative to a stride
        yaw = np.abs(table.mean[:, 2] - nominal[:, 2]) / 25.0  # relative to a turn
        return float(max(forward.max(), yaw.max()))

    wrong = C.COMMANDED_STEPS * np.array([1.15, 0.85])
    monkeypatch.setattr(C, "COMMANDED_STEPS", wrong)
    before = measure_gait(n_commands=250, seed=3)
    monkeypatch.setattr(C, "COMMANDED_STEPS", fit_commanded_steps(before, wrong))
    after = measure_gait(n_commands=250, seed=4)
    assert error(before) > 0.1 and error(after) < 0.5 * error(before), (error(before), error(after))


def test_gait_table_cli_prints_the_table_and_a_fit(capsys: pytest.CaptureFixture[str]) -> None:
    gait_table_main(["--commands", "30", "--seed", "1", "--fit"])
    out = capsys.readouterr().out
    assert out.count("|") > 30 and "falls: 0 in 30 commands" in out
    assert "COMMANDED_STEPS = np.array([[" in out


def test_gait_table_markdown_by_hand() -> None:
    mean = np.arange(15, dtype=float).reshape(5, 3) / 1000 + np.array([0.0, 0.0, 10.0])
    std = np.arange(15, dtype=float).reshape(5, 3) / 1000 + np.array([0.0, 0.0, 1.0])
    table = GaitTable(mean=mean, std=std, counts=np.arange(1, 6), falls=0, max_tilt_deg=1.0)
    lines = table.markdown().split("\n")
    assert lines[:2] == [
        "| command | forward m | lateral m | yaw deg | n |",
        "|---|---|---|---|---|",
    ]
    # left_forward: forward 0.003 +- 0.003, lateral 0.004 +- 0.004, yaw 10.005 +- 1.005 deg
    assert lines[3] == "| left_forward | 0.003 +- 0.003 | 0.004 +- 0.004 | +10.0 +- 1.0 | 2 |"
    assert lines[6] == "| right_turn | 0.012 +- 0.012 | 0.013 +- 0.013 | +10.0 +- 1.0 | 5 |"
    assert len(lines) == 7


def test_gait_table_cli_passes_its_options_on(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    calls: list[tuple[tuple[object, ...], dict[str, object]]] = []
    table = GaitTable(mean=np.tile([0.08, 0.0, 5.0], (5, 1)), std=np.zeros((5, 3)),
                      counts=np.ones(5, dtype=np.int64), falls=2, max_tilt_deg=12.34)  # fmt: skip

    def fake_measure(*args: object, **kwargs: object) -> GaitTable:
        calls.append((args, kwargs))
        return table

    monkeypatch.setattr("envs.gait_table.measure_gait", fake_measure)
    gait_table_main([])
    gait_table_main(["--commands", "7", "--seed", "3", "--randomize-dynamics",
                     "--timestep", "0.004", "--fit"])  # fmt: skip
    defaults, given = calls
    assert defaults == ((2000, 0), {"randomize_dynamics": False,
                                    "physics_timestep": C.PHYSICS_TIMESTEP})  # fmt: skip
    assert given == ((7, 3), {"randomize_dynamics": True, "physics_timestep": 0.004})
    out = capsys.readouterr().out
    assert "falls: 2 in 2000 commands; worst tilt 12.3 deg" in out
    assert "falls: 2 in 7 commands; worst tilt 12.3 deg" in out
    fitted = fit_commanded_steps(table, C.COMMANDED_STEPS)
    rows = ", ".join(f"[{arc:.4f}, {yaw:.2f}]" for arc, yaw in fitted)
    assert out.count("COMMANDED_STEPS = ") == 1
    assert f"COMMANDED_STEPS = np.array([{rows}])" in out


def test_measure_gait_is_seeded_passes_its_env_kwargs_and_refuses_no_commands() -> None:
    first, again = measure_gait(12, seed=3), measure_gait(12, seed=3)
    np.testing.assert_array_equal(first.mean, again.mean)
    np.testing.assert_array_equal(first.counts, again.counts)
    other = measure_gait(12, seed=4)
    assert not np.array_equal(first.counts, other.counts) or not np.allclose(
        first.mean, other.mean, equal_nan=True)  # fmt: skip
    assert first.counts.sum() == 12 and first.falls == 0 and first.max_tilt_deg > 0
    finer = measure_gait(12, seed=3, physics_timestep=C.PHYSICS_TIMESTEP / 2)
    assert not np.allclose(finer.mean, first.mean, equal_nan=True)  # the kwarg reached the env
    one = measure_gait(1, seed=0)
    assert one.counts.sum() == 1 and int(np.isnan(one.mean[:, 0]).sum()) == 4
    with pytest.raises(ValueError, match="n_commands must be >= 1, got 0"):
        measure_gait(0)
