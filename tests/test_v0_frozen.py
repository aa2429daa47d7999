"""v0 is frozen: the stored golden trajectories replay step for step (docs/versioning.md).

A failure here means that ``AiboApproachBall-v0`` or its twin now does something else for
a given seed and command sequence. That is never a fix of v0: register a new version (or
add a keyword whose default keeps v0) and leave these traces as they are.
"""

from __future__ import annotations

from typing import Any

import pytest
from golden.trajectories import CASES, VECTOR_CASE, digest, load, play, play_vector

STORED = load()
BUMP = (
    "a behaviour change of a v0 env: register a new version (or add a keyword whose "
    "default keeps v0), see docs/versioning.md; never re-record a stored case"
)


def _first_difference(expected: list[Any], got: list[Any]) -> str:
    for step, (want, have) in enumerate(zip(expected, got, strict=False)):
        if want != have:
            return f"step {step} (0 = the reset): stored {want}, now {have}"
    return f"the episode has {len(got) - 1} steps now, {len(expected) - 1} stored"


@pytest.mark.parametrize("name", sorted(CASES))
def test_single_env_replays_its_golden_trajectory(name: str) -> None:
    case = STORED[name]
    trace = play(case["env_id"], case["kwargs"], case["seed"], case["commands"])
    if digest(trace) != case["digest"]:
        pytest.fail(
            f"{case['env_id']} {case['kwargs']} seed {case['seed']}: "
            f"{_first_difference(case['trace'], trace)}; {BUMP}"
        )


def test_twin_vector_env_replays_its_golden_trajectory() -> None:
    case = STORED["twin_vector"]
    trace = play_vector(**VECTOR_CASE)
    if digest(trace) != case["digest"]:
        pytest.fail(f"the twin's vector env: {_first_difference(case['trace'], trace)}; {BUMP}")


def test_every_case_is_stored_and_the_store_is_sound() -> None:
    # A case added to CASES must be recorded (python -m tests.golden.trajectories --write),
    # and each stored trace must hash to its stored digest (no hand edit).
    assert sorted(STORED) == sorted([*CASES, "twin_vector"])
    for name, case in STORED.items():
        assert digest(case["trace"]) == case["digest"], name
    reached = [
        n for n, c in STORED.items() if n != "twin_vector" and c["trace"][-1][-1]["is_success"]
    ]
    fell_or_long = [n for n, c in STORED.items() if n != "twin_vector" and len(c["trace"]) > 25]
    assert len(reached) >= 4 and len(fell_or_long) >= 4  # the goal step and long walks are covered


def test_a_changed_step_is_caught_and_named() -> None:
    # The check itself: one number changed in a replayed trace changes the digest and
    # the message points at that step.
    case = STORED["twin_default_handcrafted"]
    trace = play(case["env_id"], case["kwargs"], case["seed"], case["commands"])
    assert digest(trace) == case["digest"]
    trace[3][1] = trace[3][1] + 1e-5
    assert digest(trace) != case["digest"]
    assert _first_difference(case["trace"], trace).startswith("step 3 ")
