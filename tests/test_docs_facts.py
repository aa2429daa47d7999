"""Numbers in the docs come from the code: the env docstrings, and the goal and image in prose.

The env docstrings (and so the generated docs page) are filled from the code
(:mod:`envs.docfacts`); the handwritten pages, the README and the YAML comments that
quote the goal size, the image's pixels or its resolution are checked against
:mod:`aibo_common.spec`, so a change there lists every line still quoting the old value.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from aibo_common import spec
from envs import constants as C
from envs import docfacts
from envs.aibo_approach_ball_v0 import AiboApproachBallEnv
from envs.kinematic.env import AiboApproachBallKinematicEnv

ROOT = Path(__file__).resolve().parents[1]
GOAL = spec.DEFAULT_GOAL_BALL_PIXELS


@pytest.mark.parametrize("env_class", [AiboApproachBallEnv, AiboApproachBallKinematicEnv])
def test_the_env_docstrings_quote_the_code(env_class: type) -> None:
    doc = env_class.__doc__ or ""
    assert "{{" not in doc and "}}" not in doc
    assert f"Discrete({spec.N_COMMANDS})" in doc
    assert f"{spec.PAN_LIMIT:g}, {spec.CAMERA_PIXELS}]" in doc  # the observation's high
    assert f"{GOAL} px" in doc and f"`{spec.DEFAULT_GAMMA:g}`" in doc
    assert (
        f"({spec.MAX_EPISODE_STEPS} commands" in doc or f"{spec.MAX_EPISODE_STEPS} commands" in doc
    )


def test_the_mujoco_docstring_tables_every_command() -> None:
    doc = AiboApproachBallEnv.__doc__ or ""
    for index, (name, (forward, _, yaw)) in enumerate(
        zip(spec.COMMAND_NAMES, C.NOMINAL_DISPLACEMENT, strict=True)
    ):
        numbers = re.escape(f"| {forward:.3f} | {yaw:+g} |")
        assert re.search(rf"\| {index} \| `{name}` \| [a-z ,]+ {numbers}", doc), name
    image = f"{spec.CAMERA_WIDTH} \\cdot {spec.CAMERA_HEIGHT} = {spec.CAMERA_PIXELS}$"
    assert image in doc  # the reward scale N
    assert f"{spec.CAMERA_WIDTH} x {spec.CAMERA_HEIGHT} pixel" in doc
    goal_value = GOAL / spec.CAMERA_PIXELS / (1 - spec.DEFAULT_GAMMA)
    assert f"({goal_value:.1f} with the defaults" in doc


def test_the_twin_docstring_records_v0s_deviation_and_v1() -> None:
    doc = AiboApproachBallKinematicEnv.__doc__ or ""
    history = " ".join(doc.split("## Version History")[1].split())  # as rendered: lines joined
    assert "- v1: the MuJoCo env's rule for a step that reaches the goal size and falls" in history
    assert "a step that reaches the goal size *and* falls counts as a success" in history


def test_a_new_command_reaches_the_docstring(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(spec, "COMMAND_NAMES", (*spec.COMMAND_NAMES, "back_step"))
    monkeypatch.setattr(spec, "N_COMMANDS", spec.N_COMMANDS + 1)
    back = np.array([[-0.04, 0.0, 0.0]])
    monkeypatch.setattr(C, "NOMINAL_DISPLACEMENT", np.concatenate([C.NOMINAL_DISPLACEMENT, back]))
    doc = docfacts.fill("    `Discrete({{n_commands}})`:\n\n    {{command_table}}\n")
    assert doc is not None and doc.startswith("    `Discrete(6)`")
    assert "\n    | 5 | `back_step` | straight backward | -0.040 | +0 |" in doc  # indented


def test_an_unknown_fact_is_refused() -> None:
    with pytest.raises(KeyError, match=r"docstring facts \['image_size'\] are unknown"):
        docfacts.fill("{{image_size}}")
    assert docfacts.fill(None) is None  # python -OO


# The prose that quotes the task's numbers: the handwritten pages, the studies among them
# (generated pages, results and API, are measurements or the docstrings checked above).
PROSE = [ROOT / "README.md", ROOT / "CHANGELOG.md",
         *sorted((ROOT / "docs").glob("*.md")), *sorted((ROOT / "docs" / "tutorials").glob("*.md")),
         *sorted((ROOT / "docs" / "studies").glob("*.md")),
         *sorted((ROOT / "baselines" / "sb3").glob("*.yml"))]  # fmt: skip
QUOTES = {
    "goal / image": re.compile(r"\((\d+) ?/ ?(\d+)\) ?/ ?(?:\(1 ?- ?\\?gamma\)|0\.01)"),
    "goal": re.compile(r"goal_ball_pixels`? (?:\(|= )(\d+)|the goal is (\d+) px"),
    "goal to image": re.compile(r"from (\d+) to (\d+) px"),
    "resolution": re.compile(r"\b(\d{2,4}) x (\d{2,4}) (?:camera|image|pixel|px|mask|colour)"),
}
EXPECTED = {
    "goal / image": (GOAL, spec.CAMERA_PIXELS),
    "goal": (GOAL,),
    "goal to image": (GOAL, spec.CAMERA_PIXELS),
    "resolution": (spec.CAMERA_WIDTH, spec.CAMERA_HEIGHT),
}


def test_the_prose_quotes_the_goal_and_the_image_of_the_code() -> None:
    found, stale = 0, []
    for path in PROSE:
        for number, line in enumerate(path.read_text().splitlines(), 1):
            for kind, pattern in QUOTES.items():
                for match in pattern.finditer(line):
                    values = tuple(int(v) for v in match.groups() if v is not None)
                    found += 1
                    if values != EXPECTED[kind]:
                        stale.append(f"{path.relative_to(ROOT)}:{number}: {kind} {values}")
    assert not stale, f"quotes of other values than the code's {EXPECTED}: {stale}"
    assert found >= 15  # the patterns still find the quotes
