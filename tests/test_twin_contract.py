"""The twin follows the task contract: its kernel, its calibration and its rules of the task.

The ties that once broke silently: a compiled kernel holding a stale copy of
``aibo_common.spec``, a calibration measured on other commands, another camera or
another model, the task's rule restated in the kernel (every ending, the edge cases),
and a calibration passed in but not used.
"""

from __future__ import annotations

import ast
import dataclasses
import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import envs
from aibo_common import spec
from aibo_common.task import BallApproachTask
from envs.kinematic import kernel as K
from envs.kinematic import model as M
from envs.kinematic.env import AiboApproachBallKinematicEnv, AiboApproachBallKinematicV1Env
from envs.kinematic.simulator import TwinBatch
from envs.options import TaskOptions

ROOT = Path(__file__).resolve().parents[1]
VEC = {"vectorization_mode": "vector_entry_point"}
FIX = "python -m envs.kinematic.calibrate"


# -- the compiled kernel -------------------------------------------------------------------
def test_the_kernel_imports_nothing_of_the_project() -> None:
    """numba caches on kernel.py's own source: an imported constant would go stale."""
    tree = ast.parse((ROOT / "envs" / "kinematic" / "kernel.py").read_text())
    imported = {
        (node.module if isinstance(node, ast.ImportFrom) else alias.name).split(".")[0]
        for node in ast.walk(tree)
        if isinstance(node, (ast.Import, ast.ImportFrom))
        for alias in node.names
    }
    assert imported <= {"__future__", "math", "collections", "typing", "numba", "numpy"}


def _kernel_batch(n_commands: int) -> dict[str, np.ndarray]:
    """The kernel's arrays for one env at the origin with a still, zero gait."""
    return {
        "state": np.zeros((len(K.FLOAT_FIELDS), 1)),
        "ints": np.zeros((len(K.INT_FIELDS), 1), dtype=np.int64),
        "obstacles": np.zeros((1, 0, 2)),
        "noise": np.zeros((1, spec.MAX_EPISODE_STEPS, 4), dtype=np.float32),
        "bias": np.zeros((1, n_commands, 3)),
        "gait": np.zeros((n_commands * (n_commands + 1), K.GAIT_COLUMNS)),
    }


def test_the_kernel_takes_the_command_count_image_and_pan_limit_at_run_time() -> None:
    cal = M.load_calibration()
    base = {**M.calibration_parameters(cal), "n_commands": 4.0, "tracker_gain": 1.0,
            "pan_limit": spec.PAN_LIMIT}  # fmt: skip
    p = K.parameter_vector(base)
    a = _kernel_batch(4)
    schedule = M.head_schedule(cal, M.update_ticks(4), 50)
    rows, replay = np.zeros(1, dtype=np.int64), np.zeros((0, 3))

    def step(params: np.ndarray, action: int, gait: np.ndarray | None = None) -> int:
        return K.step_rows(a["state"], a["ints"], a["obstacles"], a["noise"], a["bias"], rows,
                           np.array([action]), replay, params, a["gait"] if gait is None else gait,
                           schedule)  # fmt: skip

    assert step(p, 4) == K.BAD_ACTION  # four commands: 4 is none of them
    assert step(p, 3) == 0
    assert step(p, 0, np.zeros((42, K.GAIT_COLUMNS))) == K.BAD_TABLES  # 6 x 7 rows, not 4 x 5
    # A ball 25 deg off the camera's axis: inside the 88-pixel-wide image, outside a 44-wide.
    camera = M.camera_pose(cal.geometry, np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1),
                           np.array([0.3]))  # fmt: skip
    x, y = 0.16 + 0.8 * np.cos(0.44), 0.8 * np.sin(0.44)
    wide = K.ball_pixels_of(p, camera.columns(), np.array([x]), np.array([y]), np.zeros((1, 0, 2)))
    narrow_p = K.parameter_vector({**base, "half_width_px": 22.0})
    narrow = K.ball_pixels_of(narrow_p, camera.columns(), np.array([x]), np.array([y]),
                              np.zeros((1, 0, 2)))  # fmt: skip
    assert wide[0][0] > 20 and narrow[0][0] == 0
    # The pan limit clips the tracker's target.
    for limit in (1.6, 0.3):
        q = K.aim(K.parameter_vector({**base, "pan_limit": limit}), 1.0, 0.2, -5.0, 0.0)
        assert q[0] == pytest.approx(limit)


def test_a_stale_kernel_cache_cannot_disagree_with_the_spec(tmp_path: Path) -> None:
    """The reproduced failure: compile with one spec, check another spec.py out, run again.

    Before, the cached kernel kept the first spec's command count and image size (it
    accepted action 5 of five commands and counted a ball outside the image); now both
    runs follow the spec they import.
    """
    copy = tmp_path / "repo"
    for package in ("aibo_common", "envs", "assets"):
        shutil.copytree(ROOT / package, copy / package,
                        ignore=shutil.ignore_patterns("__pycache__"))  # fmt: skip
    probe = textwrap.dedent(
        """
        import numpy as np
        from aibo_common import spec
        from envs.kinematic import kernel as K, model as M
        cal = M.load_calibration()
        p = K.parameter_vector({**M.calibration_parameters(cal), "n_commands": spec.N_COMMANDS,
                                "half_width_px": spec.CAMERA_WIDTH / 2,
                                "half_height_px": spec.CAMERA_HEIGHT / 2, "tracker_gain": 1.0,
                                "pan_limit": spec.PAN_LIMIT})
        n = spec.N_COMMANDS
        state, ints = np.zeros((len(K.FLOAT_FIELDS), 1)), np.zeros((len(K.INT_FIELDS), 1), dtype=np.int64)
        done = K.step_rows(state, ints, np.zeros((1, 0, 2)), np.zeros((1, 200, 4), dtype=np.float32),
                           np.zeros((1, n, 3)), np.zeros(1, dtype=np.int64), np.array([5]),
                           np.zeros((0, 3)), p, np.zeros((n * (n + 1), 12)),
                           M.head_schedule(cal, M.update_ticks(4), 50))
        cam = M.camera_pose(cal.geometry, *np.zeros((4, 1)), np.array([0.3])).columns()
        x, y = 0.16 + 0.8 * np.cos(0.75), 0.8 * np.sin(0.75)
        pixels = K.ball_pixels_of(p, cam, np.array([x]), np.array([y]), np.zeros((1, 0, 2)))[0][0]
        print(done, pixels)
        """
    )
    env = {**os.environ, "PYTHONPATH": str(copy)}

    def run() -> list[int]:
        done = subprocess.run([sys.executable, "-c", probe], cwd=copy, env=env,
                              capture_output=True, text=True, timeout=600)  # fmt: skip
        assert done.returncode == 0, done.stderr
        return [int(v) for v in done.stdout.split()]

    constants = copy / "envs" / "constants.py"  # a gait row for the sixth command
    text = constants.read_text()
    rows = text.replace(
        "[0.0, 0.0, -25.0],\n", "[0.0, 0.0, -25.0],\n        [-0.04, 0.0, 0.0],\n", 1
    )
    rows = rows.replace("[0.0, -20.95]]", "[0.0, -20.95], [-0.04, 0.0]]", 1)
    assert rows.count("-0.04") == 2
    constants.write_text(rows)
    spec_file = copy / "aibo_common" / "spec.py"
    shipped = spec_file.read_text()
    wider = shipped.replace('"right_turn")', '"right_turn", "back_step")', 1)
    wider = wider.replace("CAMERA_WIDTH: Final = 88", "CAMERA_WIDTH: Final = 176", 1)
    assert wider != shipped
    spec_file.write_text(wider)
    action_5_six_commands, pixels_wide = run()  # compiles and caches the kernel
    cache = copy / "envs" / "kinematic" / "__pycache__"
    cached = {path: path.stat().st_mtime_ns for path in cache.glob("kernel.*.nb[ic]")}
    assert any(path.name.startswith("kernel.step_rows") for path in cached)
    spec_file.write_text(shipped)  # "git checkout aibo_common/spec.py envs/constants.py"
    constants.write_text(text)
    action_5_five_commands, pixels_shipped = run()
    # The cached kernel ran (nothing recompiled), with the checked-out spec's values.
    assert {path: path.stat().st_mtime_ns for path in cache.glob("kernel.*.nb[ic]")} == cached
    assert action_5_six_commands == 0 and pixels_wide > 0  # 43 deg off-axis, a 176-wide image
    assert action_5_five_commands == K.BAD_ACTION and pixels_shipped == 0


# -- the calibration ----------------------------------------------------------------------
def test_the_shipped_calibration_was_measured_on_this_code() -> None:
    """A new command, camera or MJCF model fails here first: re-measure the twin."""
    measured = M.load_calibration().measured_on
    assert measured == M.MeasuredOn.current(), f"the shipped calibration is stale: run {FIX}"


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"command_names": (*spec.COMMAND_NAMES, "back_step")},
         r"the commands \('forward'.*'back_step'\), but aibo_common.spec.COMMAND_NAMES is \("),
        ({"camera_resolution": (176, 120)}, r"measured with a 176 x 120 camera, but .* is 88 x 60"),
        ({"model_digest": "0" * 64}, r"measured on another MuJoCo model \(digest 000000000000"),
    ],
    ids=["commands", "camera", "model"],
)  # fmt: skip
def test_a_calibration_measured_on_another_env_is_refused_naming_the_fix(
    change: dict[str, object], message: str
) -> None:
    cal = M.load_calibration()
    measured_on = dataclasses.replace(cal.measured_on, **change)
    commands = len(measured_on.command_names)  # the arrays must fit its own commands
    arrays = {name: np.zeros(shape) for name, shape in M.array_shapes(commands).items()}
    changed = commands != spec.N_COMMANDS
    cal = dataclasses.replace(cal, measured_on=measured_on, **(arrays if changed else {}))
    for make in (
        lambda: AiboApproachBallKinematicEnv(calibration=cal),
        lambda: gym.make_vec(envs.KINEMATIC_V1_ENV_ID, num_envs=2, calibration=cal, **VEC),
    ):
        with pytest.raises(M.CalibrationError, match=message) as refused:
            make()
        assert str(refused.value).endswith(f"re-measure the twin with {FIX}")


def test_the_twin_refuses_the_shipped_calibration_after_a_new_command_or_camera(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """What a sixth command or a 176 x 120 camera does to the twin until it is re-measured."""
    monkeypatch.setattr(spec, "COMMAND_NAMES", (*spec.COMMAND_NAMES, "back_step"))
    with pytest.raises(M.CalibrationError, match="back_step.*re-measure the twin with"):
        AiboApproachBallKinematicEnv()
    monkeypatch.undo()
    monkeypatch.setattr(spec, "CAMERA_WIDTH", 176)
    monkeypatch.setattr(spec, "CAMERA_HEIGHT", 120)
    with pytest.raises(M.CalibrationError, match="spec's camera is 176 x 120"):
        gym.make(envs.KINEMATIC_ENV_ID)


def _shipped_json() -> dict:
    return json.loads((ROOT / "envs" / "kinematic" / M.CALIBRATION_FILE).read_text())


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d.update(version=1), r"version must be 2, got 1 \(format 1 does not record"),
        (lambda d: d.pop("measured_on"), r"'measured_on' must be a dict with the keys"),
        (lambda d: d.update(pair_mean=d["pair_mean"][:4]),
         r"'pair_mean' must have the shape \(5, 5, 3\) of its 5 commands, got \(4, 5, 3\)"),
        (lambda d: d.update(gait_cov=[[0.0] * 3] * 5),
         r"'gait_cov' must have the shape \(5, 3, 3\) of its 5 commands, got \(5, 3\)"),
        (lambda d: d["measured_on"].update(command_names=d["measured_on"]["command_names"][:4]),
         r"'gait_mean' must have the shape \(4, 3\) of its 4 commands, got \(5, 3\)"),
        (lambda d: d.update(kick_speed=float("nan")), r"'kick_speed' must be a finite number"),
        (lambda d: d.update(pixel_scale=True), r"'pixel_scale' must be a finite number, got True"),
        (lambda d: d["geometry"].update(focal="80"), r"'geometry.focal' must be a finite number"),
        (lambda d: d["pan"].pop("sag"), r"'pan' must be a dict with the keys"),
        (lambda d: d.update(gait_mean="many"), r"'gait_mean' is not an array"),
        (lambda d: d["measured_on"].update(camera_resolution=[88]), r"'measured_on' must hold"),
        (lambda d: d.update(kick_decay=10**400), r"'kick_decay' must be a finite number, got "
         r"an integer beyond 1e308"),
        (lambda d: d.update(meta=[1]), r"'meta' must be a dict, got \[1\]"),
    ],
    ids=["version-1", "no-measured_on", "pair-rows", "cov-dims", "commands", "nan", "bool",
         "string", "servo-key", "not-array", "resolution", "huge", "meta"],
)  # fmt: skip
def test_a_malformed_calibration_file_is_refused_at_load(
    tmp_path: Path, edit: object, message: str
) -> None:
    data = _shipped_json()
    edit(data)  # type: ignore[operator]
    path = tmp_path / "cal.json"
    path.write_text(json.dumps(data))
    with pytest.raises(M.CalibrationError, match=message) as refused:
        M.load_calibration(path)
    assert str(refused.value).startswith(f"{path}: calibration ")
    assert "\n" not in str(refused.value)


def test_the_shipped_file_round_trips_and_keeps_its_numbers() -> None:
    data = _shipped_json()
    cal = M.calibration_from_json(data)
    assert json.loads(json.dumps(cal.to_json())) == data  # written back as read, every number
    assert data["version"] == M.CALIBRATION_VERSION == 2


def test_a_non_default_calibration_is_used() -> None:
    shipped = M.load_calibration()
    # Twice the pixel count, and a forward step 5 cm longer on average.
    gait_mean = shipped.gait_mean.copy()
    gait_mean[spec.FORWARD, 0] += 0.05
    other = dataclasses.replace(
        shipped, pixel_scale=2 * shipped.pixel_scale, pixel_offset=2 * shipped.pixel_offset,
        gait_mean=gait_mean,
    )  # fmt: skip
    default, changed = (
        AiboApproachBallKinematicEnv(),
        AiboApproachBallKinematicEnv(calibration=other),
    )
    assert changed.batch.cal is other
    ball = {"ball_xy": (1.0, 0.1)}
    _, seen = default.reset(seed=4, options=ball)
    _, seen_other = changed.reset(seed=4, options=ball)
    assert seen_other["ball_pixels"] == pytest.approx(2 * seen["ball_pixels"], abs=1)
    _, _, _, _, moved = default.step(spec.FORWARD)
    _, _, _, _, moved_other = changed.step(spec.FORWARD)
    assert moved_other["x"] - moved["x"] == pytest.approx(0.05, abs=1e-9)  # the same noise


# -- the rules of the task ----------------------------------------------------------------
GOAL = TaskOptions().task().goal_ball_pixels
EDGE_CASES = [
    (GOAL, False),  # exactly the goal size
    (GOAL, True),  # the goal on the step that falls
    (GOAL - 1, True),  # a fall without the goal
    (GOAL - 1, False),  # just below the goal
    (spec.CAMERA_PIXELS, False),  # the whole image
    (0, False),  # the ball not seen
]


@pytest.mark.parametrize("version", [0, 1])
@pytest.mark.parametrize("ending", spec.EPISODE_ENDINGS)
@pytest.mark.parametrize(("pixels", "fell"), EDGE_CASES)
def test_the_kernel_applies_the_tasks_rule_to_the_edge_cases(
    ending: str, version: int, pixels: int, fell: bool
) -> None:
    """Reward terms, termination and success, through the task and through the kernel."""
    options = TaskOptions(episode_ending=ending, gamma=0.9)  # type: ignore[arg-type]
    batch = TwinBatch(1, options, goal_fall_succeeds=version == 0)
    task: BallApproachTask = batch.task
    state, ints = np.zeros((len(K.FLOAT_FIELDS), 1)), np.zeros((len(K.INT_FIELDS), 1), np.int64)
    ints[K.PIXELS, 0], ints[K.COMMANDS, 0], ints[K.TO_SUCCESS, 0] = pixels, 7, -1
    K.finish(batch._params, state, ints, 0, fell)
    outcome = task.step_reward(pixels, task.goal_reached(pixels), fell)
    terms = (state[K.REWARD_BALL_SIZE, 0], state[K.REWARD_TERMINAL_BONUS, 0])
    assert terms == pytest.approx(tuple(outcome.terms.values()), rel=1e-15, abs=0.0)
    assert bool(ints[K.TERMINATED, 0]) == outcome.terminated
    assert bool(ints[K.FELL, 0]) == fell
    success = ints[K.TO_SUCCESS, 0] == 7
    if version == 0 and pixels >= GOAL and fell:
        assert success and not outcome.success  # v0's one documented deviation
    else:
        assert success == outcome.success  # v1: the MuJoCo env's rule
    assert ints[K.TO_SUCCESS, 0] in (-1, 7)


def test_a_goal_step_that_falls_is_a_success_in_v0_only() -> None:
    """A real step: the robot slides onto the wall (a fall) with the ball ahead at the goal."""
    outcomes = {}
    for env in (AiboApproachBallKinematicEnv(goal_ball_pixels=200),
                AiboApproachBallKinematicV1Env(goal_ball_pixels=200)):  # fmt: skip
        _, info = env.reset(seed=0, options={"ball_xy": (0.6, 3.93)})  # out of sight
        assert not info["is_success"] and info["ball_pixels"] == 0
        env.batch.y[:] = 3.86  # beside the wall, the ball 0.6 m ahead
        env.batch.step(np.array([spec.FORWARD]), displacement=np.array([[0.1, 0.07, 0.0]]))
        outcomes[type(env).__name__] = env.batch.outcome(0)
    (_, r0, term0, v0), (_, r1, term1, v1) = outcomes.values()
    assert v0["fell"] and v1["fell"] and term0 and term1 and r0 == r1
    assert v0["ball_pixels"] == v1["ball_pixels"] >= 200
    assert (v0["is_success"], v0["commands_to_success"]) == (True, 1)
    assert (v1["is_success"], v1["commands_to_success"]) == (False, -1)
    assert not BallApproachTask(200).step_reward(v1["ball_pixels"], True, True).success


def test_v1_plays_v0s_episodes_step_for_step() -> None:
    """Obstacles, falls and kicks: the same observations, rewards, endings and info."""
    kwargs = {"num_obstacles": 3, "ball_distance_range": (0.5, 1.5), **VEC}
    v0 = gym.make_vec(envs.KINEMATIC_ENV_ID, num_envs=64, **kwargs)
    v1 = gym.make_vec(envs.KINEMATIC_V1_ENV_ID, num_envs=64, **kwargs)
    assert type(v1.unwrapped).goal_fall_succeeds is False
    obs0, _ = v0.reset(seed=3)
    obs1, _ = v1.reset(seed=3)
    rng = np.random.default_rng(0)
    ended = 0
    for _ in range(150):
        actions = rng.integers(spec.N_COMMANDS, size=64)
        obs0, r0, te0, tr0, i0 = v0.step(actions)
        obs1, r1, te1, tr1, i1 = v1.step(actions)
        np.testing.assert_array_equal(obs0, obs1)
        np.testing.assert_array_equal(r0, r1)
        assert np.array_equal(te0, te1) and np.array_equal(tr0, tr1)
        for key in i0:
            np.testing.assert_array_equal(i0[key], i1[key])
        ended += int(te0.sum())
    assert ended > 20
