"""The task object (reward, termination, absorbing value) and the shared validators."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from aibo_common import spec
from aibo_common.task import ENDING_RULES, REWARD_TERMS, BallApproachTask, EndingRule
from aibo_common.validation import check_bool, check_choice, check_float, check_int, check_range
from envs import AiboApproachBallEnv
from envs import constants as C
from envs.aibo_approach_ball_v0 import ResetNeededError

NEAR_BALL = {"ball_xy": (0.45, 0.0)}


def test_the_endings_are_one_table_in_the_spec_order() -> None:
    assert tuple(ENDING_RULES) == spec.EPISODE_ENDINGS
    rules = {
        name: (r.terminates_on_goal, r.pays_absorbing_value) for name, r in ENDING_RULES.items()
    }
    assert rules == {
        "absorbing": (True, True),
        "terminate": (True, False),
        "continue": (False, False),
    }


@pytest.mark.parametrize(
    ("ending", "reached", "fell", "bonus", "terminated"),
    [
        ("absorbing", True, False, True, True),
        ("absorbing", True, True, False, True),  # a fall never pays the bonus
        ("absorbing", False, False, False, False),
        ("terminate", True, False, False, True),
        ("continue", True, False, False, False),
        ("continue", False, True, False, True),
    ],
)
def test_step_reward(ending: str, reached: bool, fell: bool, bonus: bool, terminated: bool) -> None:
    task = BallApproachTask(1500, ending, 0.9, 5280)  # type: ignore[arg-type]
    outcome = task.step_reward(2000, reached, fell)
    share = 2000 / 5280
    assert outcome.terminated is terminated
    assert tuple(outcome.terms) == REWARD_TERMS
    assert outcome.terms["reward_ball_size"] == share
    # By hand: V* = (1500 / 5280) / (1 - 0.9) = 2.8409..., less this step's 2000 / 5280.
    expected_bonus = 15000 / 5280 - share if bonus else 0.0
    assert outcome.terms["reward_terminal_bonus"] == pytest.approx(expected_bonus, rel=1e-12)
    assert outcome.reward == pytest.approx(share + expected_bonus, rel=1e-12)


def test_the_goal_value_does_not_depend_on_the_final_ball_size() -> None:
    # A bigger last frame must not pay more than reaching the ball sooner.
    task = BallApproachTask(1500, "absorbing", 0.99, 5280)
    small, big = task.step_reward(1500, True, False), task.step_reward(5280, True, False)
    assert small.reward == big.reward == pytest.approx(100 * 1500 / 5280, rel=1e-12)
    # So one step sooner beats one step later, even with the ball filling the image then:
    # r_goal vs r(1499 px) + gamma * r_goal.
    later = task.step_reward(1499, False, False).reward + 0.99 * big.reward
    assert small.reward > later


def test_goal_reached_at_the_goal_size_itself() -> None:
    task = BallApproachTask(goal_ball_pixels=1500)
    assert task.goal_reached(1500) and task.goal_reached(1501) and not task.goal_reached(1499)


def test_task_stores_its_arguments_as_plain_python_values() -> None:
    task = BallApproachTask(np.int64(1000), "terminate", np.float32(0.5), np.int32(2000))
    assert (task.goal_ball_pixels, task.gamma, task.camera_pixels) == (1000, 0.5, 2000)
    assert type(task.goal_ball_pixels) is int and type(task.camera_pixels) is int
    assert type(task.gamma) is float
    assert task.ball_size_reward(500) == 0.25  # the reward's scale is the given image
    assert task.no_reward() == {"reward_ball_size": 0.0, "reward_terminal_bonus": 0.0}


def test_an_ending_that_pays_without_terminating_is_refused() -> None:
    with pytest.raises(
        ValueError, match="^an ending that pays the absorbing value must terminate at the goal$"
    ):
        EndingRule(terminates_on_goal=False, pays_absorbing_value=True, description="x")
    assert not EndingRule(False, False, "x").pays_absorbing_value


def test_task_imports_without_mujoco() -> None:
    code = (
        "import sys, aibo_common.task; print('mujoco' in sys.modules, 'gymnasium' in sys.modules)"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split()[0] == "False"


def test_the_env_pays_what_the_task_says() -> None:
    env = AiboApproachBallEnv(gamma=0.8)
    env.reset(seed=0, options=NEAR_BALL)
    task = env.task
    for _ in range(40):
        obs, reward, terminated, _, info = env.step(0)
        expected = task.step_reward(int(obs[1]), task.goal_reached(int(obs[1])), info["fell"])
        assert (reward, terminated) == (expected.reward, expected.terminated)
        if terminated:
            break
    assert terminated and reward == task.goal_value


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"goal_ball_pixels": 6000}, ValueError, r"goal_ball_pixels must be in 1..5280"),
        ({"goal_ball_pixels": True}, TypeError, r"goal_ball_pixels must be an integer, got True"),
        ({"episode_ending": "never"}, ValueError, r"episode_ending must be one of"),
        ({"gamma": 1.0}, ValueError, r"gamma must be in \[0, 1\)"),
        ({"camera_pixels": 0}, ValueError, r"camera_pixels must be in 1..inf"),
    ],
)
def test_task_checks_its_arguments(kwargs: dict, error: type, message: str) -> None:
    with pytest.raises(error, match=message):
        BallApproachTask(**kwargs)


# -- the validators ----------------------------------------------------------------------
def test_check_int() -> None:
    assert check_int("n", np.int32(3), 0, 5) == 3 and type(check_int("n", np.int32(3))) is int
    for bad in (1.0, 1.5, True, np.bool_(False), "3", None):
        with pytest.raises(TypeError, match=rf"n must be an integer, got {bad!r}"):
            check_int("n", bad)
    with pytest.raises(ValueError, match=r"n must be in 0..5, got 6"):
        check_int("n", 6, 0, 5)
    with pytest.raises(ValueError, match=r"n must be in 2..inf, got 1"):
        check_int("n", 1, 2)


def test_check_float() -> None:
    assert check_float("x", 1, 0.0, 1.0) == 1.0 and type(check_float("x", np.float32(1))) is float
    for bad in ("0.5", True, None, [0.5]):
        with pytest.raises(TypeError, match=r"x must be a number"):
            check_float("x", bad)
    for bad in (math.nan, math.inf):
        with pytest.raises(ValueError, match=r"x must be a finite number in \[0, 1\)"):
            check_float("x", bad, 0.0, 1.0, high_open=True)
    with pytest.raises(ValueError, match=r"x must be in \(0, 1\], got 0.0"):
        check_float("x", 0.0, 0.0, 1.0, low_open=True)
    with pytest.raises(ValueError, match=r"x must be in \[0, 1\), got 1"):
        check_float("x", 1, 0.0, 1.0, high_open=True)


def test_check_bool() -> None:
    assert check_bool("flag", np.bool_(True)) is True
    for bad in ("no", 0, 1, None):
        with pytest.raises(TypeError, match=rf"flag must be True or False, got {bad!r}"):
            check_bool("flag", bad)


def test_check_range() -> None:
    assert check_range("r", [1, 2], 0.0, 3.0) == (1.0, 2.0)
    assert check_range("r", np.array([1.0, 1.0]), 0.0, 3.0) == (1.0, 1.0)
    for bad in ("12", 3.0, (1.0,), (1.0, 2.0, 3.0), np.zeros((2, 1))):
        with pytest.raises(TypeError, match=r"r must be a pair \(low, high\) of numbers"):
            check_range("r", bad, 0.0, 3.0)
    with pytest.raises(ValueError, match=r"r\[1\] must be in \[0, 3\], got 4"):
        check_range("r", (1, 4), 0.0, 3.0)
    with pytest.raises(ValueError, match=r"r must satisfy low <= high, got \(2, 1\)"):
        check_range("r", (2, 1), 0.0, 3.0)


def test_check_choice() -> None:
    assert check_choice("mode", "a", ("a", "b")) == "a"
    assert check_choice("dt", np.float64(0.005), (0.0025, 0.005)) == 0.005
    for bad in ("c", True, None, np.array(["a"])):
        with pytest.raises(ValueError, match=r"mode must be one of \('a', 'b'\), got"):
            check_choice("mode", bad, ("a", "b"))
    with pytest.raises(ValueError, match=r"n must be one of \(1, 2\), got True"):
        check_choice("n", True, (1, 2))  # True == 1, but a bool is not a choice of numbers


# -- the goal step, exactly ----------------------------------------------------------------
@pytest.mark.parametrize(
    ("ending", "gamma"), [("absorbing", 0.9), ("absorbing", 0.5), ("terminate", 0.9)]
)
def test_goal_step_info_terms_have_the_task_formula_values(ending: str, gamma: float) -> None:
    """On the step that reaches the ball, each info term has its hand-computed value."""
    env = AiboApproachBallEnv(episode_ending=ending, gamma=gamma)  # type: ignore[arg-type]
    env.reset(seed=0, options=NEAR_BALL)
    for _ in range(40):
        obs, reward, terminated, _, info = env.step(spec.FORWARD)
        if terminated:
            break
    assert terminated and not info["fell"] and info["ball_pixels"] >= env.goal_ball_pixels
    share = info["ball_pixels"] / spec.CAMERA_PIXELS  # d / N
    goal_share = env.goal_ball_pixels / spec.CAMERA_PIXELS  # d* / N
    bonus = goal_share / (1.0 - gamma) - share if ending == "absorbing" else 0.0
    assert info["reward_ball_size"] == share
    assert info["reward_terminal_bonus"] == pytest.approx(bonus, rel=1e-12, abs=0.0)
    assert reward == pytest.approx(share + bonus, rel=1e-12)
    assert obs[1] == info["ball_pixels"]


# -- episode-ending edge cases -------------------------------------------------------------
CLOSE_BALL = {"ball_xy": (0.4, 0.0)}
"""Seen at the reset (~390 px) and larger after one forward command (~680 px)."""


def test_success_at_reset_is_reported_and_the_first_step_ends_the_episode() -> None:
    # Documented: the reset cannot end an episode, so the first step does.
    env = AiboApproachBallEnv(goal_ball_pixels=300)
    obs, info = env.reset(seed=0, options=CLOSE_BALL)
    assert obs[1] >= 300 and info["is_success"] and info["commands_to_success"] == 0
    assert info["reward_ball_size"] == info["reward_terminal_bonus"] == 0.0  # a reset pays nothing
    obs, reward, terminated, _, info = env.step(spec.FORWARD)
    assert terminated and info["is_success"] and info["commands_to_success"] == 0
    assert reward == pytest.approx(300 / spec.CAMERA_PIXELS / (1.0 - env.gamma))  # V* of 300 px
    far = AiboApproachBallEnv(goal_ball_pixels=1500)  # the same start below the goal size
    _, info = far.reset(seed=0, options=CLOSE_BALL)
    assert not info["is_success"] and info["commands_to_success"] == -1


def fall_by_height_env(**kwargs: object) -> AiboApproachBallEnv:
    """Every step ends in a 'fall' by torso height: the standing torso is above the range."""
    high = C.STAND_TORSO_HEIGHT - 0.01
    return AiboApproachBallEnv(healthy_height_range=(0.06, high), **kwargs)  # type: ignore[arg-type]


def test_a_fall_by_torso_height_alone_terminates() -> None:
    env = fall_by_height_env()
    env.reset(seed=0, options={"ball_xy": (-3.0, 0.0)})
    _, reward, terminated, _, info = env.step(spec.FORWARD)
    assert terminated and info["fell"] and not info["is_success"]
    assert info["torso_tilt"] < 0.1  # upright: the height, not the tilt, made it a fall
    assert env.walker.torso_height(env.data) > C.STAND_TORSO_HEIGHT - 0.01
    why = r"^step\(\) was called after the episode terminated \(the robot fell\); call reset"
    with pytest.raises(ResetNeededError, match=why):
        env.step(spec.FORWARD)
    upright = AiboApproachBallEnv()  # the default range: the same step is no fall
    upright.reset(seed=0, options={"ball_xy": (-3.0, 0.0)})
    assert not upright.step(spec.FORWARD)[4]["fell"]


def test_reaching_the_ball_and_falling_on_the_same_step_is_a_fall() -> None:
    """The fall wins (documented under Episode End): no bonus, and not a success."""
    env = fall_by_height_env(goal_ball_pixels=500)
    env.reset(seed=0, options=CLOSE_BALL)
    obs, reward, terminated, _, info = env.step(spec.FORWARD)
    assert obs[1] >= 500 and terminated and info["fell"]
    assert reward == info["reward_ball_size"] == obs[1] / spec.CAMERA_PIXELS
    assert info["reward_terminal_bonus"] == 0.0
    assert not info["is_success"] and info["commands_to_success"] == -1
    standing = AiboApproachBallEnv(goal_ball_pixels=500)  # without the fall: a success
    standing.reset(seed=0, options=CLOSE_BALL)
    _, _, terminated, _, info = standing.step(spec.FORWARD)
    assert terminated and info["is_success"] and info["commands_to_success"] == 1


def test_unbounded_sides_are_named_in_the_messages() -> None:
    with pytest.raises(ValueError, match=r"^x must be in \(-inf, 1\], got 5.0$"):
        check_float("x", 5.0, None, 1.0)
    with pytest.raises(ValueError, match=r"^x must be in \[0, inf\), got -5.0$"):
        check_float("x", -5.0, 0.0, None)
    with pytest.raises(ValueError, match=r"^n must be in -inf\.\.3, got 5$"):
        check_int("n", 5, None, 3)
    with pytest.raises(TypeError, match=r"^x must be a number, got '1' \(str\)$"):
        check_float("x", "1")
    with pytest.raises(TypeError, match=r"^f must be True or False, got 'no' \(str\)$"):
        check_bool("f", "no")
