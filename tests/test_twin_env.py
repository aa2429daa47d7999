"""The kinematic twin: API checks, vector semantics, seeding, shared errors, calibration."""

from __future__ import annotations

import math
import re

import gymnasium as gym
import numpy as np
import pytest

import envs
from aibo_common import spec
from envs.aibo_approach_ball_v0 import AiboApproachBallEnv
from envs.evaluation import evaluate_policy, evaluation_seeds, run_episode
from envs.kinematic import calibrate as K
from envs.kinematic import model as M
from envs.kinematic.env import AiboApproachBallKinematicEnv
from envs.kinematic.evaluation import evaluate_batched
from envs.kinematic.vector_env import AiboApproachBallKinematicVectorEnv
from envs.scripted import greedy_policy

VEC = {"vectorization_mode": "vector_entry_point"}
ALLOWED = re.escape(spec.command_range_text())  # "0\.\.4"


def test_gymnasium_and_sb3_checkers_pass():
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    check_env(gym.make(envs.KINEMATIC_ENV_ID).unwrapped, skip_render_check=False)
    sb3_check_env(AiboApproachBallKinematicEnv(), warn=True)


def test_vector_env_autoresets_on_the_next_step():
    vec = gym.make_vec(envs.KINEMATIC_ENV_ID, num_envs=8, ball_distance_range=(0.5, 0.6), **VEC)
    obs, _ = vec.reset(seed=3)
    ended = np.zeros(8, dtype=bool)
    for _ in range(60):
        actions = np.array([greedy_policy(o) for o in obs])
        obs, reward, terminated, truncated, info = vec.step(actions)
        if ended.any():  # envs that ended last step were reset, not stepped
            assert np.all(info["commands"][ended] == 0)
            assert np.all(reward[ended] == 0.0)
            assert not np.any(terminated[ended] | truncated[ended])
            break
        ended = terminated | truncated
    assert ended.any(), "no episode ended: the autoreset step was never exercised"


def test_time_limit_truncates_in_the_vector_env():
    vec = gym.make_vec(envs.KINEMATIC_ENV_ID, num_envs=3, max_episode_steps=5, **VEC)
    vec.reset(seed=0)
    turn = np.full(3, 3)  # turning in place never reaches a distant ball in 5 commands
    for _ in range(5):
        _, _, terminated, truncated, _ = vec.step(turn)
    assert np.all(truncated) and not np.any(terminated)


def _trajectory(num_envs: int, seed: int | list[int]) -> np.ndarray:
    vec = gym.make_vec(envs.KINEMATIC_ENV_ID, num_envs=num_envs, randomize_dynamics=True, **VEC)
    obs, _ = vec.reset(seed=seed)
    rng = np.random.default_rng(0)
    rows = [obs]
    for _ in range(40):
        obs, *_ = vec.step(rng.integers(0, spec.N_COMMANDS, size=num_envs))
        rows.append(obs)
    return np.stack(rows)


def test_same_seed_same_batch_trajectory_and_env_i_is_the_single_env():
    first, again = _trajectory(4, 11), _trajectory(4, 11)
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(first, _trajectory(4, 12))
    single = gym.make(envs.KINEMATIC_ENV_ID, randomize_dynamics=True)
    obs, _ = single.reset(seed=13)  # env 2 of the batch seeded 11 has seed 13
    rng = np.random.default_rng(0)
    actions = [rng.integers(0, spec.N_COMMANDS, size=4) for _ in range(40)]
    rows = [obs]
    for a in actions:
        obs, *_ = single.step(int(a[2]))
        rows.append(obs)
    # Bit for bit: the single env is the batch's compiled kernel run on one row.
    np.testing.assert_array_equal(np.stack(rows), first[:, 2])


@pytest.mark.parametrize(
    "kwargs",
    [
        {},
        {"num_obstacles": 3, "randomize_dynamics": True},
        {"num_obstacles": 2},
        {"episode_ending": "continue", "ball_distance_range": (0.5, 0.8)},
    ],
    ids=["default", "obstacles+randomized", "obstacles", "kicks+walls"],
)
def test_single_env_equals_its_batch_row_at_every_step(kwargs):
    """Observation, reward, termination and every info value, step by step, bit for bit.

    The settings and seeds make the robots touch obstacles (3 of 4 envs reach the contact
    distance), kick the ball and fall at the walls (``continue``: all 4 fall).
    """
    seeds = [5, 1000003, 42, 7]
    vec = gym.make_vec(envs.KINEMATIC_ENV_ID, num_envs=len(seeds), **kwargs, **VEC)
    singles = [gym.make(envs.KINEMATIC_ENV_ID, **kwargs) for _ in seeds]
    task = singles[0].unwrapped.options.task()
    obs, info = vec.reset(seed=seeds)
    single_obs = [env.reset(seed=seed)[0] for env, seed in zip(singles, seeds)]
    rng = np.random.default_rng(1)
    live = np.ones(len(seeds), dtype=bool)  # compared until the env's first episode ends
    steps = 0
    while live.any() and steps < 200:
        np.testing.assert_array_equal(obs[live], np.stack(single_obs)[live])
        # Greedy with random detours, so the robots also walk into obstacles and walls.
        actions = np.array([greedy_policy(o) for o in obs])
        detour = rng.random(len(seeds)) < 0.3
        actions[detour] = rng.integers(0, spec.N_COMMANDS, size=int(detour.sum()))
        obs, reward, terminated, truncated, info = vec.step(actions)
        for i in np.flatnonzero(live):
            o, r, term, trunc, single_info = singles[i].step(int(actions[i]))
            single_obs[i] = o
            assert (r, term, trunc) == (reward[i], terminated[i], truncated[i])
            for key, value in single_info.items():
                assert value == info[key][i], (key, i, steps)
            assert set(single_info) == {k for k in info if not k.startswith("_")}
            # The reward and the ending are the task's rule (shared with the MuJoCo env).
            pixels, fell = single_info["ball_pixels"], single_info["fell"]
            rule = task.step_reward(pixels, task.goal_reached(pixels), fell)
            assert r == pytest.approx(rule.reward, rel=1e-12) and term == rule.terminated
            live[i] = not (term or trunc)
        steps += 1
    assert steps > 10


def test_same_seed_places_ball_and_obstacles_as_the_mujoco_env():
    mujoco_env = AiboApproachBallEnv(num_obstacles=2, randomize_dynamics=True)
    twin = AiboApproachBallKinematicEnv(num_obstacles=2, randomize_dynamics=True)
    for seed in (0, 7):
        _, info = mujoco_env.reset(seed=seed)
        _, twin_info = twin.reset(seed=seed)
        assert twin_info["ball_distance"] == pytest.approx(info["ball_distance"], abs=2e-3)
        mocap = mujoco_env.data.mocap_pos[mujoco_env.field.obstacle_mocap[:2], :2]
        np.testing.assert_allclose(twin.batch.obstacles[0], mocap)


BAD_KWARGS = [
    {"episode_ending": "sometimes"},
    {"gamma": 1.0},
    {"goal_ball_pixels": 0},
    {"goal_ball_pixels": 1.5},
    {"ball_distance_range": (2.0, 1.0)},
    {"ball_distance_range": "12"},
    {"ball_bearing_range": (-4.0, 0.0)},
    {"num_obstacles": 4},
    {"randomize_dynamics": "no"},
    {"tracker_gain": 0.0},
    {"head_updates_per_command": 0},
]


@pytest.mark.parametrize("kwargs", BAD_KWARGS, ids=lambda k: next(iter(k)))
def test_bad_kwargs_get_the_mujoco_envs_error(kwargs):
    with pytest.raises((TypeError, ValueError)) as expected:
        AiboApproachBallEnv(**kwargs)
    with pytest.raises(expected.type, match=None) as got:
        AiboApproachBallKinematicEnv(**kwargs)
    assert str(got.value) == str(expected.value)


@pytest.mark.parametrize(
    "action", [spec.N_COMMANDS, -1, 1.0, True, "0", np.array([1, 2]), np.array([0.5])]
)
def test_bad_actions_get_the_mujoco_envs_error(action):
    mujoco_env, twin = AiboApproachBallEnv(), AiboApproachBallKinematicEnv()
    mujoco_env.reset(seed=0)
    twin.reset(seed=0)
    with pytest.raises((TypeError, ValueError)) as expected:
        mujoco_env.step(action)
    with pytest.raises(expected.type) as got:
        twin.step(action)
    assert str(got.value) == str(expected.value)


def test_vector_env_refuses_bad_action_batches():
    vec = gym.make_vec(envs.KINEMATIC_ENV_ID, num_envs=2, **VEC)
    vec.reset(seed=0)
    with pytest.raises(TypeError, match=r"shape \(2,\)"):
        vec.step(np.array([0, 1, 2]))
    with pytest.raises(ValueError, match=rf"\[{spec.N_COMMANDS + 2}\] are out of range"):
        vec.step(np.array([0, spec.N_COMMANDS + 2]))


def test_the_batch_refuses_a_bad_command_and_steps_nothing():
    vec = gym.make_vec(envs.KINEMATIC_ENV_ID, num_envs=3, **VEC)
    vec.reset(seed=0)
    batch = vec.unwrapped.batch
    before = batch.state.copy(), batch.ints.copy()
    bad = spec.N_COMMANDS
    with pytest.raises(
        ValueError, match=rf"actions \[{bad}\] are out of range; allowed: {ALLOWED}"
    ):
        batch.step(np.array([0, bad, 1]))  # the kernel checks every row before stepping any
    np.testing.assert_array_equal(batch.state, before[0])
    np.testing.assert_array_equal(batch.ints, before[1])
    with pytest.raises(ValueError, match=r"actions must have shape \(3,\)"):
        batch.step(np.array([0, 1]))


def test_disc_rectangle_area_matches_a_fine_grid():
    grid = np.linspace(-60.0, 60.0, 1201)
    xs, ys = np.meshgrid(grid, grid)
    cell = (grid[1] - grid[0]) ** 2
    for cx, cy, radius, y0 in [
        (40.0, 5.0, 12.0, -30.0),
        (-10.0, 25.0, 30.0, -5.0),
        (0.0, 0.0, 50.0, -30.0),
        (-40.0, 27.0, 6.0, -30.0),  # at a corner: every sign case of the corner areas
        (40.0, -27.0, 6.0, -30.0),
    ]:
        inside = (
            ((xs - cx) ** 2 + (ys - cy) ** 2 <= radius**2)
            & (np.abs(xs) <= 44)
            & (ys >= y0)
            & (ys <= 30)
        )
        area = M.disc_rectangle_area(
            np.array([cx]), np.array([cy]), np.array([radius]), -44.0, 44.0, y0, 30.0
        )
        assert area[0] == pytest.approx(inside.sum() * cell, rel=0.01)


def test_the_reference_functions_keep_the_broadcast_shape():
    # 2-D and scalar inputs come back in their broadcast shape, element by element the flat
    # call's values (the tests above and the kernel use flat arrays only).
    cx = np.array([[0.0, 10.0, -30.0], [5.0, 40.0, 44.0]])
    area = M.disc_rectangle_area(cx, 2.0, np.array([[12.0], [30.0]]), -44.0, 44.0, -30.0, 30.0)
    assert area.shape == (2, 3)
    flat = M.disc_rectangle_area(cx.ravel(), np.full(6, 2.0), np.repeat([12.0, 30.0], 3),
                                 -44.0, 44.0, -30.0, 30.0)  # fmt: skip
    np.testing.assert_array_equal(area.ravel(), flat)
    assert np.shape(M.disc_rectangle_area(0.0, 0.0, 5.0, -44.0, 44.0, -30.0, 30.0)) == ()
    geometry = M.load_calibration().geometry
    yaw = np.array([[0.0, 0.5], [1.0, -2.0], [3.0, 0.1]])
    pose = M.camera_pose(geometry, 0.3, -0.2, yaw, np.array([0.4, -0.4]), 0.6)
    flat_pose = M.camera_pose(geometry, np.full(6, 0.3), np.full(6, -0.2), yaw.ravel(),
                              np.tile([0.4, -0.4], 3), np.full(6, 0.6))  # fmt: skip
    for got, want in zip(pose.columns().T, flat_pose.columns().T, strict=True):
        np.testing.assert_array_equal(got, want)
    assert pose.pos[0].shape == pose.up[2].shape == pose.right[1].shape == (3, 2)
    columns = pose.columns()
    assert columns.shape == (6, 11) and columns.flags["C_CONTIGUOUS"]
    np.testing.assert_array_equal(columns[:, 0], pose.pos[0].ravel())
    np.testing.assert_array_equal(columns[:, 10], pose.up[2].ravel())


def test_an_obstacle_on_the_line_of_sight_hides_the_ball_in_the_reference_model():
    cal = M.load_calibration()
    # The robot 0.8 m behind the ball, looking at it; an obstacle halfway, or none.
    camera = M.camera_pose(cal.geometry, np.array([-0.8, -0.8]), np.zeros(2), np.zeros(2),
                           np.zeros(2), np.full(2, 0.3))  # fmt: skip
    clear, _, _ = M.ball_pixels(cal, camera, 0.0, 0.0, None)
    empty, _, _ = M.ball_pixels(cal, camera, 0.0, 0.0, np.zeros((2, 0, 2)))
    assert clear[0] > 0 and clear[0] == clear[1]
    np.testing.assert_array_equal(clear, empty)  # None is "no obstacles"
    hidden, _, _ = M.ball_pixels(cal, camera, 0.0, 0.0, np.array([[[-0.4, 0.0]], [[-0.4, 3.0]]]))
    assert hidden[0] == 0 and hidden[1] == clear[1]  # halfway: hidden; 3 m aside: seen
    # The ball 0.8 m beyond the origin: seen with no obstacles, hidden by one at the origin.
    far, _, _ = M.ball_pixels(cal, camera, 0.8, 0.0, None)
    behind, _, _ = M.ball_pixels(cal, camera, 0.8, 0.0, np.zeros((1, 1, 2)))
    assert far[0] > 0 and behind[0] == 0


def test_calibration_matches_a_fresh_mujoco_measurement():
    """Gait means within 4 standard errors (+1 mm / 0.5 deg); pixel model on fresh poses."""
    cal = M.load_calibration()
    config = K.CalibrationConfig(gait_commands=250, camera_samples=200, head_episodes=4, seed=5)
    moves, commands = K.measure_displacements(config, randomize=False)
    mean, within, between = K.gait_statistics(moves, commands)
    counts = np.array([sum((c == k).sum() for c in commands) for k in range(spec.N_COMMANDS)])
    stderr = np.sqrt(np.diagonal(cal.gait_cov, axis1=1, axis2=2) / counts[:, None])
    tolerance = 4.0 * stderr + np.array([0.001, 0.001, math.radians(0.5)])
    assert np.all(np.abs(mean - cal.gait_mean) <= tolerance)
    record = K.record_camera(config, cal.geometry)
    _, fit = K.fit_pixels(cal, record)  # refit only to get the stats; compare with the shipped one
    p = record.pose
    camera = M.camera_pose(cal.geometry, p["x"], p["y"], p["yaw"], p["pan"], p["tilt"])
    twin, _, _ = M.ball_pixels(cal, camera, p["ball_x"], p["ball_y"], record.obstacles)
    assert np.mean((twin > 0) == (record.pixels > 0)) >= 0.95
    big = (record.pixels >= 20) & (twin > 0)
    assert np.median(np.abs(twin[big] - record.pixels[big]) / record.pixels[big]) <= 0.06
    # The head: MuJoCo's commands replayed on the twin end at MuJoCo's head angles (the
    # shipped fit: pan 0.031 rad, tilt 0.022 rad RMS; holding still would be ~0.2 and ~0.1).
    head = K.record_head(config)
    seen = head.start["pixels"] > 0
    pan, tilt = K.replay_head(cal, head)
    assert np.sqrt(np.mean((pan - head.end["pan"])[seen] ** 2)) <= 0.06
    assert np.sqrt(np.mean((tilt - head.end["tilt"])[seen] ** 2)) <= 0.04


def test_greedy_transfers_on_a_small_seed_set():
    """The transfer table's greedy row, on 12 held-out seeds: same successes, commands within 12 %."""
    seeds = evaluation_seeds(12)
    mujoco_result = evaluate_policy(greedy_policy, seeds=seeds)
    twin = gym.make(envs.KINEMATIC_ENV_ID)
    twin_episodes = [run_episode(twin, greedy_policy, seed) for seed in seeds]
    twin_success = np.mean([e.success for e in twin_episodes])
    assert twin_success == pytest.approx(mujoco_result.success_rate, abs=0.09)
    twin_commands = np.mean([e.commands_to_ball for e in twin_episodes if e.success])
    assert twin_commands == pytest.approx(mujoco_result.mean_commands_to_ball, rel=0.12)


def _one_by_one(policy, seeds, max_episode_steps=200, **kwargs):  # noqa: ANN001, ANN202
    twin = gym.make(envs.KINEMATIC_ENV_ID, max_episode_steps=max_episode_steps, **kwargs)
    try:
        return tuple(run_episode(twin, policy, seed) for seed in seeds)
    finally:
        twin.close()


def test_batched_evaluation_equals_episode_by_episode_for_every_policy():
    seeds = evaluation_seeds(6)

    def forward(observation: np.ndarray) -> int:
        return 0  # walks straight on: into a wall (a fall) unless the ball is ahead

    def turn_left(observation: np.ndarray) -> int:
        return 3  # never reaches the ball: every episode runs to the time limit

    singles = [greedy_policy, forward, turn_left]
    batch = [lambda obs, p=p: np.array([p(o) for o in obs]) for p in singles]
    for kwargs, limit in [({}, 200), ({"num_obstacles": 2, "ball_distance_range": (0.5, 1.5)}, 60)]:
        results = evaluate_batched(batch, seeds, kwargs, limit)
        assert len(results) == 3
        for single, result in zip(singles, results, strict=True):
            assert result.episodes == _one_by_one(single, seeds, limit, **kwargs)
        episodes = [e for r in results for e in r.episodes]
        assert any(e.fell for e in episodes) and any(e.success for e in episodes)
        assert any(e.length == limit and not e.success for e in episodes)  # truncated
    (default,) = evaluate_batched([batch[1]])
    assert [e.seed for e in default.episodes] == evaluation_seeds(100)


def test_render_is_a_top_down_frame():
    env = AiboApproachBallKinematicEnv(render_mode="rgb_array", num_obstacles=1)
    env.reset(seed=0)
    frame = env.render()
    assert frame is not None and frame.shape == (400, 400, 3) and frame.dtype == np.uint8
    assert np.any(np.all(frame == (255, 115, 15), axis=-1))  # the ball is drawn


def test_walking_into_a_wall_is_a_fall():
    env = AiboApproachBallKinematicEnv(episode_ending="continue")
    env.reset(seed=0, options={"ball_xy": (3.7, 3.7)})
    for _ in range(70):
        _, _, terminated, _, info = env.step(0)
        if terminated:
            break
    assert info["fell"] and terminated and info["x"] > 3.7


def test_an_obstacle_stops_the_robot_at_the_contact_distance():
    env = AiboApproachBallKinematicEnv(num_obstacles=1, episode_ending="continue")
    env.reset(seed=0, options={"ball_xy": (2.0, 0.0)})
    env.batch.obstacles[0, 0] = (0.6, 0.0)  # straight ahead, between robot and ball
    contact = env.batch.cal.obstacle_contact
    gaps, xs = [], []
    for _ in range(12):  # 0.96 m of walking forward: into the obstacle, then along it
        _, _, terminated, _, info = env.step(0)
        gaps.append(math.hypot(info["x"] - 0.6, info["y"]))
        xs.append(info["x"])
        if terminated:  # a command ending in contact may topple the robot
            break
    assert min(gaps) >= contact - 1e-9  # never closer than the contact distance
    first = next(k for k, gap in enumerate(gaps) if gap < contact + 1e-6)
    assert xs[first] < 0.6 - contact + 0.01  # stopped in front of it, not walked through


def test_walking_into_the_ball_kicks_it_ahead_and_it_rolls_on():
    env = AiboApproachBallKinematicEnv(episode_ending="continue")
    env.reset(seed=0, options={"ball_xy": (0.35, 0.0)})
    cal, batch = env.batch.cal, env.batch
    for _ in range(10):
        env.step(0)
        if batch.ball_vx[0] != 0.0:
            break
    else:
        pytest.fail("the ball was never kicked")
    yaw = float(batch.yaw[0])
    assert batch.ball_vx[0] == pytest.approx(cal.kick_speed * math.cos(yaw))
    ahead = (batch.ball_x[0] - batch.x[0]) * math.cos(yaw) + (
        batch.ball_y[0] - batch.y[0]
    ) * math.sin(yaw)
    assert ahead == pytest.approx(cal.kick_distance, abs=1e-9)
    ball, speed = float(batch.ball_x[0]), float(batch.ball_vx[0])
    env.step(3)  # turning in place: the ball rolls on, slowing down
    assert batch.ball_x[0] == pytest.approx(ball + speed)
    assert batch.ball_vx[0] == pytest.approx(speed * cal.kick_decay)


def test_sb3_vec_env_adapter_resets_in_the_same_step_and_trains():
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor

    from envs.kinematic.sb3 import TwinVecEnv

    model = PPO("MlpPolicy", VecMonitor(TwinVecEnv(4, seed=1)), n_steps=64, batch_size=64, seed=0)
    model.learn(total_timesteps=256)
    assert model.num_timesteps == 256


def test_sb3_vec_env_adapter_equals_the_single_env_and_resets_in_the_same_step():
    from envs.kinematic.sb3 import TwinVecEnv

    vec = TwinVecEnv(2, seed=0, max_episode_steps=30, ball_distance_range=(0.5, 0.6))
    singles = [AiboApproachBallKinematicEnv(ball_distance_range=(0.5, 0.6)) for _ in range(2)]
    obs = vec.reset()
    expected = [env.reset(seed=i)[0] for i, env in enumerate(singles)]
    np.testing.assert_array_equal(obs, np.stack(expected))
    ended = {"terminated": 0, "truncated": 0}
    for _ in range(70):
        actions = [greedy_policy(o) if i == 0 else 3 for i, o in enumerate(obs)]  # 1 only turns
        obs, rewards, dones, infos = vec.step(np.array(actions))
        for i, env in enumerate(singles):
            single, reward, terminated, truncated, info = env.step(actions[i])
            truncated = truncated or info["commands"] >= 30
            assert rewards[i] == pytest.approx(reward) and rewards.dtype == np.float32
            assert dones[i] == (terminated or truncated)
            assert infos[i]["x"] == pytest.approx(info["x"])
            if dones[i]:
                np.testing.assert_array_equal(infos[i]["terminal_observation"], single)
                assert infos[i]["TimeLimit.truncated"] == (truncated and not terminated)
                ended["truncated" if infos[i]["TimeLimit.truncated"] else "terminated"] += 1
                assert vec.vector_env.batch.commands[i] == 0  # already reset, in this step
                single = env.reset()[0]
            else:
                assert "terminal_observation" not in infos[i]
            np.testing.assert_array_equal(obs[i], single)  # after a reset: the new episode's
        if ended["terminated"] and ended["truncated"]:
            break
    assert ended["terminated"] >= 1 and ended["truncated"] >= 1


def test_sb3_vec_env_adapter_methods():
    from envs.kinematic.sb3 import TwinVecEnv

    vec = TwinVecEnv(3)
    assert vec.observation_space == vec.vector_env.single_observation_space
    discrete = gym.spaces.Discrete(spec.N_COMMANDS)
    assert vec.action_space == vec.vector_env.single_action_space == discrete
    assert vec.seed(7) == [7, 8, 9] and vec.seed() == [None, None, None]
    vec.seed(7)
    first = vec.reset()
    seeded = TwinVecEnv(3, seed=7)
    np.testing.assert_array_equal(first, seeded.reset())
    # The whole state, not only the observation (often [0, 0] at a reset).
    np.testing.assert_array_equal(vec.vector_env.batch.state, seeded.vector_env.batch.state)
    unseeded = TwinVecEnv(3)
    unseeded.reset()
    assert not np.array_equal(vec.vector_env.batch.state, unseeded.vector_env.batch.state)
    # The seed is used once: later resets go on along its stream, the same for both.
    state_at_seeding = vec.vector_env.batch.state.copy()
    vec.reset()
    seeded.reset()
    np.testing.assert_array_equal(vec.vector_env.batch.state, seeded.vector_env.batch.state)
    assert not np.array_equal(vec.vector_env.batch.state, state_at_seeding)
    assert vec.reset_infos == [{}, {}, {}]
    assert vec.get_attr("max_episode_steps") == [200, 200, 200]
    assert vec.get_attr("max_episode_steps", indices=[0, 2]) == [200, 200]
    vec.set_attr("max_episode_steps", 50)
    assert vec.vector_env.max_episode_steps == 50
    assert vec.env_method("render", indices=1) == [None]
    # Positional and keyword arguments reach the vector env's method.
    assert vec.env_method("__getattribute__", "max_episode_steps", indices=[0, 1]) == [50, 50]
    [(reset_observation, _)] = vec.env_method("reset", seed=3, indices=[0])
    reseeded = TwinVecEnv(3, seed=3)
    np.testing.assert_array_equal(reset_observation, reseeded.reset())
    np.testing.assert_array_equal(vec.vector_env.batch.state, reseeded.vector_env.batch.state)
    assert vec.env_is_wrapped(gym.Wrapper) == [False, False, False]
    assert vec.env_is_wrapped(gym.Wrapper, indices=[1]) == [False]
    with pytest.raises(ValueError, match=rf"actions \[{spec.N_COMMANDS}\] are out of range"):
        vec.step_async(np.array([0, spec.N_COMMANDS, 0]))
    vec.step_async(np.array([[0], [1], [2]]))  # SB3's (n, 1) discrete actions
    assert vec.step_wait()[0].shape == (3, 2)
    vec.close()


def test_reset_options_are_checked_alike_by_every_env() -> None:
    mujoco_env = AiboApproachBallEnv()
    twin = AiboApproachBallKinematicEnv()
    vec = gym.make_vec(envs.KINEMATIC_ENV_ID, num_envs=2, **VEC).unwrapped
    limit = mujoco_env.field.half_size - mujoco_env.field.ball_radius
    assert twin.batch.geometry.ball_limit == pytest.approx(limit)  # the twin's walls are MuJoCo's
    length, width = mujoco_env.walker.footprint
    assert twin.batch.geometry.footprint == pytest.approx((length, width))  # and its robot
    robot = rf"is inside the robot: .* footprint \|x\| <= {length:g} m, \|y\| <= {width:g} m"
    try:
        for env in (mujoco_env, twin, vec):
            env.reset(seed=0, options={"ball_xy": (limit, -limit)})  # on the limit: allowed
            env.reset(seed=0, options={"ball_xy": (length + 1e-6, 0.0)})  # just ahead of it
            bad = [
                ({"ball_xy": (limit + 1e-6, 0.0)}, f"must lie within \\+-{limit} m"),
                ({"ball_xy": (float("nan"), 0.0)}, f"must lie within \\+-{limit} m"),
                ({"ball_xy": (1.0, 0.0, 0.0)}, r"must be \(x, y\)"),
                ({"ball_xy": "12"}, r"must be \(x, y\)"),
                ({"ball_xy": ("a", "b")}, r"must be \(x, y\).* in metres, got \('a', 'b'\)"),
                ({"ball_xy": (True, False)}, r"\(numbers, not bools\), got \(True, False\)"),
                ({"ball_xy": np.array([1.0, True], dtype=object)}, r"numbers, not bools"),
                ({"ball_xy": (0.0, 0.0)}, rf"\[0.0, 0.0\] {robot}"),
                ({"ball_xy": (-length, width)}, robot),
                ({"ball_xy": (1.0, 0.0), "ball_pos": 1}, r"unknown reset options \['ball_pos'\]"),
            ]
            for options, message in bad:
                with pytest.raises(ValueError, match=message):
                    env.reset(seed=0, options=options)
            with pytest.raises(TypeError, match="options must be a dict or None, got"):
                env.reset(seed=0, options=[("ball_xy", (1.0, 0.0))])
        # The vector env: one position for all, or one row per env; 3 rows for 2 envs is refused.
        obs, info = vec.reset(seed=0, options={"ball_xy": [(1.0, 0.0), (-1.0, 0.5)]})
        assert info["ball_distance"][0] != info["ball_distance"][1]
        with pytest.raises(ValueError, match=r"must be \(x, y\) or 2 rows of \(x, y\)"):
            vec.reset(seed=0, options={"ball_xy": np.zeros((3, 2))})
    finally:
        mujoco_env.close()
        twin.close()
        vec.close()


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"num_envs": 0}, ValueError, "num_envs must be in 1..inf, got 0"),
        ({"num_envs": True}, TypeError, r"num_envs must be an integer, got True \(bool\)"),
        ({"num_envs": 2.0}, TypeError, r"num_envs must be an integer, got 2.0 \(float\)"),
        ({"max_episode_steps": 0}, ValueError, "max_episode_steps must be in 1..inf, got 0"),
        ({"max_episode_steps": False}, TypeError, "max_episode_steps must be an integer"),
        ({"render_mode": "human"}, ValueError,
         r"render_mode must be one of \('rgb_array',\), got 'human'"),
    ],
)  # fmt: skip
def test_the_vector_env_refuses_bad_arguments_naming_them(
    kwargs: dict[str, object], error: type[Exception], message: str
) -> None:
    with pytest.raises(error, match=message):
        AiboApproachBallKinematicVectorEnv(**kwargs)  # type: ignore[arg-type]


def test_the_vector_env_defaults_and_smallest_settings() -> None:
    vec = AiboApproachBallKinematicVectorEnv()
    assert vec.num_envs == 1 and vec.max_episode_steps == 200 and vec.render_mode is None
    assert vec.observation_space.shape == (1, 2) and vec.action_space.shape == (1,)
    tiny = AiboApproachBallKinematicVectorEnv(num_envs=1, max_episode_steps=1,
                                              render_mode="rgb_array")  # fmt: skip
    tiny.reset(seed=0)
    _, _, _, truncated, _ = tiny.step(np.array([3]))
    assert truncated.tolist() == [True]  # one command is the whole episode
    assert tiny.render_mode == "rgb_array"


def test_the_vector_env_resets_the_masked_envs_and_checks_the_mask_and_seeds() -> None:
    vec = AiboApproachBallKinematicVectorEnv(num_envs=3)
    _, first = vec.reset(seed=5)
    _, listed = AiboApproachBallKinematicVectorEnv(num_envs=3).reset(seed=[5, 6, 7])
    np.testing.assert_array_equal(first["ball_distance"], listed["ball_distance"])
    assert first["_ball_distance"].dtype == np.bool_ and first["_ball_distance"].all()
    for _ in range(3):
        _, _, _, _, stepped = vec.step(np.array([0, 0, 0]))
    _, partly = vec.reset(options={"reset_mask": np.array([False, True, False])})
    assert partly["commands"].tolist() == [3, 0, 3]  # env 1 only starts again
    np.testing.assert_array_equal(partly["x"][[0, 2]], stepped["x"][[0, 2]])
    with pytest.raises(ValueError, match=r"reset_mask'\] must be a bool array of shape \(3,\)"):
        vec.reset(options={"reset_mask": np.array([True, False])})
    with pytest.raises(ValueError, match=r"reset_mask'\] must be a bool array of shape \(3,\)"):
        vec.reset(options={"reset_mask": np.array([1, 0, 1])})
    with pytest.raises(ValueError, match="seed must be an int, None or 3 seeds, got 2"):
        vec.reset(seed=[1, 2])
    allowed = r"seed must be an int, None or a sequence of 3 ints or Nones, got "
    for seed, shown in [
        (1.5, r"1.5 \(float\)$"),
        (True, r"True \(bool\)$"),
        ("7", r"'7' \(str\)"),
        ([1, 2.5, 3], r"2.5 \(float\) in it$"),
        ([1, False, 3], r"False \(bool\)"),
    ]:
        with pytest.raises(TypeError, match=allowed + shown):
            vec.reset(seed=seed)  # type: ignore[arg-type]
    _, some = vec.reset(seed=[5, None, np.int64(7)])  # ints, NumPy ints and None are seeds
    assert some["ball_distance"][0] == first["ball_distance"][0]
    assert some["ball_distance"][2] == first["ball_distance"][2]


def test_an_unseeded_reset_goes_on_with_the_generators_of_the_last_seed() -> None:
    one, two = (AiboApproachBallKinematicVectorEnv(num_envs=2) for _ in range(2))
    one.reset(seed=11)
    two.reset(seed=11)
    _, again_one = one.reset()  # no seed: the same generators go on, in both
    _, again_two = two.reset()
    np.testing.assert_array_equal(again_one["ball_distance"], again_two["ball_distance"])
    assert not np.array_equal(again_one["ball_distance"], one.reset(seed=11)[1]["ball_distance"])


def test_the_vector_env_refuses_a_bool_or_out_of_range_action_batch() -> None:
    vec = AiboApproachBallKinematicVectorEnv(num_envs=2)
    vec.reset(seed=0)
    with pytest.raises(TypeError, match=rf"integer array of shape \(2,\) in {ALLOWED}, got shape "
                                        r"\(2,\) and dtype bool"):  # fmt: skip
        vec.step(np.array([True, False]))
    with pytest.raises(TypeError, match="dtype float64"):
        vec.step(np.array([0.0, 1.0]))
    last = spec.N_COMMANDS - 1
    with pytest.raises(
        ValueError,
        match=rf"actions \[{last + 1}\] are out of range; allowed: {ALLOWED} \(forward",
    ):
        vec.step(np.array([last, last + 1]))
    with pytest.raises(ValueError, match=r"actions \[-1\] are out of range"):
        vec.step(np.array([-1, 0]))
    vec.step(np.array([last, 0]))  # the range's ends are commands
