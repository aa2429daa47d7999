"""AiboApproachBall-v0 through the Gymnasium API: spaces, checks, seeding, rewards, endings."""

from __future__ import annotations

import inspect
import math
import pickle
import re
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import envs
from aibo_common import spec
from aibo_common.task import ENDING_RULES
from envs import AiboApproachBallEnv
from envs import constants as C
from envs.scripted import greedy_policy

TERMINATING_ENDINGS = [e for e in spec.EPISODE_ENDINGS if ENDING_RULES[e].terminates_on_goal]
"""The episode endings that end at the ball (their rule says whether the step pays V*)."""

INFO_KEYS = {
    "reward_ball_size", "reward_terminal_bonus", "ball_visible", "ball_pixels", "head_pan",
    "head_pan_target", "head_tilt", "ball_distance", "ball_bearing", "x", "y", "yaw", "torso_tilt",
    "is_success", "commands_to_success", "commands", "fell",
}  # fmt: skip
NEAR_BALL = {"ball_xy": (0.45, 0.0)}  # straight ahead: reached in a few forward commands


def walk_forward_until_done(env: gym.Env, limit: int = 40) -> list[tuple]:
    steps = []
    for _ in range(limit):
        out = env.step(0)
        steps.append(out)
        if out[2] or out[3]:
            break
    return steps


def test_registered_with_time_limit() -> None:
    env = gym.make(envs.ENV_ID)
    assert env.spec is not None and env.spec.max_episode_steps == 200
    assert isinstance(env.unwrapped, AiboApproachBallEnv)
    env.close()


def test_make_with_module_prefix() -> None:
    env = gym.make("envs:AiboApproachBall-v0")
    assert isinstance(env.unwrapped, AiboApproachBallEnv)
    env.close()


def test_gymnasium_check_env() -> None:
    gym_check_env(gym.make(envs.ENV_ID).unwrapped, skip_render_check=True)


def test_sb3_check_env() -> None:
    sb3_check_env(gym.make(envs.ENV_ID), warn=True)


def test_spaces_and_observation_structure() -> None:
    env = AiboApproachBallEnv()
    assert env.action_space == gym.spaces.Discrete(spec.N_COMMANDS)
    np.testing.assert_array_equal(env.observation_space.low, np.float32([-spec.PAN_LIMIT, 0.0]))
    high = np.float32([spec.PAN_LIMIT, spec.CAMERA_PIXELS])
    np.testing.assert_array_equal(env.observation_space.high, high)
    assert env.observation_space.dtype == np.float32
    assert env.observation_structure == {"theta": 0, "d": 1}
    assert env.dt == pytest.approx(0.5)


def test_reset_info_has_the_state() -> None:
    env = AiboApproachBallEnv()
    obs, info = env.reset(seed=3)
    assert info.keys() >= INFO_KEYS
    assert info["commands"] == 0 and info["fell"] is False
    assert 0.5 - 0.05 <= info["ball_distance"] <= 3.0 + 0.05
    # The info is the simulator's state, measured independently here.
    torso, ball = env.data.body(C.TORSO_BODY).xpos, env.data.body(C.BALL_BODY).xpos
    assert info["ball_distance"] == pytest.approx(np.hypot(*(ball - torso)[:2]), abs=1e-9)
    assert (info["x"], info["y"]) == pytest.approx(tuple(torso[:2]), abs=1e-9)
    # The observation is the current frame: counting the ball again gives the same.
    assert obs[1] == env.head.camera.observe(env.data).pixels
    assert obs[0] == pytest.approx(env.data.joint(C.HEAD_PAN).qpos[0], abs=1e-6)


def test_same_seed_same_episode() -> None:
    def rollout(seed: int) -> list:
        env = gym.make(envs.ENV_ID)
        obs, info = env.reset(seed=seed)
        rng = np.random.default_rng(7)
        out = [(obs.tobytes(), info)]
        for _ in range(25):
            obs, reward, term, trunc, info = env.step(int(rng.integers(spec.N_COMMANDS)))
            out.append((obs.tobytes(), reward, term, trunc, info))
            if term or trunc:
                break
        return out

    assert rollout(11) == rollout(11)


def test_different_seeds_different_starts() -> None:
    env = AiboApproachBallEnv()
    starts = {
        tuple(np.round(env.reset(seed=s)[1]["ball_distance"], 6) for _ in [0]) for s in range(8)
    }
    assert len(starts) == 8


@pytest.mark.parametrize("ending", TERMINATING_ENDINGS)
def test_reward_is_ball_share_and_sum_of_terms(ending: str) -> None:
    # The greedy policy reaches the ball from these seeds, so each episode ends with a goal
    # step (the one with a terminal bonus), after steps with the ball seen and hidden.
    env = gym.make(envs.ENV_ID, episode_ending=ending)
    seen_visible = seen_hidden = goal_steps = 0
    for seed in (100, 102, 103):
        obs, _ = env.reset(seed=seed)
        for _ in range(60):
            obs, reward, term, trunc, info = env.step(greedy_policy(obs))
            assert reward == info["reward_ball_size"] + info["reward_terminal_bonus"]
            assert info["reward_ball_size"] == obs[1] / spec.CAMERA_PIXELS
            assert (reward == 0.0) == (not info["ball_visible"])
            seen_visible += info["ball_visible"]
            seen_hidden += not info["ball_visible"]
            if term or trunc:
                break
        assert term and info["is_success"]  # ended at the ball
        goal_steps += 1
        bonus = info["reward_terminal_bonus"]
        assert (bonus > 1.0) if ENDING_RULES[ending].pays_absorbing_value else (bonus == 0.0)
    assert seen_visible > 20 and seen_hidden > 5 and goal_steps == 3


def test_long_random_run_under_randomisation_stays_physical() -> None:
    # 600 random commands with randomised dynamics and obstacles: MuJoCo never warns (no
    # instability, no contact overflow), the robot stays upright, and the observation is
    # the clipped head angle and the ball count.
    env = gym.make(envs.ENV_ID, randomize_dynamics=True, num_obstacles=3)
    unwrapped = env.unwrapped
    rng = np.random.default_rng(1)
    obs, _ = env.reset(seed=5)
    visible = 0
    for _ in range(600):
        obs, reward, term, trunc, info = env.step(int(rng.integers(spec.N_COMMANDS)))
        assert [w.number for w in unwrapped.data.warning] == [0] * len(unwrapped.data.warning)
        assert not info["fell"] and info["torso_tilt"] < 0.3
        assert obs[0] == np.float32(info["head_pan_target"])
        assert abs(info["head_pan_target"]) <= spec.PAN_LIMIT
        visible += info["ball_visible"]
        if term or trunc:
            obs, _ = env.reset()
    assert visible > 50


@pytest.mark.parametrize("ending", TERMINATING_ENDINGS)
def test_episode_ends_at_the_ball(ending: str) -> None:
    env = AiboApproachBallEnv(episode_ending=ending, gamma=0.9)
    env.reset(seed=0, options=NEAR_BALL)
    steps = walk_forward_until_done(env)
    obs, reward, terminated, truncated, info = steps[-1]
    assert terminated and not truncated and info["is_success"] and not info["fell"]
    assert info["ball_pixels"] >= env.goal_ball_pixels
    assert info["commands_to_success"] == len(steps)
    share = info["ball_pixels"] / spec.CAMERA_PIXELS
    if ENDING_RULES[ending].pays_absorbing_value:
        # The goal size's absorbing value, whatever the last frame: (1500 / 5280) / (1 - 0.9).
        goal_value = spec.DEFAULT_GOAL_BALL_PIXELS / spec.CAMERA_PIXELS / (1 - 0.9)
        assert reward == pytest.approx(goal_value, rel=1e-12)
        assert info["reward_terminal_bonus"] == pytest.approx(goal_value - share, rel=1e-12)
    else:
        assert reward == share and info["reward_terminal_bonus"] == 0.0
    for *_, earlier_info in steps[:-1]:
        assert not earlier_info["is_success"] and earlier_info["reward_terminal_bonus"] == 0.0


def test_continue_ending_keeps_going_and_success_sticks() -> None:
    env = gym.make(envs.ENV_ID, episode_ending="continue", max_episode_steps=30)
    env.reset(seed=0, options=NEAR_BALL)
    first = None
    for index in range(30):
        _, reward, terminated, truncated, info = env.step(3 if index > 10 else 0)  # walk, turn away
        assert not terminated
        assert reward == info["ball_pixels"] / spec.CAMERA_PIXELS
        if info["is_success"] and first is None:
            first = info["commands_to_success"]
        if first is not None:
            assert info["is_success"] and info["commands_to_success"] == first
    assert first is not None and truncated
    assert not info["ball_visible"]  # turned away, yet success stays


def test_time_limit_truncates() -> None:
    env = gym.make(envs.ENV_ID, max_episode_steps=5)
    env.reset(seed=0, options={"ball_xy": (-3.0, 0.0)})
    for _ in range(5):
        _, _, terminated, truncated, _ = env.step(3)
    assert truncated and not terminated


def test_fall_terminates_without_success() -> None:
    env = AiboApproachBallEnv(fall_tilt=0.01)  # any step's sway counts as a fall
    env.reset(seed=0, options={"ball_xy": (-3.0, 0.0)})
    _, _, terminated, truncated, info = env.step(3)
    assert terminated and info["fell"] and not info["is_success"]


def test_walking_into_a_wall_is_a_fall() -> None:
    env = AiboApproachBallEnv()
    env.reset(seed=0, options={"ball_xy": (-3.0, 0.0)})
    for _ in range(80):
        _, _, terminated, _, info = env.step(0)
        if terminated:
            break
    assert info["fell"] and info["x"] > 3.5


def test_head_holds_pan_when_ball_is_lost() -> None:
    env = AiboApproachBallEnv()
    obs, info = env.reset(seed=0, options={"ball_xy": (1.0, 0.5)})
    assert info["ball_visible"] and obs[0] > 0.2  # ball to the left, head turned to it
    lost = None
    for _ in range(12):
        obs, _, _, _, info = env.step(4)  # turn right until it is out of sight
        if not info["ball_visible"]:
            lost = obs[0]
            break
    assert lost is not None and lost > 1.0
    obs, _, _, _, info = env.step(4)
    assert not info["ball_visible"] and obs[0] == pytest.approx(lost, abs=0.02)


def test_tracker_centres_the_ball() -> None:
    env = AiboApproachBallEnv()
    for bearing in (-0.4, 0.0, 0.4):  # inside the 57.6 deg field of view at the start
        _, info = env.reset(
            seed=0, options={"ball_xy": (1.2 * np.cos(bearing), 1.2 * np.sin(bearing))}
        )
        env.step(0)
        _, _, _, _, info = env.step(0)
        assert info["ball_visible"]
        assert info["head_pan"] == pytest.approx(info["ball_bearing"], abs=0.1)


@pytest.mark.parametrize("env_id", [envs.ENV_ID, envs.KINEMATIC_ENV_ID])
def test_first_sighting_theta_says_where_the_ball_is(env_id: str) -> None:
    # Turning in place from starts where the ball is out of sight, it comes into view at
    # the image's edge, up to 0.5 rad from where the head pointed. theta must already say
    # where it is (the pan target); the lagging joint angle was off by 0.23 rad on average.
    env = gym.make(env_id)
    errors, joint_lags = [], []
    for seed in range(24):
        obs, _ = env.reset(seed=seed)
        if obs[1] > 0:
            continue
        assert obs[0] == 0.0  # nothing tracked yet
        for _ in range(20):
            obs, _, _, _, info = env.step(spec.LEFT_TURN if seed % 2 else spec.RIGHT_TURN)
            if obs[1] > 0:
                errors.append(abs(obs[0] - info["ball_bearing"]))
                joint_lags.append(abs(info["head_pan"] - info["ball_bearing"]))
                break
    assert len(errors) >= 12
    assert max(errors) < 0.1
    assert np.mean(joint_lags) > 0.15  # the case is exercised: the joint has not caught up


def test_obstacle_can_hide_the_ball() -> None:
    env = AiboApproachBallEnv(num_obstacles=1)
    hidden = 0
    for seed in range(10):
        _, info = env.reset(seed=seed, options={"ball_xy": (2.0, 0.0)})
        hidden += not info["ball_visible"]
    plain = AiboApproachBallEnv()
    assert all(
        plain.reset(seed=s, options={"ball_xy": (2.0, 0.0)})[1]["ball_visible"] for s in range(3)
    )
    assert hidden >= 3


def test_env_pickles_and_restores_its_arguments() -> None:
    env = AiboApproachBallEnv(episode_ending="continue", goal_ball_pixels=1000, num_obstacles=1)
    clone = pickle.loads(pickle.dumps(env))
    assert clone.episode_ending == "continue" and clone.goal_ball_pixels == 1000
    a, _ = env.reset(seed=4)
    b, _ = clone.reset(seed=4)
    np.testing.assert_array_equal(a, b)


VECTOR_SEEDS = (1, 11)  # the ball out of sight in the first, in sight in the second
VECTOR_ACTIONS = np.array([[0, 3], [1, 4], [0, 0], [2, 1], [3, 0], [0, 2]])
"""Commands per step (rows) for each sub-env (columns)."""


def single_env_rollouts() -> dict[str, np.ndarray]:
    """What each sub-env of a vector env must see: the single envs with the same seeds."""
    out: dict[str, list] = {"obs": [], "reward": [], "terminated": [], "ball_distance": []}
    for index, seed in enumerate(VECTOR_SEEDS):
        env = gym.make(envs.ENV_ID)
        obs, info = env.reset(seed=seed)
        rows = [(obs, 0.0, False, info["ball_distance"])]
        for action in VECTOR_ACTIONS[:, index]:
            obs, reward, terminated, truncated, info = env.step(int(action))
            assert not (terminated or truncated)  # no autoreset to account for
            rows.append((obs, reward, terminated, info["ball_distance"]))
        for key, column in zip(out, zip(*rows)):
            out[key].append(column)
        env.close()
    return {key: np.swapaxes(np.array(value), 0, 1) for key, value in out.items()}


def vector_rollouts(mode: str) -> dict[str, np.ndarray]:
    vec = gym.make_vec(envs.ENV_ID, num_envs=len(VECTOR_SEEDS), vectorization_mode=mode)
    obs, info = vec.reset(seed=list(VECTOR_SEEDS))
    rows = [(obs, np.zeros(2), np.zeros(2, bool), info["ball_distance"])]
    for actions in VECTOR_ACTIONS:
        obs, reward, terminated, _, info = vec.step(actions)
        rows.append((obs, reward, terminated, info["ball_distance"]))
    vec.close()
    keys = ("obs", "reward", "terminated", "ball_distance")
    return {key: np.array(column) for key, column in zip(keys, zip(*rows))}


def test_vector_envs_equal_the_single_envs_with_the_same_seeds() -> None:
    single = single_env_rollouts()
    assert np.any(single["reward"] > 0) and np.any(single["reward"] == 0)  # seen and unseen
    for mode in ("sync", "async"):
        vector = vector_rollouts(mode)
        for key, expected in single.items():
            np.testing.assert_array_equal(vector[key], expected, err_msg=f"{mode} {key}")


def test_sb3_subproc_vec_env() -> None:
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    # A fresh worker process has not imported envs: the module prefix imports it.
    vec = make_vec_env("envs:" + envs.ENV_ID, n_envs=2, seed=0, vec_env_cls=SubprocVecEnv)
    obs = vec.reset()
    obs, reward, done, infos = vec.step(np.array([0, 4]))
    vec.close()
    for rank, action in enumerate((0, 4)):  # SB3 seeds worker ``rank`` with seed + rank
        env = gym.make(envs.ENV_ID)
        env.reset(seed=rank)
        expected_obs, expected_reward, *_, info = env.step(action)
        np.testing.assert_array_equal(obs[rank], expected_obs)
        assert reward[rank] == np.float32(expected_reward) and not done[rank]
        assert infos[rank]["ball_distance"] == info["ball_distance"]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"episode_ending": "forever"}, r"episode_ending must be one of \(.*\), got 'forever'"),
        ({"ball_distance_range": (-1.0, 2.0)}, r"ball_distance_range\[0\] must be in \[0.2, 3.5\]"),
        ({"ball_distance_range": (2.0, 1.0)}, r"ball_distance_range must satisfy low <= high"),
        ({"ball_distance_range": (0.5, math.nan)}, r"ball_distance_range\[1\] must be a finite"),
        ({"gamma": 1.0}, r"gamma must be in \[0, 1\), got 1.0"),
        ({"goal_ball_pixels": 0}, rf"goal_ball_pixels must be in 1..{spec.CAMERA_PIXELS}, got 0"),
        (
            {"goal_ball_pixels": spec.CAMERA_PIXELS + 1},
            rf"goal_ball_pixels must be in 1..{spec.CAMERA_PIXELS}, got {spec.CAMERA_PIXELS + 1}",
        ),
        ({"num_obstacles": 4}, r"num_obstacles must be in 0..3, got 4"),
        ({"head_updates_per_command": 0}, r"head_updates_per_command must be in 1..25, got 0"),
        (
            {"physics_timestep": 0.02},
            r"physics_timestep must be one of \(0.0025, 0.005\), got 0.02",
        ),
        ({"render_mode": "ascii"}, r"render_mode must be one of \('human', 'rgb_array'\)"),
        ({"render_camera": "top"}, r"render_camera must be one of .*, got 'top'"),
        ({"tracker_gain": 0.0}, r"tracker_gain must be in \(0, 1\], got 0.0"),
        ({"fall_tilt": 4.0}, r"fall_tilt must be in \(0, 3.14159\), got 4.0"),
        ({"height": 8}, r"height must be in 16..960, got 8"),
        ({"width": 15}, r"^width must be in 16..1280, got 15$"),
        ({"width": 1281}, r"^width must be in 16..1280, got 1281$"),
        (
            {"healthy_height_range": (-0.1, 0.2)},
            r"^healthy_height_range\[0\] must be in \[0, 1\], got -0.1$",
        ),
        (
            {"healthy_height_range": (0.05, 1.5)},
            r"^healthy_height_range\[1\] must be in \[0, 1\], got 1.5$",
        ),
        ({"observation_mode": "image"}, r"^observation_mode must be one of \("),
    ],
)
def test_bad_argument_values_are_named(kwargs: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        AiboApproachBallEnv(**kwargs)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        # The cases: each was silently coerced before.
        ({"goal_ball_pixels": 1.5}, r"goal_ball_pixels must be an integer, got 1.5 \(float\)"),
        ({"goal_ball_pixels": True}, r"goal_ball_pixels must be an integer, got True \(bool\)"),
        ({"ball_distance_range": "12"}, r"ball_distance_range must be a pair .*, got '12'"),
        ({"randomize_dynamics": "no"}, r"randomize_dynamics must be True or False, got 'no'"),
        ({"randomize_dynamics": 1}, r"randomize_dynamics must be True or False, got 1"),
        ({"ball_distance_range": 3.0}, r"ball_distance_range must be a pair"),
        ({"ball_bearing_range": (0.0, "1")}, r"ball_bearing_range\[1\] must be a number"),
        ({"num_obstacles": 1.5}, r"num_obstacles must be an integer, got 1.5"),
        ({"gamma": "0.9"}, r"gamma must be a number, got '0.9'"),
        ({"tracker_gain": None}, r"tracker_gain must be a number, got None"),
        ({"width": 320.0}, r"width must be an integer, got 320.0"),
        ({"xml_file": 3}, r"xml_file must be a model name or a path, got 3"),
    ],
)
def test_bad_argument_types_are_named(kwargs: dict, message: str) -> None:
    with pytest.raises(TypeError, match=message):
        AiboApproachBallEnv(**kwargs)


def test_every_argument_is_checked_by_the_shared_validators() -> None:
    """Each keyword of the env, given a value of a wrong type, is refused by name."""
    names = [n for n in inspect.signature(AiboApproachBallEnv).parameters if n != "render_mode"]
    for name in names:
        with pytest.raises((TypeError, ValueError), match=name):
            AiboApproachBallEnv(**{name: object()})


def test_numpy_scalars_are_accepted() -> None:
    env = AiboApproachBallEnv(
        goal_ball_pixels=np.int64(1000), gamma=np.float32(0.5), randomize_dynamics=np.bool_(True),
        ball_distance_range=np.array([1.0, 2.0]),
    )  # fmt: skip
    assert env.goal_ball_pixels == 1000 and type(env.goal_ball_pixels) is int
    assert env.gamma == 0.5 and type(env.gamma) is float


ALLOWED = re.escape(spec.command_range_text())  # "0\.\.4"


@pytest.mark.parametrize("action", [spec.N_COMMANDS, -1, np.int64(spec.N_COMMANDS + 2)])
def test_out_of_range_action(action: object) -> None:
    env = AiboApproachBallEnv()
    env.reset(seed=0)
    names = ", ".join(spec.COMMAND_NAMES)
    with pytest.raises(
        ValueError, match=rf"^action {int(action)} is out of range; allowed: {ALLOWED} \({names}\)$"
    ):
        env.step(action)


@pytest.mark.parametrize("action", [1.0, "forward", True, np.array([0.5]), np.array([1, 2])])
def test_wrong_action_type(action: object) -> None:
    env = AiboApproachBallEnv()
    env.reset(seed=0)
    if isinstance(action, np.ndarray):  # arrays are described by shape and dtype
        message = (
            rf"^action must be an integer scalar in {ALLOWED}, got an array of shape "
            + re.escape(str(action.shape))
        )
    else:  # the type named is the action's own
        message = rf"^action must be an integer in {ALLOWED}, got .* \({type(action).__name__}\)$"
    with pytest.raises(TypeError, match=message):
        env.step(action)


@pytest.mark.parametrize("action", [2, np.int32(2), np.array(2), np.array([2])])
def test_integer_action_forms_are_accepted(action: object) -> None:
    env = AiboApproachBallEnv()
    env.reset(seed=0)
    assert env.step(action)[4]["commands"] == 1


def test_unknown_reset_option_rejected() -> None:
    env = AiboApproachBallEnv()
    with pytest.raises(ValueError, match=r"unknown reset options \['ball_pos'\]; allowed"):
        env.reset(seed=0, options={"ball_pos": (1.0, 0.0)})


def test_ball_outside_field_option_rejected() -> None:
    env = AiboApproachBallEnv()
    with pytest.raises(ValueError, match="ball_xy"):
        env.reset(seed=0, options={"ball_xy": (5.0, 0.0)})


def test_constants_agree_with_model() -> None:
    env = AiboApproachBallEnv()
    assert env.model.jnt_range[env.model.joint(C.HEAD_PAN).id].tolist() == [
        -spec.PAN_LIMIT,
        spec.PAN_LIMIT,
    ]
    assert env.field.half_size == 4.0


def test_tick_callback_sees_every_control_tick_of_a_command() -> None:
    env = AiboApproachBallEnv()
    env.reset(seed=0)
    ticks: list[int] = []
    envs_seen: set[int] = set()

    def record(callback_env: AiboApproachBallEnv, tick: int) -> None:
        ticks.append(tick)
        envs_seen.add(id(callback_env))

    env.tick_callback = record
    env.step(spec.FORWARD)
    assert ticks == list(range(round(env.dt / 0.01)))  # 10 ms ticks, 50 per command
    assert envs_seen == {id(env)}  # the callback is handed the env itself
    env.tick_callback = None
    env.step(spec.FORWARD)
    assert len(ticks) == 50


def test_stepping_without_a_render_mode_renders_nothing() -> None:
    env = AiboApproachBallEnv()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # render() without a mode would warn
        env.reset(seed=0)
        env.step(spec.FORWARD)


def test_the_head_reaims_only_on_its_update_ticks() -> None:
    """Between full looks the tracker re-aims ``head_updates_per_command - 1`` times per
    command, at evenly spaced ticks; on every other tick the head's targets hold."""
    env = AiboApproachBallEnv(head_updates_per_command=4)
    env.reset(seed=0, options={"ball_xy": (0.8, 0.3)})  # in view, off centre
    head = env.head
    targets: list[tuple[float, float]] = []

    def record(callback_env: AiboApproachBallEnv, tick: int) -> None:
        ctrl = callback_env.data.ctrl
        targets.append((float(ctrl[head.pan_actuator]), float(ctrl[head.tilt_actuator])))

    env.tick_callback = record
    before = (float(env.data.ctrl[head.pan_actuator]), float(env.data.ctrl[head.tilt_actuator]))
    env.step(spec.LEFT_TURN)  # the ball moves across the image while the robot turns
    previous = [before, *targets[:-1]]
    changed = {tick for tick, (now, then) in enumerate(zip(targets, previous)) if now != then}
    # Ticks round(50 k / 4) - 1 for k = 1, 2, 3 (Python rounds 12.5 to 12); the 4th update
    # is the full look after the command's last tick.
    assert changed == {11, 24, 37}


def test_the_smallest_and_largest_frames_and_height_ranges_are_allowed() -> None:
    for kwargs in ({"width": 16, "height": 16}, {"width": 1280, "height": 960},
                   {"healthy_height_range": (0.0, 1.0)}):  # fmt: skip
        AiboApproachBallEnv(**kwargs).close()


def test_human_mode_is_listed_only_with_a_display(monkeypatch: pytest.MonkeyPatch) -> None:
    from envs import aibo_approach_ball_v0 as module

    monkeypatch.setattr(module, "display_unavailable_reason", lambda: "no DISPLAY")
    assert module.available_render_modes() == ["rgb_array"]
    assert AiboApproachBallEnv().metadata["render_modes"] == ["rgb_array"]
    with pytest.raises(
        RuntimeError, match=r"^render_mode='human' needs a display .* \(no DISPLAY\); "
    ):
        AiboApproachBallEnv(render_mode="human")
    monkeypatch.setattr(module, "display_unavailable_reason", lambda: None)
    assert module.available_render_modes() == ["human", "rgb_array"]
    assert AiboApproachBallEnv(render_mode="rgb_array").render_mode == "rgb_array"
    assert AiboApproachBallEnv().render_mode is None


def test_the_env_class_is_imported_on_first_use() -> None:
    from envs.aibo_approach_ball_v0 import AiboApproachBallEnv as EnvClass

    assert envs.AiboApproachBallEnv is EnvClass  # module __getattr__: MuJoCo loads on use
    with pytest.raises(AttributeError, match=r"^module 'envs' has no attribute 'Nope'$"):
        envs.Nope  # noqa: B018
