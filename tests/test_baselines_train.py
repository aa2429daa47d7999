"""Tests of baselines.train, baselines.sb3.wrappers and the RL Zoo config: tiny real runs."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import envs
from aibo_common.spec import CAMERA_PIXELS, DEFAULT_GAMMA, N_COMMANDS, PAN_LIMIT
from aibo_common.task import DEFAULT_GOAL_BALL_PIXELS
from baselines.agents import AGENTS
from baselines.harness.contract import CURVE_FIELDS
from baselines.sb3 import training as train_module
from baselines.sb3.algos import ALGOS, default_conf_file
from baselines.sb3.hyperparams import load_hyperparams
from baselines.sb3.policy import load_policy
from baselines.sb3.wrappers import ScaleObservation, ScaleReward, scale_observation
from baselines.train import main

REPO = Path(__file__).resolve().parents[1]


def run_cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, *args],
        capture_output=True,
        text=True,
        cwd=cwd or REPO,
        timeout=300,
        check=False,
    )


def read_rows(path: Path) -> list[dict[str, str]]:
    with path.open() as stream:
        return list(csv.DictReader(stream))


def read_monitor(path: Path) -> list[dict[str, str]]:
    with path.open() as stream:
        assert stream.readline().startswith("#")
        return list(csv.DictReader(stream))


# --- observation scaling ---------------------------------------------------------------


def test_scale_observation_maps_bounds_and_log_size() -> None:
    scaled = scale_observation(np.array([[-1.6, 0.0], [0.8, 5280.0], [1.6, math.e - 1]]))
    np.testing.assert_allclose(scaled[:, 0], [-1.0, 0.5, 1.0], atol=1e-6)
    np.testing.assert_allclose(scaled[:, 1], [0.0, 1.0, 1.0 / math.log1p(5280)], atol=1e-6)
    assert scaled.dtype == np.float32
    assert scale_observation([0.0, 40.0]).shape == (2,)


class _OtherCameraEnv(gym.Env[np.ndarray, int]):
    """An env with the task's observation but a camera of 100 x 100 pixels."""

    def __init__(self) -> None:
        self.observation_space = gym.spaces.Box(
            low=np.array([-PAN_LIMIT, 0.0], dtype=np.float32),
            high=np.array([PAN_LIMIT, 10_000.0], dtype=np.float32),
        )
        self.action_space = gym.spaces.Discrete(N_COMMANDS)


def test_wrapper_scales_by_the_env_observation_bounds() -> None:
    """Another camera resolution: the wrapper's scale follows the env's bounds, no clipping."""
    wrapper = ScaleObservation(_OtherCameraEnv())
    scaled = wrapper.observation(np.array([PAN_LIMIT / 2, 10_000.0], dtype=np.float32))
    np.testing.assert_allclose(scaled, [0.5, 1.0], atol=1e-6)
    below = wrapper.observation(np.array([0.0, float(CAMERA_PIXELS)], dtype=np.float32))
    assert below[1] == pytest.approx(math.log1p(CAMERA_PIXELS) / math.log1p(10_000), abs=1e-6)
    assert below[1] < 1.0
    shipped = ScaleObservation(gym.make(envs.ENV_ID))
    try:
        # Exactly the task's bounds (not their float32 roundings): the wrapper used in
        # training and scale_observation used in evaluation agree bit for bit.
        assert shipped.high.tolist() == [PAN_LIMIT, CAMERA_PIXELS]
        raw = np.array([[0.7, 1234.0], [-1.3, 17.0]], dtype=np.float32)
        for row in raw:
            assert shipped.observation(row).tobytes() == scale_observation(row).tobytes()
    finally:
        shipped.close()


def test_scale_observation_rejects_wrong_shape() -> None:
    with pytest.raises(ValueError, match="shape"):
        scale_observation(np.zeros(3))


def test_wrapper_observations_lie_in_its_space() -> None:
    env = ScaleObservation(gym.make(envs.ENV_ID))
    try:
        observation, _ = env.reset(seed=3)
        assert env.observation_space.contains(observation)
        for command in (0, 3, 3):
            observation, *_ = env.step(command)
            assert env.observation_space.contains(observation)
    finally:
        env.close()


@pytest.mark.parametrize("env_id", [envs.ENV_ID, envs.KINEMATIC_ENV_ID])
def test_scale_reward_pays_one_at_the_goal_and_d_over_n_g_before(env_id: str) -> None:
    """In units of the goal value G = (d* / N) / (1 - gamma): the goal step pays 1."""
    from envs.scripted import greedy_policy

    goal_value = (DEFAULT_GOAL_BALL_PIXELS / CAMERA_PIXELS) / (1 - DEFAULT_GAMMA)
    env = ScaleReward(gym.make(env_id))
    assert env.scale == pytest.approx(1 / goal_value, rel=1e-12)
    observation, _ = env.reset(seed=5)
    seen = 0
    for _ in range(200):
        observation, reward, terminated, truncated, info = env.step(greedy_policy(observation))
        raw = info["reward_ball_size"] + info["reward_terminal_bonus"]  # the env's reward
        assert reward == pytest.approx(raw / goal_value, rel=1e-6, abs=1e-9)  # twin: float32
        seen += info["ball_pixels"] > 0
        if terminated or truncated:
            break
    assert info["is_success"] and terminated and reward == pytest.approx(1.0)
    assert seen > 5  # steps with a ball-size term, not just the goal step
    env.close()


def test_scale_reward_errors() -> None:
    with pytest.raises(ValueError, match=r"^scale must be in \(0, inf\), got -1$"):
        ScaleReward(gym.make(envs.ENV_ID), scale=-1)
    with pytest.raises(ValueError, match=r"^scale must be in \(0, inf\), got 0$"):
        ScaleReward(gym.make(envs.ENV_ID), scale=0)
    with pytest.raises(ValueError, match=r"^scale must be a finite number in \(0, inf\), got nan$"):
        ScaleReward(gym.make(envs.ENV_ID), scale=float("nan"))
    with pytest.raises(TypeError, match=r"^scale must be a number, got True"):
        ScaleReward(gym.make(envs.ENV_ID), scale=True)
    with pytest.raises(ValueError, match="needs an env with a BallApproachTask"):
        ScaleReward(gym.make("CartPole-v1"))
    assert ScaleReward(gym.make(envs.ENV_ID), scale=0.5).reward(3.0) == 1.5


def test_env_wrapper_factory_reads_the_rl_zoo_forms() -> None:
    factory = train_module.env_wrapper_factory
    assert factory(None) is None and factory([]) is None
    one = factory("baselines.sb3.wrappers.ScaleObservation")
    assert one is not None and isinstance(one(gym.make(envs.ENV_ID)), ScaleObservation)
    both = factory(["baselines.sb3.wrappers.ScaleObservation",
                    {"baselines.sb3.wrappers.ScaleReward": {"scale": 0.25}}])  # fmt: skip
    assert both is not None
    wrapped = both(gym.make(envs.ENV_ID))
    assert isinstance(wrapped, ScaleReward) and wrapped.scale == 0.25  # the last is outermost
    assert isinstance(wrapped.env, ScaleObservation)
    bare = factory([{"baselines.sb3.wrappers.ScaleReward": None}])
    assert bare is not None and isinstance(bare(gym.make(envs.ENV_ID)), ScaleReward)
    for bad in (
        3,
        ["baselines.sb3.wrappers.ScaleObservation", 3],
        [{"a.B": 1}],
        [{"a.B": {}, "c.D": {}}],
    ):
        with pytest.raises(ValueError, match="env_wrapper entries are dotted class paths"):
            factory(bad)


# --- hyperparameters -------------------------------------------------------------------


@pytest.mark.parametrize("algo", sorted(ALGOS))
def test_shipped_hyperparams_are_zoo_format_with_env_gamma(algo: str) -> None:
    params = load_hyperparams(algo, envs.ENV_ID)
    mode = params.get("env_kwargs", {}).get("observation_mode", "state")
    if mode == "state":  # [theta, d] is scaled by the wrapper; images by SB3 itself
        wrappers = params["env_wrapper"]
        wrappers = wrappers if isinstance(wrappers, list) else [wrappers]
        if wrappers[0] == "envs.memory.MemoryObservation":  # the memory, then its scaling
            wrappers = wrappers[1:]
        assert wrappers[0] == "baselines.sb3.wrappers.ScaleObservation"
    else:
        assert "env_wrapper" not in params and params["policy"] == "CnnPolicy"
    assert params["n_timesteps"] > 0
    assert params["gamma"] == DEFAULT_GAMMA  # the env's absorbing discount
    assert "is_success" in params["monitor_kwargs"]["info_keywords"]
    assert "# How chosen:" in default_conf_file(algo).read_text()  # each file says how


def test_every_algo_is_a_comparison_agent() -> None:
    """One ALGOS entry plus one YAML file make an agent, its budget from the YAML."""
    for algo in ALGOS:
        agent = AGENTS[algo]
        assert agent.kind == "sb3" and agent.label == ALGOS[algo].label
        assert agent.default_budget == load_hyperparams(algo, envs.ENV_ID)["n_timesteps"]


def test_load_hyperparams_errors(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="not found"):
        load_hyperparams("ppo", envs.ENV_ID, tmp_path / "missing.yml")
    other = tmp_path / "other.yml"
    other.write_text("CartPole-v1:\n  n_timesteps: 10\n")
    with pytest.raises(KeyError, match="no hyperparameters for 'AiboApproachBall-v0'"):
        load_hyperparams("ppo", envs.ENV_ID, other)
    normalized = tmp_path / "normalized.yml"
    normalized.write_text("AiboApproachBall-v0:\n  n_timesteps: 10\n  normalize: true\n")
    with pytest.raises(ValueError, match="normalize"):
        load_hyperparams("ppo", envs.ENV_ID, normalized)


# --- bad command lines -----------------------------------------------------------------


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["--algo", "sac"],
            f"unknown algo 'sac'; choose from {sorted(ALGOS)}",
        ),
        (["--timesteps", "-5"], "timesteps must be >= 0 env steps, got -5"),
        (["--timesteps", "0"], "timesteps=0 trains nothing; it needs pre-training"),
        (
            ["--pretrain-steps", "100"],
            "pretrain_steps=100 needs pretrain_env (e.g. AiboApproachBallKinematic-v0)",
        ),
        (
            ["--pretrain-env", "AiboApproachBallKinematic-v0"],
            "pretrain_env='AiboApproachBallKinematic-v0' needs pretrain_steps > 0",
        ),
        (
            ["--pretrain-env", "Nope-v0", "--pretrain-steps", "100"],
            "pretrain_env 'Nope-v0' is not a registered env",
        ),
        (
            ["--pretrain-env", "AiboApproachBall-v0", "--pretrain-steps", "100"],
            "pretrain_env must differ from the env trained on next",
        ),
        (["--pretrain-steps", "-1"], "pretrain_steps must be an integer >= 0, got -1"),
        (["--conf-file", "/nonexistent/ppo.yml"], "hyperparameter file not found"),
        (["--seed", str(2_000_000)], "held-out evaluation seeds"),
        (["--eval-episodes", "0"], "eval_episodes must be >= 1"),
    ],
)
def test_bad_arguments_exit_with_clear_errors(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main([*argv, "--output-dir", str(tmp_path)])
    assert exit_info.value.code == 2
    assert message in capsys.readouterr().err
    assert not any(tmp_path.iterdir())  # nothing was started


# --- tiny real runs through the command line -------------------------------------------


def test_dqn_cli_run_writes_model_curve_monitor_and_tensorboard(tmp_path: Path) -> None:
    completed = run_cli(
        "-m", "baselines.train", "--algo", "dqn", "--timesteps", "300", "--seed", "3",
        "--output-dir", str(tmp_path), "--eval-freq", "150", "--eval-episodes", "1",
        "--final-eval-episodes", "2",
    )  # fmt: skip
    assert completed.returncode == 0, completed.stderr
    run_dir = tmp_path / "AiboApproachBall-v0__dqn__3"
    assert (run_dir / "model.zip").stat().st_size > 0
    assert "AiboApproachBall-v0__dqn__3] final" in completed.stdout

    curve = read_rows(run_dir / "learning_curve.csv")
    assert tuple(curve[0]) == CURVE_FIELDS
    steps = [int(row["env_steps"]) for row in curve]
    # Start, first rollout boundary after 150 steps (train_freq 4), and the end.
    assert steps == [0, 152, 300]
    assert all(0.0 <= float(row["success_rate"]) <= 1.0 for row in curve)

    monitor = read_monitor(run_dir / "monitor" / "0.monitor.csv")
    assert monitor, "no training episode finished"
    assert {"r", "l", "is_success", "commands_to_success"} <= set(monitor[0])
    assert sum(int(row["l"]) for row in monitor) <= 300

    assert list((run_dir / "tb").rglob("events.out.tfevents.*"))
    info = json.loads((run_dir / "run.json").read_text())
    assert info["env_steps"] == 300
    assert info["final_evaluation"]["episodes"] == 2.0
    assert info["hyperparams"]["learning_rate"] == 1e-4

    policy = load_policy(run_dir)
    command = policy(np.array([0.3, 120.0], dtype=np.float32))
    assert isinstance(command, int)
    assert 0 <= command < N_COMMANDS


@pytest.mark.parametrize("algo", ["a2c", "qrdqn"])
@pytest.mark.slow
def test_new_algos_train_briefly_and_load(algo: str, tmp_path: Path) -> None:
    completed = run_cli(
        "-m", "baselines.train", "--algo", algo, "--timesteps", "256", "--seed", "1",
        "--output-dir", str(tmp_path), "--eval-freq", "128", "--eval-episodes", "1",
        "--final-eval-episodes", "1", "--no-tensorboard", "--verbose", "0",
    )  # fmt: skip
    assert completed.returncode == 0, completed.stderr[-3000:]
    run_dir = tmp_path / f"AiboApproachBall-v0__{algo}__1"
    info = json.loads((run_dir / "run.json").read_text())
    assert info["args"]["algo"] == algo and info["env_steps"] >= 256
    assert info["hyperparams"]["gamma"] == DEFAULT_GAMMA
    rows = read_rows(run_dir / "learning_curve.csv")
    assert int(rows[0]["env_steps"]) == 0 and int(rows[-1]["env_steps"]) == info["env_steps"]
    policy = load_policy(run_dir)
    assert 0 <= policy(np.array([0.3, 120.0], dtype=np.float32)) < N_COMMANDS


def test_help_lists_the_config_fields() -> None:
    completed = run_cli("-m", "baselines.train", "--help")
    assert completed.returncode == 0
    for option in ("--algo", "--timesteps", "--eval-freq", "--no-tensorboard"):
        assert option in completed.stdout
    assert "Held-out episodes per periodic evaluation" in completed.stdout


def _tiny_ppo(tmp_path: Path, name: str) -> Path:
    completed = run_cli(
        "-m", "baselines.train", "--algo", "ppo", "--timesteps", "512", "--seed", "7",
        "--output-dir", str(tmp_path / name), "--eval-freq", "256", "--eval-episodes", "2",
        "--final-eval-episodes", "0", "--no-tensorboard", "--verbose", "0",
    )  # fmt: skip
    assert completed.returncode == 0, completed.stderr
    return tmp_path / name / "AiboApproachBall-v0__ppo__7"


@pytest.mark.slow
def test_ppo_same_seed_same_run(tmp_path: Path) -> None:
    first, second = _tiny_ppo(tmp_path, "a"), _tiny_ppo(tmp_path, "b")
    curves = [read_rows(run / "learning_curve.csv") for run in (first, second)]
    for rows in curves:
        for row in rows:
            del row["wall_time_s"]
    assert [int(r["env_steps"]) for r in curves[0]] == [0, 512]  # one 2 x 256 rollout
    assert curves[0] == curves[1]
    monitors = [read_monitor(run / "monitor" / "1.monitor.csv") for run in (first, second)]
    assert [(r["r"], r["l"]) for r in monitors[0]] == [(r["r"], r["l"]) for r in monitors[1]]
    assert not (first / "tb").exists()
    assert json.loads((first / "run.json").read_text())["final_evaluation"] is None
    # The same weights: identical actions on a grid of observations.
    grid = [np.array([t, d], dtype=np.float32) for t in (-1.2, 0.0, 0.4) for d in (0, 30, 900)]
    policies = [load_policy(run) for run in (first, second)]
    assert [policies[0](o) for o in grid] == [policies[1](o) for o in grid]


def test_training_seeds_stay_below_evaluation_seeds() -> None:
    with pytest.raises(ValueError, match="held-out"):
        train_module.validate_args(train_module.Args(seed=envs.evaluation.EVAL_SEED_BASE))


# --- RL Zoo ----------------------------------------------------------------------------


@pytest.mark.slow
def test_rl_zoo_trains_ppo_with_the_shipped_config(tmp_path: Path) -> None:
    completed = run_cli(
        "-m", "rl_zoo3.train", "--algo", "ppo", "--env", "AiboApproachBall-v0",
        "--gym-packages", "envs", "-n", "256", "--seed", "0", "--num-threads", "1",
        "--eval-freq", "-1", "--conf-file", str(REPO / "baselines" / "sb3" / "ppo.yml"),
        "-f", str(tmp_path),
    )  # fmt: skip
    assert completed.returncode == 0, completed.stderr[-3000:]
    run_dir = tmp_path / "ppo" / "AiboApproachBall-v0_1"
    assert (run_dir / "AiboApproachBall-v0.zip").stat().st_size > 0
    config = (run_dir / "AiboApproachBall-v0" / "config.yml").read_text()
    assert "baselines.sb3.wrappers.ScaleObservation" in config
    monitors = list(run_dir.glob("*.monitor.csv"))
    assert monitors
    header = monitors[0].read_text().splitlines()[1]
    assert "is_success" in header and "commands_to_success" in header


def _tiny_run(tmp_path: Path, algo: str, seed: int, name: str, steps: int = 300) -> Path:
    """Train ``algo`` in-process for ``steps`` env steps; its run folder."""
    args = train_module.Args(
        algo=algo, timesteps=steps, seed=seed, run_dir=str(tmp_path / name), eval_freq=0,
        eval_episodes=1, final_eval_episodes=0, tensorboard=False, verbose=0,
    )  # fmt: skip
    return train_module.train(args).run_dir


def _weights(run_dir: Path, algo: str) -> list[np.ndarray]:
    from baselines.sb3.algos import algo_class

    model = algo_class(algo).load(run_dir / "model.zip", device="cpu")
    return [p.detach().numpy().copy() for p in model.policy.parameters()]


@pytest.mark.slow
def test_dqn_same_seed_same_weights_another_seed_other_weights(tmp_path: Path) -> None:
    from baselines.sb3.algos import algo_class

    # The model trained on the scaled observation (ScaleObservation), not the raw [theta, d].
    model = algo_class("dqn").load(_tiny_run(tmp_path, "dqn", 3, "scaled") / "model.zip")
    assert model.observation_space.high.tolist() == [1.0, 1.0]
    assert model.observation_space.low.tolist() == [-1.0, 0.0]
    first = _weights(_tiny_run(tmp_path, "dqn", 3, "a"), "dqn")
    again = _weights(_tiny_run(tmp_path, "dqn", 3, "b"), "dqn")
    other = _weights(_tiny_run(tmp_path, "dqn", 4, "c"), "dqn")
    assert len(first) == len(again) > 0
    assert all(np.array_equal(a, b) for a, b in zip(first, again, strict=True))
    assert not all(np.array_equal(a, b) for a, b in zip(first, other, strict=True))


def test_ppo_pixels_trains_through_baselines_train_and_plays_on_pixels(tmp_path: Path) -> None:
    assert AGENTS["ppo_pixels"].eval_env_kwargs == {"observation_mode": "pixels"}
    run_dir = _tiny_run(tmp_path, "ppo_pixels", 0, "pixels", steps=512)
    info = json.loads((run_dir / "run.json").read_text())
    assert info["env_steps"] == 512 and info["hyperparams"]["policy"] == "CnnPolicy"
    policy = load_policy(run_dir)  # plays on the 60 x 88 x 1 mask, unscaled
    env = gym.make(envs.ENV_ID, observation_mode="pixels")
    observation, _ = env.reset(seed=0)
    assert observation.shape == (60, 88, 1) and 0 <= policy(observation) < N_COMMANDS
    rows = read_rows(run_dir / "learning_curve.csv")  # evaluated on pixels, at 0 and the end
    assert [int(r["env_steps"]) for r in rows] == [0, 512]


# --- pre-training on the kinematic twin ------------------------------------------------


def _pretrain_run(tmp_path: Path, name: str, timesteps: int, pretrain_steps: int) -> Path:
    args = train_module.Args(
        algo="ppo", timesteps=timesteps, seed=2, run_dir=str(tmp_path / name), eval_freq=256,
        eval_episodes=1, final_eval_episodes=0, tensorboard=False, verbose=0,
        pretrain_env=envs.KINEMATIC_ENV_ID if pretrain_steps else None,
        pretrain_steps=pretrain_steps,
    )  # fmt: skip
    return train_module.train(args).run_dir


@pytest.mark.slow
def test_pretraining_on_the_twin_then_mujoco_counts_the_steps_apart(tmp_path: Path) -> None:
    run_dir = _pretrain_run(tmp_path, "both", timesteps=512, pretrain_steps=1024)
    info = json.loads((run_dir / "run.json").read_text())
    assert info["pretrain_env"] == envs.KINEMATIC_ENV_ID
    assert (info["pretrain_env_steps"], info["env_steps"]) == (1024, 512)  # never summed
    # The curve counts MuJoCo steps only, from 0 (the pre-trained model) to the end.
    steps = [int(row["env_steps"]) for row in read_rows(run_dir / "learning_curve.csv")]
    assert steps == [0, 512]
    twin_episodes = read_monitor(run_dir / "monitor_pretrain" / "0.monitor.csv")
    mujoco_episodes = read_monitor(run_dir / "monitor" / "0.monitor.csv")
    assert twin_episodes and sum(int(row["l"]) for row in twin_episodes) <= 512  # per env
    assert sum(int(row["l"]) for row in mujoco_episodes) <= 256

    # MuJoCo's phase starts from the pre-trained model: its step-0 evaluation is the one
    # of the pre-trained model alone (timesteps 0), which differs from an untrained one.
    alone = _pretrain_run(tmp_path, "alone", timesteps=0, pretrain_steps=1024)
    alone_info = json.loads((alone / "run.json").read_text())
    assert (alone_info["pretrain_env_steps"], alone_info["env_steps"]) == (1024, 0)
    [alone_row] = read_rows(alone / "learning_curve.csv")
    first_row = read_rows(run_dir / "learning_curve.csv")[0]
    same = ("success_rate", "mean_return", "mean_commands_to_ball")
    assert [alone_row[key] for key in same] == [first_row[key] for key in same]
    untrained = _pretrain_run(tmp_path, "plain", timesteps=512, pretrain_steps=0)
    assert json.loads((untrained / "run.json").read_text())["pretrain_env_steps"] == 0
    assert not (untrained / "monitor_pretrain").exists()
    weights = {name: _weights(tmp_path / name, "ppo") for name in ("both", "alone", "plain")}
    for a, b in (("both", "alone"), ("both", "plain"), ("alone", "plain")):
        assert not all(np.array_equal(x, y) for x, y in zip(weights[a], weights[b], strict=True)), (
            a,
            b,
        )


def test_ppo_twin_config_is_ppo_plus_the_pretraining_keys() -> None:
    from baselines.sb3.hyperparams import PRETRAIN_KEYS

    twin, ppo = load_hyperparams("ppo_twin", envs.ENV_ID), load_hyperparams("ppo", envs.ENV_ID)
    assert {key: twin.pop(key) for key in PRETRAIN_KEYS} == {
        "pretrain_env": envs.KINEMATIC_ENV_ID, "pretrain_steps": 100_000}  # fmt: skip
    assert twin == ppo  # the pre-training is the only difference
    assert AGENTS["ppo_twin"].default_pretrain_budget == 100_000
    assert AGENTS["ppo"].default_pretrain_budget == 0


def test_memory_configs_are_their_agents_plus_the_memory_wrapper() -> None:
    for algo, base in (("dqn_memory", "dqn"), ("ppo_memory", "ppo")):
        memory, plain = load_hyperparams(algo, envs.ENV_ID), load_hyperparams(base, envs.ENV_ID)
        wrappers = memory.pop("env_wrapper")
        plain_wrappers = plain.pop("env_wrapper")
        plain_wrappers = plain_wrappers if isinstance(plain_wrappers, list) else [plain_wrappers]
        assert wrappers == ["envs.memory.MemoryObservation", *plain_wrappers]
        assert memory == plain  # the observation is the only difference
        assert "sighting memory" in AGENTS[algo].description


def test_recurrent_ppo_config_is_ppo_with_an_lstm_policy() -> None:
    recurrent, ppo = (
        load_hyperparams("recurrent_ppo", envs.ENV_ID),
        load_hyperparams("ppo", envs.ENV_ID),
    )
    assert recurrent.pop("policy") == "MlpLstmPolicy" and ppo.pop("policy") == "MlpPolicy"
    assert recurrent.pop("policy_kwargs") == {
        "lstm_hidden_size": 64, "n_lstm_layers": 1, "enable_critic_lstm": True}  # fmt: skip
    assert recurrent == ppo  # the LSTM is the only difference
    assert ALGOS["recurrent_ppo"].package == "sb3_contrib"
