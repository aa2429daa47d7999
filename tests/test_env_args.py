"""Constructor arguments that change the episode: dynamics, start ranges, tracker, model file."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import mujoco
import numpy as np
import pytest

from aibo_common import spec
from assets import ROBOT_XML, SCENE_XML, asset_path
from envs import AiboApproachBallEnv
from envs import constants as C
from envs.camera import HeadTracker

FAR_BALL = {"ball_xy": (-3.0, 0.0)}


# -- domain randomisation ------------------------------------------------------------------
def dynamics(env: AiboApproachBallEnv) -> dict[str, np.ndarray]:
    """The randomised parameters: foot friction, torso mass and inertia, leg servo gains."""
    model = env.model
    feet = [model.geom(name).id for name in C.FOOT_GEOMS]
    torso, legs = env.walker.torso_body, env.walker.leg_ctrl
    return {
        "friction": model.geom_friction[feet, 0].copy(),
        "mass": np.array([model.body_mass[torso]]),
        "inertia": model.body_inertia[torso].copy(),
        "gain": model.actuator_gainprm[legs, 0].copy(),
        "bias": model.actuator_biasprm[legs, 1].copy(),
    }


@pytest.fixture(scope="module")
def nominal() -> dict[str, np.ndarray]:
    """The parameters as the shipped model has them."""
    return dynamics(AiboApproachBallEnv())


def test_randomised_dynamics_are_drawn_within_their_ranges(nominal: dict) -> None:
    env = AiboApproachBallEnv(randomize_dynamics=True)
    draws = []
    for seed in range(6):
        env.reset(seed=seed)
        drawn = dynamics(env)
        draws.append(drawn)
        friction = drawn["friction"]
        assert np.all(friction == friction[0])  # one friction for the four feet
        assert C.FOOT_FRICTION_RANGE[0] <= friction[0] <= C.FOOT_FRICTION_RANGE[1]
        mass_scale = drawn["mass"][0] / nominal["mass"][0]
        assert C.TORSO_MASS_SCALE_RANGE[0] <= mass_scale <= C.TORSO_MASS_SCALE_RANGE[1]
        np.testing.assert_allclose(drawn["inertia"], mass_scale * nominal["inertia"])
        gain_scale = drawn["gain"] / nominal["gain"]
        low, high = C.SERVO_GAIN_SCALE_RANGE
        assert np.all((gain_scale >= low) & (gain_scale <= high))
        assert np.unique(gain_scale).size == len(C.LEG_JOINT_NAMES)  # one draw per joint
        np.testing.assert_allclose(drawn["bias"], -drawn["gain"])  # still position servos
        for key in nominal:
            assert not np.allclose(drawn[key], nominal[key]), key
    for key in nominal:  # different seeds, different dynamics
        assert len({draw[key].tobytes() for draw in draws}) == len(draws), key


def test_randomised_dynamics_depend_on_the_seed_alone(nominal: dict) -> None:
    # Each reset restores the nominal model before drawing: no drift across resets.
    fresh = AiboApproachBallEnv(randomize_dynamics=True)
    fresh.reset(seed=5)
    used = AiboApproachBallEnv(randomize_dynamics=True)
    for seed in range(10):
        used.reset(seed=seed)
    used.reset(seed=5)
    for key, value in dynamics(fresh).items():
        np.testing.assert_array_equal(dynamics(used)[key], value, err_msg=key)


def test_without_randomisation_the_model_stays_nominal(nominal: dict) -> None:
    env = AiboApproachBallEnv()
    for seed in range(3):
        env.reset(seed=seed)
        env.step(spec.FORWARD)
        for key, value in dynamics(env).items():
            np.testing.assert_array_equal(value, nominal[key], err_msg=key)
    shipped = mujoco.MjModel.from_xml_path(str(asset_path(SCENE_XML)))
    np.testing.assert_array_equal(env.model.body_mass, shipped.body_mass)
    np.testing.assert_array_equal(env.model.geom_friction, shipped.geom_friction)


def test_randomised_dynamics_change_the_walk() -> None:
    def walk(randomize: bool) -> list[tuple[float, float, float]]:
        env = AiboApproachBallEnv(randomize_dynamics=randomize)
        env.reset(seed=2, options=FAR_BALL)
        poses = []
        for command in (spec.FORWARD, spec.LEFT_TURN, spec.FORWARD):
            info = env.step(command)[4]
            poses.append((info["x"], info["y"], info["yaw"]))
        return poses

    plain, randomised = np.array(walk(False)), np.array(walk(True))
    assert np.abs(plain - randomised).max() > 1e-3  # another robot, another walk
    np.testing.assert_array_equal(randomised, walk(True))  # but the same for the same seed


# -- where the ball starts -----------------------------------------------------------------
def test_start_ranges_place_the_ball() -> None:
    env = AiboApproachBallEnv(ball_distance_range=(1.5, 1.5), ball_bearing_range=(0.3, 0.3))
    for seed in range(3):
        _, info = env.reset(seed=seed)
        # Measured from the torso after the 0.1 s settle (which moves it by millimetres).
        assert info["ball_distance"] == pytest.approx(1.5, abs=0.01)
        assert info["ball_bearing"] == pytest.approx(0.3, abs=0.01)
    ranged = AiboApproachBallEnv(ball_distance_range=(1.0, 2.0), ball_bearing_range=(-0.5, 0.5))
    starts = np.array(
        [[info["ball_distance"], info["ball_bearing"]] for info in
         (ranged.reset(seed=seed)[1] for seed in range(20))]
    )  # fmt: skip
    assert np.all((starts[:, 0] > 1.0 - 0.01) & (starts[:, 0] < 2.0 + 0.01))
    assert np.all(np.abs(starts[:, 1]) < 0.5 + 0.01)
    assert np.ptp(starts[:, 0]) > 0.5 and np.ptp(starts[:, 1]) > 0.5  # spread over the range
    default = AiboApproachBallEnv()
    bearings = [default.reset(seed=seed)[1]["ball_bearing"] for seed in range(20)]
    assert max(np.abs(bearings)) > 2.0  # any bearing by default: behind the robot too


# -- the head tracker's gain ---------------------------------------------------------------
def test_tracker_gain_corrects_that_fraction_of_the_offset() -> None:
    tracker = HeadTracker(0.5)
    pan, tilt = tracker.targets(0.2, -0.1, 0.3, 0.1)
    assert pan == pytest.approx(0.3 - 0.5 * math.atan(0.2), abs=1e-15)
    assert tilt == pytest.approx(0.1 + 0.5 * math.atan(0.1), abs=1e-15)
    assert HeadTracker().targets(0.2, 0.0, 0.0, 0.0)[0] == pytest.approx(-math.atan(0.2))


def test_a_low_tracker_gain_makes_the_head_lag() -> None:
    options = {"ball_xy": (1.2 * math.cos(0.4), 1.2 * math.sin(0.4))}
    pans = {}
    for gain in (0.1, 0.25, 0.5):
        env = AiboApproachBallEnv(tracker_gain=gain)
        assert env.head.tracker.gain == gain
        _, info = env.reset(seed=0, options=options)
        pans[gain] = info["head_pan"]
    bearing = info["ball_bearing"]
    assert pans[0.1] < pans[0.25] < pans[0.5]
    assert pans[0.1] < 0.4 * bearing and pans[0.5] > 0.8 * bearing


# -- the model file ------------------------------------------------------------------------
@pytest.fixture
def big_ball_scene(tmp_path: Path) -> Path:
    """A copy of the shipped scene, in ``tmp_path / "custom"``, with a 6 cm ball."""
    folder = tmp_path / "custom"
    folder.mkdir()
    for name in (SCENE_XML, ROBOT_XML):
        shutil.copy(asset_path(name), folder / name)
    scene = folder / SCENE_XML
    text = scene.read_text()
    old = 'name="ball" type="sphere" size="0.04"'
    assert text.count(old) == 1
    scene.write_text(text.replace(old, 'name="ball" type="sphere" size="0.06"'))
    return scene


def test_xml_file_as_a_shipped_name_an_absolute_and_a_relative_path(
    big_ball_scene: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    shipped = AiboApproachBallEnv(xml_file=SCENE_XML)
    assert shipped.field.ball_radius == 0.04
    assert AiboApproachBallEnv(xml_file=asset_path(SCENE_XML)).model.nbody == shipped.model.nbody
    absolute = AiboApproachBallEnv(xml_file=big_ball_scene)
    assert absolute.field.ball_radius == absolute.head.camera.ball_radius == 0.06
    monkeypatch.chdir(big_ball_scene.parents[1])
    relative = AiboApproachBallEnv(xml_file=f"custom/{SCENE_XML}")
    assert relative.field.ball_radius == 0.06
    # The bigger ball fills more pixels from the same start.
    options = {"ball_xy": (0.8, 0.0)}
    big = relative.reset(seed=0, options=options)[0][1]
    small = shipped.reset(seed=0, options=options)[0][1]
    assert big == pytest.approx(small * (0.06 / 0.04) ** 2, rel=0.15)


@pytest.mark.parametrize("name", ["nope.xml", "missing/scene.xml"])
def test_xml_file_that_does_not_exist_is_named(name: str) -> None:
    with pytest.raises(FileNotFoundError, match=rf"xml_file '{name}' is no file"):
        AiboApproachBallEnv(xml_file=name)


def test_a_bare_name_is_a_shipped_model_else_a_file_here(
    big_ball_scene: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    with pytest.raises(FileNotFoundError) as caught:
        AiboApproachBallEnv(xml_file="nope.xml")
    # The message says what was looked for among the shipped models too.
    assert str(caught.value).startswith(
        "xml_file 'nope.xml' is no file; no model file 'nope.xml' in "
    )
    assert str(caught.value).endswith("; shipped: ['aibo.xml', 'scene.xml']")
    with pytest.raises(
        FileNotFoundError, match=r"^xml_file 'missing/scene.xml' is no file \(an MJCF scene\)$"
    ):
        AiboApproachBallEnv(xml_file="missing/scene.xml")
    (big_ball_scene.parent / "big.xml").write_text(big_ball_scene.read_text())
    monkeypatch.chdir(big_ball_scene.parent)
    assert AiboApproachBallEnv(xml_file="big.xml").field.ball_radius == 0.06  # a file here


def test_randomisation_scales_the_torso_of_any_model_and_touches_no_other_body(
    tmp_path: Path,
) -> None:
    # A model whose torso is not 1 kg (the shipped one is): the draw scales its own mass.
    for name in (SCENE_XML, ROBOT_XML):
        shutil.copy(asset_path(name), tmp_path / name)
    robot = tmp_path / ROBOT_XML
    old = '<inertial pos="0 0 0" mass="1.0" diaginertia="0.00121 0.00354 0.00368"/>'
    assert robot.read_text().count(old) == 1
    robot.write_text(robot.read_text().replace(old, old.replace('mass="1.0"', 'mass="1.3"')))
    plain = AiboApproachBallEnv(xml_file=tmp_path / SCENE_XML)
    env = AiboApproachBallEnv(xml_file=tmp_path / SCENE_XML, randomize_dynamics=True)
    torso = env.walker.torso_body
    assert plain.model.body_mass[torso] == pytest.approx(1.3)
    others = np.arange(env.model.nbody) != torso
    for seed in range(3):
        env.reset(seed=seed)
        scale = env.model.body_mass[torso] / 1.3
        assert C.TORSO_MASS_SCALE_RANGE[0] <= scale <= C.TORSO_MASS_SCALE_RANGE[1]
        np.testing.assert_array_equal(env.model.body_mass[others], plain.model.body_mass[others])
        np.testing.assert_array_equal(
            env.model.body_inertia[others], plain.model.body_inertia[others]
        )
