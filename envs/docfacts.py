"""The numbers the envs' docstrings quote, filled in from the code that defines them.

A docstring writes ``{{camera_pixels}}`` where it quotes a fact; :func:`fill` replaces
each placeholder with :func:`env_facts`' value, read from :mod:`aibo_common.spec`, the
task (:mod:`aibo_common.task`), the shared kwargs (:class:`envs.options.TaskOptions`) and
:mod:`envs.constants`. So the command table, the image size, the reward scale, the goal
size and the defaults in a docstring (and the docs page generated from it,
``python tools/docs_site.py pages``) are those of the code, whatever it says today.
MuJoCo-free.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

from aibo_common import spec
from envs import constants as C
from envs.options import BALL_DISTANCE_LIMITS, HEAD_UPDATES_LIMITS, MAX_OBSTACLES, TaskOptions

PLACEHOLDER = re.compile(r"\{\{(\w+)\}\}")
"""A fact in a docstring: ``{{name}}``."""


def _number(value: float) -> str:
    return f"{value:g}"


def _gloss(forward: float, lateral: float, yaw: float) -> str:
    """How a command moves, in words, from its nominal displacement."""
    turn = "left" if yaw > 0 else "right"
    if forward == 0.0 and lateral == 0.0:
        return f"turn {turn} in place" if yaw else "stand still"
    way = "forward" if forward > 0 else "backward" if forward < 0 else "sideways"
    return f"{way}, arcing to the {turn}" if yaw else f"straight {way}"


def command_table() -> str:
    """The Markdown table of the commands: index, name, what it does, nominal effect."""
    lines = [
        "| Num | Command | Motion | Forward (m) | Yaw (deg) |",
        "|-----|---------|--------|-------------|-----------|",
    ]
    for index, (name, (forward, lateral, yaw)) in enumerate(
        zip(spec.COMMAND_NAMES, C.NOMINAL_DISPLACEMENT, strict=True)
    ):
        lines.append(
            f"| {index} | `{name}` | {_gloss(forward, lateral, yaw)} | {forward:.3f} | {yaw:+g} |"
        )
    return "\n".join(lines)


def env_facts() -> dict[str, str]:
    """Every fact a docstring may quote, by placeholder name, as it is to be printed."""
    defaults = TaskOptions()
    task = defaults.task()
    return {
        "n_commands": str(spec.N_COMMANDS),
        "command_table": command_table(),
        "max_action": str(spec.N_COMMANDS - 1),
        "camera_width": str(spec.CAMERA_WIDTH),
        "camera_height": str(spec.CAMERA_HEIGHT),
        "camera_pixels": str(spec.CAMERA_PIXELS),
        "pan_limit": _number(spec.PAN_LIMIT),
        "goal_ball_pixels": str(task.goal_ball_pixels),
        "goal_share": f"{100 * float(spec.GOAL_IMAGE_SHARE):.1f} %",
        "goal_value": f"{task.goal_value:.1f}",
        "max_episode_steps": str(spec.MAX_EPISODE_STEPS),
        "gamma": _number(spec.DEFAULT_GAMMA),
        "ball_distance_range": str(defaults.ball_distance_range),
        "ball_distance_low": _number(BALL_DISTANCE_LIMITS[0]),
        "ball_distance_high": _number(BALL_DISTANCE_LIMITS[1]),
        "max_obstacles": str(MAX_OBSTACLES),
        "head_updates": str(defaults.head_updates_per_command),
        "head_updates_high": str(HEAD_UPDATES_LIMITS[1]),
        "gait_period": _number(C.GAIT_PERIOD),
        "settle_time": _number(C.SETTLE_TIME),
        "friction_range": "U({:g}, {:g})".format(*C.FOOT_FRICTION_RANGE),
        "mass_scale_range": "U({:g}, {:g})".format(*C.TORSO_MASS_SCALE_RANGE),
        "gain_scale_range": "U({:g}, {:g})".format(*C.SERVO_GAIN_SCALE_RANGE),
    }


def fill(doc: str | None, facts: Mapping[str, str] | None = None) -> str | None:
    """``doc`` with every ``{{name}}`` replaced by its fact (None stays None, as under -OO).

    Raises:
        KeyError: If ``doc`` names a fact :func:`env_facts` does not have.
    """
    if doc is None:
        return None
    known = env_facts() if facts is None else facts
    unknown = sorted(set(PLACEHOLDER.findall(doc)) - set(known))
    if unknown:
        raise KeyError(f"docstring facts {unknown} are unknown; known: {sorted(known)}")

    text = doc

    def value(match: re.Match[str]) -> str:
        # A multi-line fact (a table) keeps the indentation of the line it stands on.
        line = text[text.rfind("\n", 0, match.start()) + 1 : match.start()]
        indent = line[: len(line) - len(line.lstrip(" \t"))]
        return known[match.group(1)].replace("\n", "\n" + indent)

    return PLACEHOLDER.sub(value, text)
