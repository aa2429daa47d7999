"""The MJCF model: compiles, stands, steps cleanly; names and contact rules hold."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from aibo_common import spec
from assets import ROBOT_XML, SCENE_XML, asset_path
from envs import constants as C
from envs import walker as W


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(asset_path(SCENE_XML)))


def test_robot_and_scene_compile() -> None:
    robot = mujoco.MjModel.from_xml_path(str(asset_path(ROBOT_XML)))
    assert robot.nu == 14
    assert mujoco.MjModel.from_xml_path(str(asset_path(SCENE_XML))).nu == 14


def test_unknown_asset_is_a_clear_error() -> None:
    with pytest.raises(FileNotFoundError, match="nope.xml"):
        asset_path("nope.xml")


def test_robot_mass_and_dimensions(model: mujoco.MjModel) -> None:
    torso = model.body(C.TORSO_BODY).id
    assert model.body_subtreemass[torso] == pytest.approx(1.5, abs=0.01)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key(C.HOME_KEYFRAME).id)
    mujoco.mj_forward(model, data)
    camera = model.camera(C.HEAD_CAMERA).id
    assert 0.2 <= data.cam_xpos[camera, 2] <= 0.26  # camera ~0.23 m above the floor
    for leg in C.LEGS:  # feet rest on the floor in the home pose
        assert data.site(f"{leg}_foot_site").xpos[2] == pytest.approx(C.FOOT_RADIUS, abs=1e-4)
    assert model.cam_resolution[camera].tolist() == [spec.CAMERA_WIDTH, spec.CAMERA_HEIGHT]


def test_named_joints_and_actuators(model: mujoco.MjModel) -> None:
    names = (*C.LEG_JOINT_NAMES, C.HEAD_PAN, C.HEAD_TILT)
    assert len(set(names)) == len(names) == 14
    for name in names:
        joint, actuator = model.joint(name), model.actuator(name)
        assert model.jnt_type[joint.id] == mujoco.mjtJoint.mjJNT_HINGE, name
        assert actuator.trntype[0] == mujoco.mjtTrn.mjTRN_JOINT, name
        assert actuator.trnid[0] == joint.id, name  # each servo drives its own joint
        # A position servo: force = kp * (ctrl - q), so the bias is -kp * q.
        assert actuator.gainprm[0] > 0 and actuator.biasprm[1] == -actuator.gainprm[0], name


def test_home_pose_stands_still_without_warnings(model: mujoco.MjModel) -> None:
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key(C.HOME_KEYFRAME).id)
    mujoco.mj_step(model, data, 400)  # 2 s
    assert data.qpos[2] == pytest.approx(C.STAND_TORSO_HEIGHT, abs=0.005)
    assert np.abs(data.qpos[:2]).max() < 0.005
    assert all(w.number == 0 for w in data.warning)


def test_random_controls_step_without_warnings(model: mujoco.MjModel) -> None:
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key(C.HOME_KEYFRAME).id)
    rng = np.random.default_rng(0)
    low, high = model.actuator_ctrlrange.T
    for _ in range(200):
        data.ctrl[:] = rng.uniform(low, high)
        mujoco.mj_step(model, data, 5)
    assert np.all(np.isfinite(data.qpos))
    assert all(w.number == 0 for w in data.warning), [w.number for w in data.warning]


def test_robot_parts_never_collide_with_each_other(model: mujoco.MjModel) -> None:
    robot = model.body_rootid[model.geom_bodyid] == model.body(C.TORSO_BODY).id
    ids = np.flatnonzero(robot)
    for i in ids:
        for j in ids:
            touch = (model.geom_contype[i] & model.geom_conaffinity[j]) or (
                model.geom_contype[j] & model.geom_conaffinity[i]
            )
            assert not touch, (model.geom(i).name, model.geom(j).name)


def test_feet_and_ball_touch_the_floor(model: mujoco.MjModel) -> None:
    floor = model.geom("floor").id
    for name in (*C.FOOT_GEOMS, C.BALL_GEOM):
        g = model.geom(name).id
        assert (model.geom_contype[g] & model.geom_conaffinity[floor]) or (
            model.geom_contype[floor] & model.geom_conaffinity[g]
        )


def test_inverse_kinematics_inverts_forward_kinematics() -> None:
    rng = np.random.default_rng(0)
    angles = np.empty((500, 4, 3))
    angles[..., 0] = rng.uniform(-0.4, 0.4, (500, 4))
    angles[..., 1] = rng.uniform(0.2, 1.2, (500, 4)) * np.array([1, 1, -1, -1])
    angles[..., 2] = rng.uniform(0.5, 2.2, (500, 4)) * np.array([-1, -1, 1, 1])
    feet = W.leg_forward_kinematics(angles)
    np.testing.assert_allclose(
        W.leg_inverse_kinematics(feet, C.KNEE_BENDS_BACKWARD), angles, atol=1e-9
    )


def test_inverse_kinematics_matches_mujoco_forward_kinematics(model: mujoco.MjModel) -> None:
    data = mujoco.MjData(model)
    target = np.array([0.03, 0.01, -0.09])
    angles = W.leg_inverse_kinematics(np.tile(target, (4, 1)), C.KNEE_BENDS_BACKWARD)
    for leg, leg_angles in zip(C.LEGS, angles):
        for joint, value in zip(C.LEG_JOINTS, leg_angles):
            data.joint(f"{leg}_{joint}").qpos = value
    mujoco.mj_kinematics(model, data)
    torso = model.body(C.TORSO_BODY).id
    rot = data.xmat[torso].reshape(3, 3)
    for index, leg in enumerate(C.LEGS):
        local = rot.T @ (data.site(f"{leg}_foot_site").xpos - data.xpos[torso])
        np.testing.assert_allclose(local - C.HIP_POSITIONS[index], target, atol=1e-9)


def test_unreachable_foot_target_is_rejected() -> None:
    message = r"^foot target out of the leg's reach \(\|cos knee\| > 1\)$"
    with pytest.raises(ValueError, match=message):
        W.leg_inverse_kinematics(np.tile([0.0, 0.0, -0.5], (4, 1)), C.KNEE_BENDS_BACKWARD)
    # Just out of reach (5 % beyond the straight leg): |cos knee| is 1.2, not far beyond 1.
    just_beyond = [0.0, 0.0, -1.05 * (C.THIGH_LENGTH + C.SHIN_LENGTH)]
    with pytest.raises(ValueError, match=message):
        W.leg_inverse_kinematics(np.tile(just_beyond, (4, 1)), C.KNEE_BENDS_BACKWARD)


def test_gait_cycle_starts_and_ends_standing() -> None:
    # The plan itself arrives at the stand: its second-last tick is already there, so the
    # last row (set to the stand) is no jump; in between the legs really move.
    stand = W.STAND_ANGLES.ravel()
    for command in W.calibrated_commands():
        targets = W.plan_step(command, 50)
        np.testing.assert_allclose(targets[0], stand, atol=0.002)
        np.testing.assert_allclose(targets[-2], stand, atol=0.002)
        assert np.abs(targets[25] - stand).max() > 0.05


def test_gait_cycle_lifts_each_diagonal_pair_in_its_half() -> None:
    # Pair (FL, RR) swings around a quarter of the cycle, (FR, RL) around three quarters;
    # the swing foot rises STEP_HEIGHT above the stance height at mid-swing.
    for command in W.calibrated_commands():
        feet = W.leg_forward_kinematics(W.plan_step(command, 100).reshape(100, 4, 3))
        lift = feet[..., 2] - W.STAND_FOOT[2]
        first, second = (
            [C.LEGS.index(leg) for leg in ("FL", "RR")],
            [C.LEGS.index(leg) for leg in ("FR", "RL")],
        )
        np.testing.assert_allclose(lift[24, first], C.STEP_HEIGHT, atol=1e-3)
        np.testing.assert_allclose(lift[24, second], 0.0, atol=1e-6)
        np.testing.assert_allclose(lift[74, second], C.STEP_HEIGHT, atol=1e-3)
        np.testing.assert_allclose(lift[74, first], 0.0, atol=1e-6)


def test_home_keyframe_is_the_computed_stand(model: mujoco.MjModel) -> None:
    """scene.xml's literal home pose agrees with walker.STAND_ANGLES (computed by IK)."""
    key = model.key(C.HOME_KEYFRAME)
    for name, angle in zip(C.LEG_JOINT_NAMES, W.STAND_ANGLES.ravel()):
        joint, actuator = model.joint(name), model.actuator(name)
        assert key.qpos[joint.qposadr[0]] == pytest.approx(angle, abs=1e-4), name
        assert key.ctrl[actuator.id] == pytest.approx(angle, abs=1e-4), name
    root = model.joint(C.ROOT_JOINT).qposadr[0]
    assert key.qpos[root + 2] == pytest.approx(C.STAND_TORSO_HEIGHT, abs=1e-9)


def test_parked_obstacles_wait_outside_the_walls(model: mujoco.MjModel) -> None:
    from envs.arena import Field

    field = Field(model)
    assert field.parked_xy.shape == (field.max_obstacles, 2)
    assert np.all(np.abs(field.parked_xy).max(axis=1) > field.half_size + 1.0)


def test_ball_placement_puts_it_at_rest_unrotated_where_asked(model: mujoco.MjModel) -> None:
    """``Field.place_ball`` sets position, identity orientation and zero velocity; the
    position accessor reads back the 3-vector MuJoCo's kinematics put the ball at."""
    from envs.arena import Field

    field = Field(model)
    data = mujoco.MjData(model)
    ball = model.body(C.BALL_BODY).id
    data.qpos[field.ball_qpos_adr + 3 : field.ball_qpos_adr + 7] = [0.5, 0.5, 0.5, 0.5]
    data.qvel[:] = 1.0
    field.place_ball(data, np.array([0.3, -0.2]))
    mujoco.mj_forward(model, data)
    position = field.ball_position(data)
    assert position.shape == (3,)
    np.testing.assert_allclose(position, [0.3, -0.2, field.ball_radius])
    np.testing.assert_allclose(data.xpos[ball], position)
    np.testing.assert_array_equal(data.xquat[ball], [1.0, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(data.qvel[field.ball_dof_adr : field.ball_dof_adr + 6], 0.0)


def test_planar_pose_is_the_torso_heading_for_any_orientation(model: mujoco.MjModel) -> None:
    """The yaw read from the root quaternion is the heading of the torso's x axis in MuJoCo's
    own rotation matrix, also for a tilted torso (every quaternion component non-zero)."""
    walker = W.AiboWalker(model, n_ticks=8)
    data = mujoco.MjData(model)
    adr = walker.root_qpos_adr
    rng = np.random.default_rng(3)
    for _ in range(5):
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)
        data.qpos[adr : adr + 7] = [0.4, -0.7, 0.2, *quat]
        mujoco.mj_forward(model, data)
        x_pos, y_pos, yaw = walker.planar_pose(data)
        rotation = data.xmat[walker.torso_body].reshape(3, 3)
        assert (x_pos, y_pos) == pytest.approx(data.xpos[walker.torso_body, :2])
        assert yaw == pytest.approx(np.arctan2(rotation[1, 0], rotation[0, 0]), abs=1e-9)


def test_torso_tilt_survives_rounding_beyond_unit_length(model: mujoco.MjModel) -> None:
    """A rotation matrix entry a rounding error beyond +-1 is upright (or upside down)."""
    walker = W.AiboWalker(model, n_ticks=8)
    data = mujoco.MjData(model)
    data.xmat[walker.torso_body, 8] = 1.0 + 1e-12
    assert walker.torso_tilt(data) == 0.0
    data.xmat[walker.torso_body, 8] = -1.0 - 1e-12
    assert walker.torso_tilt(data) == pytest.approx(np.pi)


def test_obstacles_stand_clear_inside_the_margin_and_the_first_between_robot_and_ball() -> None:
    from envs.arena import (
        BETWEEN_FRACTION_RANGE,
        OBSTACLE_CLEARANCE,
        WALL_MARGIN,
        draw_obstacle_positions,
    )

    half = 4.0
    robot, ball = np.array([-2.0, 1.0]), np.array([2.0, -1.5])  # 4.7 m apart: room between
    line = ball - robot
    free = []
    for seed in range(200):
        obstacles = draw_obstacle_positions(np.random.default_rng(seed), 3, half, robot, ball)
        assert obstacles.shape == (3, 2)
        for index, xy in enumerate(obstacles):
            others = [robot, ball, *np.delete(obstacles, index, axis=0)]
            assert min(np.linalg.norm(xy - p) for p in others) > OBSTACLE_CLEARANCE
        # The first near the robot-ball line, between them (scatter 0.1 m per axis).
        along = float(np.dot(obstacles[0] - robot, line) / np.dot(line, line))
        across = abs(float(np.cross(line, obstacles[0] - robot))) / float(np.linalg.norm(line))
        low, high = BETWEEN_FRACTION_RANGE
        assert low - 0.2 < along < high + 0.2 and across < 0.5
        free.extend(obstacles[1:])
    free_xy = np.array(free)
    assert np.abs(free_xy).max() <= half - WALL_MARGIN
    assert free_xy.max() > 2.0 and free_xy.min() < -2.0  # anywhere on the field


def test_a_field_too_small_for_an_obstacle_is_an_error() -> None:
    from envs.arena import draw_obstacle_positions

    with pytest.raises(RuntimeError, match=r"^no clear position for obstacle 0 on the field$"):
        draw_obstacle_positions(np.random.default_rng(0), 1, 0.5, np.zeros(2), np.array([0.2, 0.0]))
    assert draw_obstacle_positions(
        np.random.default_rng(0), 0, 0.5, np.zeros(2), np.ones(2)
    ).shape == (0, 2)


def test_the_ease_is_flat_outside_the_cycle_and_a_straight_arc_is_a_line() -> None:
    np.testing.assert_array_equal(W._smooth(np.array([-0.5, 0.0, 1.0, 1.5])), [0.0, 0.0, 1.0, 1.0])
    assert W._smooth(np.array([0.5]))[0] == pytest.approx(0.5)
    progress = np.array([0.0, 0.25, 1.0])
    straight = W.body_pose_along_arc(W.StepCommand(arc_length=0.08, yaw=0.0), progress)
    np.testing.assert_allclose(straight, [[0.0, 0.0, 0.0], [0.02, 0.0, 0.0], [0.08, 0.0, 0.0]])
    # A tiny turn is the straight line's limit.
    nearly = W.body_pose_along_arc(W.StepCommand(arc_length=0.08, yaw=1e-6), progress)
    np.testing.assert_allclose(nearly[:, :2], straight[:, :2], atol=1e-7)


def test_a_gait_cycle_ends_exactly_at_the_stand_so_cycles_chain() -> None:
    for command in W.calibrated_commands():
        plan = W.plan_step(command, 50)
        np.testing.assert_array_equal(plan[-1], W.STAND_ANGLES.ravel())
        assert not np.allclose(plan[1], W.STAND_ANGLES.ravel())  # moving just after the start


def test_a_walker_uses_the_commands_it_is_given(model: mujoco.MjModel) -> None:
    turn = W.StepCommand(arc_length=0.0, yaw=0.2)
    walker = W.AiboWalker(model, n_ticks=50, commands=(turn,))
    assert walker.step_targets.shape[0] == 1
    np.testing.assert_array_equal(walker.step_targets[0], W.plan_step(turn, 50))


def test_a_new_head_has_seen_nothing_and_holds_still(model: mujoco.MjModel) -> None:
    from envs.head import Head

    head = Head(model)
    assert head.tracker.gain == 1.0 and not head.locked
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    before = data.ctrl.copy()
    head.reaim(data)  # nothing seen yet: nothing to follow
    np.testing.assert_array_equal(data.ctrl, before)
