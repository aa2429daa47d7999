"""Golden trajectories of ``AiboApproachBall-v0`` and its twin: the frozen v0 behaviour.

Each case is an env id, its kwargs, a reset seed and a fixed command sequence; playing it
gives, per step, the observation, reward, termination and the ``info`` keys that say
what happened, rounded so that the trace is robust to the last bits of a float but not
to any change of the dynamics, the camera, the reward or the episode rules. The traces
are stored in ``v0.json`` beside this file and checked by ``tests/test_v0_frozen.py``.

A v0 env must never change behaviour: a failing golden test means the change needs a new
env version (or a new keyword whose default keeps v0), see docs/versioning.md. Only a
*new* case is ever written, with ``python -m tests.golden.trajectories --write``; it
refuses to overwrite a case already stored.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import envs  # noqa: F401  (registers the envs)

GOLDEN_FILE = Path(__file__).with_name("v0.json")
DIGITS = 5
"""Decimals kept of every float (the traces agree to ~1e-12 run to run on one machine)."""
INFO_KEYS = (
    "ball_pixels", "ball_visible", "head_pan", "head_pan_target", "head_tilt", "x", "y", "yaw",
    "ball_distance", "ball_bearing", "is_success", "commands_to_success", "fell",
    "reward_ball_size", "reward_terminal_bonus",
)  # fmt: skip
"""The ``info`` entries recorded per step (the twin has all of them)."""

MUJOCO = "AiboApproachBall-v0"
TWIN = "AiboApproachBallKinematic-v0"

CASES: dict[str, dict[str, Any]] = {
    # name: env id, kwargs, reset seed, commands (a "handcrafted" entry plays the
    # handcrafted controller once to choose the commands, which are then stored).
    "mujoco_default_handcrafted": {"env_id": MUJOCO, "kwargs": {}, "seed": 1_000_003, "commands": "handcrafted"},
    "mujoco_default_random": {"env_id": MUJOCO, "kwargs": {}, "seed": 11, "commands": ("random", 40)},
    "mujoco_terminate_handcrafted": {"env_id": MUJOCO, "kwargs": {"episode_ending": "terminate"}, "seed": 1_000_007, "commands": "handcrafted"},
    "mujoco_continue_random": {"env_id": MUJOCO, "kwargs": {"episode_ending": "continue", "ball_distance_range": [0.5, 1.0]}, "seed": 5, "commands": ("random", 30)},
    "mujoco_obstacles_random": {"env_id": MUJOCO, "kwargs": {"num_obstacles": 3}, "seed": 3, "commands": ("random", 30)},
    "mujoco_randomized_random": {"env_id": MUJOCO, "kwargs": {"randomize_dynamics": True}, "seed": 4, "commands": ("random", 30)},
    "mujoco_privileged_random": {"env_id": MUJOCO, "kwargs": {"observation_mode": "privileged", "head_updates_per_command": 2, "tracker_gain": 0.7}, "seed": 6, "commands": ("random", 25)},
    "mujoco_pixels_pan_random": {"env_id": MUJOCO, "kwargs": {"observation_mode": "pixels_pan", "physics_timestep": 0.0025}, "seed": 8, "commands": ("random", 15)},
    "twin_default_handcrafted": {"env_id": TWIN, "kwargs": {}, "seed": 1_000_003, "commands": "handcrafted"},
    "twin_default_random": {"env_id": TWIN, "kwargs": {}, "seed": 11, "commands": ("random", 60)},
    "twin_obstacles_random": {"env_id": TWIN, "kwargs": {"num_obstacles": 3}, "seed": 3, "commands": ("random", 60)},
    "twin_randomized_terminate": {"env_id": TWIN, "kwargs": {"randomize_dynamics": True, "episode_ending": "terminate"}, "seed": 1_000_007, "commands": "handcrafted"},
}  # fmt: skip
"""The frozen cases (append new ones; never edit a stored one)."""


def _round(value: Any) -> Any:
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return round(float(value), DIGITS) + 0.0  # + 0.0: no "-0.0"
    if isinstance(value, np.ndarray):
        if value.dtype == np.uint8:  # an image: its digest
            return hashlib.sha256(np.ascontiguousarray(value).tobytes()).hexdigest()[:16]
        return [_round(v) for v in value.tolist()]
    if isinstance(value, dict):
        return {key: _round(value[key]) for key in sorted(value)}
    if isinstance(value, (list, tuple)):
        return [_round(v) for v in value]
    raise TypeError(f"cannot record a {type(value).__name__}")


def _step_record(
    obs: Any, reward: float, terminated: bool, truncated: bool, info: dict[str, Any]
) -> list[Any]:
    return [
        _round(obs),
        _round(reward),
        bool(terminated),
        bool(truncated),
        _round({k: info[k] for k in INFO_KEYS}),
    ]


def choose_commands(case: dict[str, Any]) -> list[int]:
    """The case's command sequence: stored, random (seeded by the reset seed), or handcrafted."""
    commands = case["commands"]
    if isinstance(commands, list):
        return [int(c) for c in commands]
    if commands == "handcrafted":
        from fuzzy_agent import as_policy, handcrafted_actor

        policy = as_policy(handcrafted_actor())
        env = gym.make(
            case["env_id"],
            **{**case["kwargs"], "observation_mode": "state"}
            if case["env_id"] == MUJOCO
            else case["kwargs"],
        )
        obs, _ = env.reset(seed=case["seed"])
        chosen: list[int] = []
        for _ in range(200):
            command = int(policy(np.asarray(obs[:2], dtype=np.float32)))
            chosen.append(command)
            obs, _, terminated, truncated, _ = env.step(command)
            if terminated or truncated:
                break
        env.close()
        return chosen
    kind, length = commands
    assert kind == "random"
    return [int(c) for c in np.random.default_rng(case["seed"]).integers(0, 5, size=length)]


def play(
    env_id: str, kwargs: dict[str, Any], seed: int, commands: Sequence[int]
) -> list[list[Any]]:
    """The trace of ``commands`` from ``reset(seed=seed)``: the reset, then one record a step."""
    env = gym.make(env_id, **kwargs)
    try:
        obs, info = env.reset(seed=seed)
        trace = [[_round(obs), _round({k: info[k] for k in INFO_KEYS})]]
        for command in commands:
            obs, reward, terminated, truncated, info = env.step(command)
            trace.append(_step_record(obs, reward, terminated, truncated, info))
            if terminated:
                break
        return trace
    finally:
        env.close()


def play_vector(num_envs: int, seed: int, steps: int) -> list[list[Any]]:
    """The twin's native vector env: random commands (seeded by ``seed``), autoreset included."""
    vec = gym.make_vec(TWIN, num_envs=num_envs, vectorization_mode="vector_entry_point")
    rng = np.random.default_rng(seed)
    try:
        obs, _ = vec.reset(seed=seed)
        trace = [[_round(obs)]]
        for _ in range(steps):
            obs, reward, terminated, truncated, info = vec.step(rng.integers(0, 5, size=num_envs))
            trace.append(
                [
                    _round(obs),
                    _round(reward),
                    _round(terminated),
                    _round(truncated),
                    _round(info["ball_pixels"]),
                ]
            )
        return trace
    finally:
        vec.close()


VECTOR_CASE = {"num_envs": 3, "seed": 21, "steps": 80}
"""The frozen vector-env case."""


def digest(trace: list[list[Any]]) -> str:
    """SHA-256 of a trace's canonical JSON."""
    return hashlib.sha256(json.dumps(trace, sort_keys=True).encode()).hexdigest()


def load() -> dict[str, dict[str, Any]]:
    """The stored cases: env id, kwargs, seed, commands, digest and trace."""
    stored: dict[str, dict[str, Any]] = json.loads(GOLDEN_FILE.read_text())
    return stored


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m tests.golden.trajectories", description=__doc__.splitlines()[0]
    )
    parser.add_argument("--write", action="store_true", help="record the cases not stored yet")
    args = parser.parse_args(argv)
    stored = load() if GOLDEN_FILE.exists() else {}
    new = [name for name in CASES if name not in stored]  # (and "twin_vector", below)
    if not args.write:
        print(f"{len(stored)} stored cases; not stored yet: {new or 'none'}")
        return 0
    if "twin_vector" not in stored:
        trace = play_vector(**VECTOR_CASE)
        stored["twin_vector"] = {**VECTOR_CASE, "digest": digest(trace), "trace": trace}
        print("recorded twin_vector")
    for name in new:
        case = CASES[name]
        commands = choose_commands(case)
        trace = play(case["env_id"], case["kwargs"], case["seed"], commands)
        stored[name] = {
            "env_id": case["env_id"], "kwargs": case["kwargs"], "seed": case["seed"],
            "commands": commands, "digest": digest(trace), "trace": trace,
        }  # fmt: skip
        print(f"recorded {name}: {len(commands)} commands, {len(trace) - 1} steps")
    tmp = GOLDEN_FILE.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(stored, indent=1, sort_keys=True) + "\n")
    tmp.replace(GOLDEN_FILE)
    return 0


if __name__ == "__main__":
    sys.exit(main())
