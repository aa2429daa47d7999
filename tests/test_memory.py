"""Tests of envs.memory (the sighting memory) and of the SB3 agents with memory (issue 26)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import envs
from aibo_common.spec import (
    COMMAND_NAMES,
    LEFT_TURN,
    MEMORY_COUNT_LIMIT,
    MEMORY_OBSERVATION_NAMES,
    N_COMMANDS,
    OBSERVATION_NAMES,
    RIGHT_TURN,
)
from baselines.sb3.wrappers import ScaleObservation, scale_memory_observation, scale_observation
from envs.evaluation import evaluation_seeds, run_episode, run_episodes, start_episode
from envs.memory import MEMORY_SIZE, MemoryObservation, MemoryPolicy, SightingMemory
from envs.scripted import greedy_policy

TWIN = envs.KINEMATIC_ENV_ID


def reference_memory(observations: list[np.ndarray], commands: list[int]) -> list[np.ndarray]:
    """The memory observations of an episode, restated from the contract's words."""
    rows = []
    for t, observation in enumerate(observations):
        sightings = [s for s in range(t + 1) if observations[s][1] > 0]
        last = sightings[-1] if sightings else None
        seen = observations[last] if last is not None else np.zeros(2)
        since = commands[last:t] if last is not None else commands[:t]
        counts = [min(since.count(c), MEMORY_COUNT_LIMIT) for c in range(N_COMMANDS)]
        rows.append(np.array([*observation, *seen, *counts], dtype=np.float32))
    return rows


# --- the memory itself -----------------------------------------------------------------


def test_the_contract_names_the_memory_observation() -> None:
    assert MEMORY_OBSERVATION_NAMES[:2] == OBSERVATION_NAMES
    assert MEMORY_OBSERVATION_NAMES[2:4] == ("seen_theta", "seen_d")
    assert MEMORY_OBSERVATION_NAMES[4:] == tuple(f"since_{name}" for name in COMMAND_NAMES)
    assert MEMORY_SIZE == len(MEMORY_OBSERVATION_NAMES) == 4 + N_COMMANDS


def test_memory_updates_on_sighting_counts_commands_and_reset_clears() -> None:
    memory = SightingMemory()
    with pytest.raises(RuntimeError, match="before reset"):
        memory.step(0, [0.0, 0.0])
    first = memory.reset([0.0, 0.0])  # not yet seen: nothing remembered
    np.testing.assert_array_equal(first, np.zeros(MEMORY_SIZE))
    assert not memory.seen
    after_turns = memory.step(LEFT_TURN, [0.0, 0.0])
    after_turns = memory.step(LEFT_TURN, [0.0, 0.0])
    assert after_turns[4 + LEFT_TURN] == 2 and memory.commands_since_seen == 2  # since the reset
    seen = memory.step(LEFT_TURN, [0.7, 40.0])  # a sighting: remembered, counts restart
    np.testing.assert_array_equal(seen, np.float32([0.7, 40.0, 0.7, 40.0, 0, 0, 0, 0, 0]))
    assert memory.seen and memory.commands_since_seen == 0
    lost = memory.step(0, [0.7, 0.0])
    lost = memory.step(RIGHT_TURN, [0.7, 0.0])
    np.testing.assert_allclose(lost, [0.7, 0.0, 0.7, 40.0, 1, 0, 0, 0, 1])
    again = memory.step(RIGHT_TURN, [-0.2, 900.0])  # the newest sighting replaces the old
    np.testing.assert_allclose(again[:4], [-0.2, 900.0, -0.2, 900.0])
    assert not again[4:].any()
    cleared = memory.reset([0.0, 0.0])
    np.testing.assert_array_equal(cleared, np.zeros(MEMORY_SIZE))
    assert not memory.seen and memory.commands_since_seen == 0


def test_memory_counts_saturate_and_bad_input_is_refused() -> None:
    memory = SightingMemory()
    memory.reset([0.0, 0.0])
    for _ in range(MEMORY_COUNT_LIMIT + 5):
        row = memory.step(LEFT_TURN, [0.0, 0.0])
    assert row[4 + LEFT_TURN] == MEMORY_COUNT_LIMIT
    with pytest.raises(ValueError, match=r"command 5 is out of range; allowed: 0\.\.4"):
        memory.step(N_COMMANDS, [0.0, 0.0])
    with pytest.raises(ValueError, match=r"shape \(2,\), got \(3,\)"):
        memory.step(0, [0.0, 0.0, 1.0])


@pytest.mark.parametrize("env_id", [envs.ENV_ID, TWIN])
def test_wrapper_leaves_the_env_alone_and_remembers_as_the_contract_says(env_id: str) -> None:
    """Same seed, same commands: the wrapped env's [theta, d] are the env's own, and the
    memory is the contract's function of them (on MuJoCo and on the twin alike)."""
    plain, wrapped = gym.make(env_id), MemoryObservation(gym.make(env_id))
    assert wrapped.observation_space.shape == (MEMORY_SIZE,)
    raw = [plain.reset(seed=7)[0]]
    remembered = [wrapped.reset(seed=7)[0]]
    played: list[int] = []
    turned_away = 0
    for _ in range(60):  # search and approach, then turn away until the ball is lost
        ever_seen = any(r[1] > 0 for r in raw)
        if ever_seen and turned_away < 12:
            command, turned_away = RIGHT_TURN, turned_away + 1
        else:
            command = greedy_policy(raw[-1])
        raw.append(plain.step(command)[0])
        observation, _, terminated, truncated, _ = wrapped.step(command)
        remembered.append(observation)
        played.append(command)
        if terminated or truncated:
            break
    assert any(r[1] > 0 for r in raw) and any(r[1] == 0 for r in raw[1:])  # seen and lost
    for got, own, expected in zip(remembered, raw, reference_memory(raw, played)):
        np.testing.assert_array_equal(got[:2], own)  # v0's observation, untouched
        np.testing.assert_array_equal(got, expected)
        assert wrapped.observation_space.contains(got)
    plain.close()
    wrapped.close()


def test_wrapper_is_the_same_function_on_mujoco_and_the_twin() -> None:
    """One implementation: fed the same [theta, d] stream, both wrapped envs' memories agree."""
    commands = [LEFT_TURN] * 12 + [0] * 8
    streams = {}
    for env_id in (envs.ENV_ID, TWIN):
        env = MemoryObservation(gym.make(env_id))
        rows = [env.reset(seed=11)[0]]
        rows += [env.step(c)[0] for c in commands]
        streams[env_id] = np.array(rows)
        env.close()
    for rows in streams.values():
        raw = [row[:2] for row in rows]
        np.testing.assert_array_equal(rows, np.array(reference_memory(raw, commands)))


def test_wrapper_refuses_an_observation_without_theta_and_d() -> None:
    class Pixels(gym.Env[np.ndarray, int]):
        observation_space = gym.spaces.Box(0, 1, (3,), np.float32)
        action_space = gym.spaces.Discrete(N_COMMANDS)

    with pytest.raises(ValueError, match=r"MemoryObservation needs the \(2,\) Box"):
        MemoryObservation(Pixels())


class Recorder:
    """A policy of the memory observation that turns left and records what it saw."""

    def __init__(self) -> None:
        self.seen: list[np.ndarray] = []
        self.resets = 0
        self.calls = 0  # in this episode

    def reset(self) -> None:
        self.resets += 1
        self.calls = 0

    def __call__(self, observation: np.ndarray) -> int:
        self.seen.append(np.array(observation))
        self.calls += 1
        return LEFT_TURN if self.calls % 3 else 0


@pytest.mark.parametrize("env_id", [envs.ENV_ID, TWIN])
def test_memory_policy_sees_what_the_wrapper_shows(env_id: str) -> None:
    inner = Recorder()
    policy = MemoryPolicy(inner)
    env = gym.make(env_id)
    run_episode(env, policy, seed=5)  # resets the policy first (start_episode)
    wrapped, shown, replay = MemoryObservation(gym.make(env_id)), [], Recorder()
    observation, _ = wrapped.reset(seed=5)
    while True:
        shown.append(observation)
        observation, _, terminated, truncated, _ = wrapped.step(replay(observation))
        if terminated or truncated:
            break
    np.testing.assert_array_equal(np.array(inner.seen), np.array(shown))
    assert inner.resets == 1
    env.close()
    wrapped.close()


def test_runners_reset_a_policy_with_memory_between_episodes() -> None:
    inner = Recorder()
    policy = MemoryPolicy(inner)
    env = gym.make(TWIN)
    result = run_episodes(env, policy, [3, 3])
    assert inner.resets == 2
    first, second = result.episodes
    assert first == second  # the same seed plays the same episode twice: the memory was reset
    rows = np.array(inner.seen)
    assert len(rows) == first.length + second.length
    np.testing.assert_array_equal(rows[: first.length], rows[first.length :])
    fresh = Recorder()
    start_episode(fresh)  # a plain callable without reset() is fine too
    start_episode(lambda observation: 0)
    assert fresh.resets == 1
    env.close()


def test_memory_scaling_extends_the_state_scaling() -> None:
    raw = np.array([[0.8, 5280.0, -1.6, 7.0, 0, 1, 2, 200, 10_000]], dtype=np.float64)
    scaled = scale_memory_observation(raw)
    np.testing.assert_array_equal(scaled[:, :2], scale_observation(raw[:, :2]))
    np.testing.assert_allclose(scaled[0, 2:4], [-1.0, np.log1p(7) / np.log1p(5280)], rtol=1e-6)
    np.testing.assert_allclose(scaled[0, 4:], [0, np.log1p(1) / np.log1p(200),
                                               np.log1p(2) / np.log1p(200), 1, 1], rtol=1e-6)  # fmt: skip
    np.testing.assert_array_equal(scale_memory_observation(raw[0]), scaled[0])
    with pytest.raises(ValueError, match=r"of shape \(\.\.\., 9\), got \(2,\)"):
        scale_memory_observation([0.0, 1.0])
    env = ScaleObservation(MemoryObservation(gym.make(TWIN)))
    observation, _ = env.reset(seed=0)
    assert env.memory and env.observation_space.shape == (MEMORY_SIZE,)
    for command in [LEFT_TURN] * 15:
        observation, *_ = env.step(command)
        assert env.observation_space.contains(observation)
    env.close()


# --- SB3 agents with memory ------------------------------------------------------------


def train_briefly(algo: str, tmp_path: Path, steps: int) -> Path:
    """A few hundred steps on the twin, without the YAML's best-snapshot validations."""
    import yaml

    from baselines.sb3.algos import default_conf_file
    from baselines.sb3.training import Args, train

    entry = yaml.safe_load(default_conf_file(algo).read_text())[envs.ENV_ID]
    del entry["callback"]  # its 25-episode validations would be most of the test's time
    conf = tmp_path / f"{algo}.yml"
    conf.write_text(yaml.safe_dump({envs.ENV_ID: entry}))
    result = train(Args(algo=algo, conf_file=str(conf), timesteps=steps, seed=2,
                        run_dir=str(tmp_path / algo), train_env=TWIN, env_id=envs.ENV_ID,
                        eval_freq=0, eval_episodes=1, final_eval_episodes=0,
                        tensorboard=False, verbose=0))  # fmt: skip
    return result.run_dir


def play_wrapped(model: Any, seeds: list[int], recurrent: bool) -> list[tuple[int, bool]]:
    """Commands and success of the model on the training wrappers' env, played by hand."""
    env = ScaleObservation(MemoryObservation(gym.make(TWIN)))
    outcomes = []
    for seed in seeds:
        observation, _ = env.reset(seed=seed)
        state, start, length = None, True, 0
        while True:
            length += 1
            if recurrent:
                action, state = model.predict(observation, state=state,
                                              episode_start=np.array([start]),
                                              deterministic=True)  # fmt: skip
            else:
                action, _ = model.predict(observation, deterministic=True)
            start = False
            observation, _, terminated, truncated, info = env.step(int(action))
            if terminated or truncated:
                outcomes.append((length, bool(info["is_success"])))
                break
    env.close()
    return outcomes


def test_dqn_memory_trains_and_its_policy_plays_as_on_the_training_wrappers(
    tmp_path: Path,
) -> None:
    """The evaluation's policy (plain env, its own memory) is the model on the wrappers' env."""
    from baselines.sb3.model_files import load_model
    from baselines.sb3.policy import load_policy
    from envs.evaluation import evaluate_policy

    run_dir = train_briefly("dqn_memory", tmp_path, 300)
    info = json.loads((run_dir / "run.json").read_text())
    assert info["hyperparams"]["env_wrapper"][0] == "envs.memory.MemoryObservation"
    policy = load_policy(run_dir)
    assert isinstance(policy, MemoryPolicy)
    seeds = evaluation_seeds(2)
    result = evaluate_policy(policy, seeds=seeds, env_id=TWIN)
    from stable_baselines3 import DQN

    model = load_model(DQN, run_dir / "model.zip", device="cpu")
    expected = play_wrapped(model, seeds, recurrent=False)
    assert [(e.length, e.success) for e in result.episodes] == expected


def test_recurrent_ppo_trains_and_evaluates_deterministically_with_its_lstm_state(
    tmp_path: Path,
) -> None:
    from sb3_contrib import RecurrentPPO

    from baselines.sb3.model_files import load_model
    from baselines.sb3.policy import RecurrentModelPolicy, load_policy
    from envs.evaluation import evaluate_policy

    run_dir = train_briefly("recurrent_ppo", tmp_path, 512)
    policy = load_policy(run_dir)
    assert isinstance(policy, RecurrentModelPolicy)
    seeds = evaluation_seeds(3)
    first = evaluate_policy(policy, seeds=seeds, env_id=TWIN)
    again = evaluate_policy(load_policy(run_dir), seeds=seeds[::-1], env_id=TWIN)
    assert first.episodes == again.episodes[::-1]  # each episode from a zero LSTM state
    assert policy.state is not None  # carried over the last episode's commands
    policy.reset()
    assert policy.state is None
    model = load_model(RecurrentPPO, run_dir / "model.zip", device="cpu")
    # By hand on the scaled env (the model's own predict with episode_start): the same.
    env = ScaleObservation(gym.make(TWIN))
    for episode, seed in zip(first.episodes, seeds):
        observation, _ = env.reset(seed=seed)
        state, start, length = None, True, 0
        while True:
            action, state = model.predict(observation, state=state,
                                          episode_start=np.array([start]),
                                          deterministic=True)  # fmt: skip
            start = False
            observation, _, terminated, truncated, _ = env.step(int(action))
            length += 1
            if terminated or truncated:
                break
        assert length == episode.length
    env.close()
