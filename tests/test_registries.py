"""One list per extension point: a name in one list but not the other fails at import.

Commands (``aibo_common.spec.COMMAND_NAMES``: the enum, the gait tables, the controller's
axis), episode endings (``EPISODE_ENDINGS``, ``ENDING_RULES``, the twin's kernel) and
fitness functions (the config's choices and ``FITNESSES``); the optimisers' tie is in
``tests/test_learner_optimizers.py``. Each error names the edit that is missing.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import get_args

import pytest

from aibo_common import spec
from fuzzy_agent.learner import LearnerConfig
from fuzzy_agent.learner import config as config_module
from fuzzy_agent.learner.fitness import FITNESSES

ROOT = Path(__file__).resolve().parents[1]
SIXTH = """
import aibo_common.spec as spec
spec.COMMAND_NAMES = (*spec.COMMAND_NAMES, "back_step")
spec.N_COMMANDS = len(spec.COMMAND_NAMES)
"""
"""The spec as if ``back_step`` had been added to ``COMMAND_NAMES`` (and nothing else)."""


def _last_error(code: str, path: Path = ROOT) -> str:
    done = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], cwd=path, capture_output=True,
        text=True, env={"PYTHONPATH": str(path), "PATH": ""}, timeout=300,
    )  # fmt: skip
    assert done.returncode == 1, done.stdout + done.stderr
    return done.stderr.strip().splitlines()[-1]


def test_the_command_enum_and_indices_follow_the_names(tmp_path: Path) -> None:
    assert [c.name.lower() for c in spec.Command] == list(spec.COMMAND_NAMES)
    assert [int(c) for c in spec.Command] == list(range(spec.N_COMMANDS))
    assert (spec.FORWARD, spec.RIGHT_TURN) == (spec.Command.FORWARD, spec.Command.RIGHT_TURN)
    shutil.copytree(ROOT / "aibo_common", tmp_path / "aibo_common",
                    ignore=shutil.ignore_patterns("__pycache__"))  # fmt: skip
    spec_file = tmp_path / "aibo_common" / "spec.py"
    text = spec_file.read_text()  # the first '"right_turn")' closes COMMAND_NAMES
    spec_file.write_text(text.replace('"right_turn")', '"right_turn", "back_step")', 1))
    done = subprocess.run(
        [sys.executable, "-c", "from aibo_common import spec; print(int(spec.Command.BACK_STEP), "
         "spec.N_COMMANDS, spec.command_range_text(), spec.RIGHT_TURN)"],
        cwd=tmp_path, capture_output=True, text=True, env={"PYTHONPATH": str(tmp_path)},
        timeout=300,
    )  # fmt: skip
    assert done.stdout.split() == ["5", "6", "0..5", "4"], done.stderr


def test_a_sixth_command_without_gait_rows_fails_at_import_naming_them() -> None:
    error = _last_error(SIXTH + "import envs.constants")
    assert error.startswith(
        "ImportError: envs/constants.py: NOMINAL_DISPLACEMENT has 5 rows and COMMANDED_STEPS 5,"
        " but aibo_common.spec.COMMAND_NAMES has 6 commands"
    )
    assert (
        "python -m envs.gait_table --fit" in error and "python -m envs.kinematic.calibrate" in error
    )


def test_a_sixth_command_needs_a_place_on_the_controllers_axis() -> None:
    error = _last_error(SIXTH + "import fuzzy_agent.handcrafted")
    assert error == (
        "ImportError: fuzzy_agent.handcrafted does not match the env's commands ('forward', "
        "'left_forward', 'right_forward', 'left_turn', 'right_turn', 'back_step'): give "
        "'back_step' a position in COMMAND_POSITIONS (and decide whether a rule of RULES uses it)"
    )


def test_an_ending_without_a_rule_fails_at_import() -> None:
    error = _last_error(
        """
        import aibo_common.spec as spec
        spec.EPISODE_ENDINGS = (*spec.EPISODE_ENDINGS, "bonus")
        import aibo_common.task
        """
    )
    assert error == (
        "ImportError: aibo_common.task.ENDING_RULES ('absorbing', 'terminate', 'continue') != "
        "aibo_common.spec.EPISODE_ENDINGS ('absorbing', 'terminate', 'continue', 'bonus'): "
        "give every ending one rule, in the same order"
    )


def test_a_rule_field_the_twins_kernel_does_not_read_fails_at_import() -> None:
    """The kernel restates the task's rule: a new field of it must reach the kernel."""
    error = _last_error(
        """
        import dataclasses
        import aibo_common.task as task

        @dataclasses.dataclass(frozen=True)
        class EndingRule(task.EndingRule):
            goal_bonus: float = 0.0

        task.EndingRule = EndingRule
        import envs.kinematic.simulator
        """
    )
    assert error == (
        "ImportError: aibo_common.task.EndingRule has the fields ['goal_bonus'] that the twin's "
        "kernel does not read: add each to envs/kinematic/kernel.py PARAMETERS and use it in "
        "kernel.finish() as BallApproachTask.step_reward does"
    )


def test_the_configs_fitness_choices_are_the_tables_names() -> None:
    assert get_args(config_module.FitnessKind) == tuple(FITNESSES) == config_module.FITNESS_KINDS
    with pytest.raises(ImportError, match=r"the choices \('td',\) are not the names of"):
        config_module._check_choices(
            config_module.Literal["td"], FITNESSES, "fuzzy_agent.learner.fitness.FITNESSES"
        )


@pytest.mark.parametrize("fitness", list(FITNESSES))
def test_roulette_selection_takes_the_non_negative_fitness_functions(fitness: str) -> None:
    if FITNESSES[fitness].non_negative:
        assert LearnerConfig(selection="roulette", fitness=fitness).fitness == fitness
    else:
        with pytest.raises(ValueError, match=f"fitness {fitness!r} is negative: use selection"):
            LearnerConfig(selection="roulette", fitness=fitness)
