"""Save and load controllers as versioned JSON; export them to fuzzylite's FLL.

JSON layout (``version`` 1), floats written with full precision so a round
trip is exact::

    {"format": "fuzzy_agent.actor", "version": 1,
     "inputs": [{"name": "theta", "minimum": -1.6, "maximum": 1.6,
                 "sets": [{"name": "Right", "quadruple": [a, b, c, d]}, ...]}, ...],
     "output": {"name": "command", "singletons": [{"name": "forward", "value": 0.0}, ...]},
     "rules": [[3, 2, 4], ...]}

A critic has ``"format": "fuzzy_agent.critic"`` and ``"consequents": [v_0, ...]``
in place of ``output`` and ``rules``. Writes are atomic
(:func:`aibo_common.files.write_text_atomic`: readers see the old file or the new one).

FLL export uses the fuzzylite settings that reproduce equations (2) and (6)
exactly: ``Constant`` output terms, ``WeightedAverage`` defuzzifier,
``aggregation: none`` (rules sharing a term are summed), conjunction
``Minimum``, activation ``General``, implication ``none``, and ``lock-range``
on the inputs (clamping).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from aibo_common.files import write_text_atomic
from aibo_common.reading import read_json
from fuzzy_agent.actor import FuzzyActor
from fuzzy_agent.critic import FuzzyCritic
from fuzzy_agent.outputs import SingletonOutput
from fuzzy_agent.rules import RuleTable
from fuzzy_agent.variables import InputVariable

ACTOR_FORMAT = "fuzzy_agent.actor"
CRITIC_FORMAT = "fuzzy_agent.critic"
FORMAT_VERSION = 1
CRITIC_OUTPUT_NAME = "value"

Controller = FuzzyActor | FuzzyCritic


def _input_to_dict(variable: InputVariable) -> dict[str, Any]:
    return {
        "name": variable.name,
        "minimum": variable.minimum,
        "maximum": variable.maximum,
        "sets": [
            {"name": name, "quadruple": quad.tolist()}
            for name, quad in zip(variable.set_names, variable.quadruples, strict=True)
        ],
    }


def to_dict(controller: Controller) -> dict[str, Any]:
    """JSON-ready dictionary of an actor or a critic (see the module docstring)."""
    inputs = [_input_to_dict(v) for v in controller.inputs]
    if isinstance(controller, FuzzyCritic):
        return {
            "format": CRITIC_FORMAT,
            "version": FORMAT_VERSION,
            "inputs": inputs,
            "consequents": controller.consequents.tolist(),
        }
    output = controller.output
    return {
        "format": ACTOR_FORMAT,
        "version": FORMAT_VERSION,
        "inputs": inputs,
        "output": {
            "name": output.name,
            "singletons": [
                {"name": n, "value": v}
                for n, v in zip(output.names, output.values.tolist(), strict=True)
            ],
        },
        "rules": controller.rules.consequents.tolist(),
    }


def _field(data: Any, key: str, kind: type | tuple[type, ...], where: str) -> Any:
    if not isinstance(data, dict):
        raise ValueError(f"{where}: expected an object, got {type(data).__name__}")
    if key not in data:
        raise ValueError(f"{where}: missing key {key!r} (has {sorted(data)})")
    value = data[key]
    if isinstance(value, bool) or not isinstance(value, kind):
        names = kind.__name__ if isinstance(kind, type) else "/".join(k.__name__ for k in kind)
        raise ValueError(f"{where}.{key}: expected {names}, got {_shown(value)}")
    return value


def _shown(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _float(value: Any, where: str) -> float:
    try:
        return float(value)
    except OverflowError:  # an integer beyond float range
        raise ValueError(f"{where}: {_shown(value)} is beyond the range of a float") from None


def _numbers(values: Any, where: str, length: int | None = None) -> list[float]:
    if not isinstance(values, list) or not all(
        isinstance(v, int | float) and not isinstance(v, bool) for v in values
    ):
        raise ValueError(f"{where}: expected a list of numbers, got {_shown(values)}")
    if length is not None and len(values) != length:
        raise ValueError(f"{where}: expected {length} numbers, got {len(values)}")
    return [_float(v, f"{where}[{i}]") for i, v in enumerate(values)]


def _input_from_dict(data: Any, where: str) -> InputVariable:
    sets = _field(data, "sets", list, where)
    names = [_field(s, "name", str, f"{where}.sets[{i}]") for i, s in enumerate(sets)]
    quads = [
        _numbers(
            _field(s, "quadruple", list, f"{where}.sets[{i}]"), f"{where}.sets[{i}].quadruple", 4
        )
        for i, s in enumerate(sets)
    ]
    return InputVariable(
        _field(data, "name", str, where),
        _float(_field(data, "minimum", (int, float), where), f"{where}.minimum"),
        _float(_field(data, "maximum", (int, float), where), f"{where}.maximum"),
        tuple(names),
        np.array(quads, dtype=np.float64).reshape(-1, 4),
    )


def from_dict(data: Any, expected_format: str | None = None) -> Controller:
    """Rebuild an actor or critic from :func:`to_dict` output.

    Args:
        data: The parsed JSON.
        expected_format: If given, :data:`ACTOR_FORMAT` or :data:`CRITIC_FORMAT`.

    Returns:
        The controller.

    Raises:
        ValueError: Naming the missing/mistyped key, the unknown format or
            version, or the invalid content.
    """
    formats = (ACTOR_FORMAT, CRITIC_FORMAT)
    kind = _field(data, "format", str, "file")
    if kind not in formats:
        raise ValueError(f"file.format: {kind!r} is not one of {formats}")
    if expected_format is not None and kind != expected_format:
        raise ValueError(f"file.format: expected {expected_format!r}, got {kind!r}")
    version = _field(data, "version", int, "file")
    if version != FORMAT_VERSION:
        raise ValueError(f"file.version: {version} is not supported (only {FORMAT_VERSION})")
    raw_inputs = _field(data, "inputs", list, "file")
    if len(raw_inputs) != 2:
        raise ValueError(f"file.inputs: expected 2 inputs, got {len(raw_inputs)}")
    first, second = (_input_from_dict(v, f"file.inputs[{i}]") for i, v in enumerate(raw_inputs))
    if kind == CRITIC_FORMAT:
        consequents = _numbers(_field(data, "consequents", list, "file"), "file.consequents")
        return FuzzyCritic((first, second), np.array(consequents))
    output = _field(data, "output", dict, "file")
    singletons = _field(output, "singletons", list, "file.output")
    pairs = [
        (
            _field(s, "name", str, f"file.output.singletons[{i}]"),
            _float(
                _field(s, "value", (int, float), f"file.output.singletons[{i}]"),
                f"file.output.singletons[{i}].value",
            ),
        )
        for i, s in enumerate(singletons)
    ]
    rules = _field(data, "rules", list, "file")
    if not all(isinstance(row, list) for row in rules) or not all(
        isinstance(m, int) and not isinstance(m, bool) for row in rules for m in row
    ):
        raise ValueError(f"file.rules: expected a list of lists of integers, got {_shown(rules)}")
    for j, row in enumerate(rules):
        for k, m in enumerate(row):
            if not 0 <= m < len(pairs):
                raise ValueError(
                    f"file.rules[{j}][{k}]: {_shown(m)} is not a singleton index: entries "
                    f"must be >= 0 and must be < {len(pairs)}"
                )
    if len({len(row) for row in rules}) > 1:
        raise ValueError(f"file.rules: rows have different lengths {[len(r) for r in rules]}")
    output_axis = SingletonOutput.from_pairs(_field(output, "name", str, "file.output"), pairs)
    return FuzzyActor((first, second), output_axis, RuleTable(np.array(rules, dtype=np.intp)))


def save(controller: Controller, path: str | os.PathLike[str]) -> Path:
    """Write a controller as JSON, atomically.

    Args:
        controller: An actor or a critic.
        path: Destination file; parent directories are created.

    Returns:
        The path written.
    """
    destination = Path(path)
    write_text_atomic(
        destination, json.dumps(to_dict(controller), indent=2, allow_nan=False) + "\n"
    )
    return destination


def _load(path: str | os.PathLike[str], expected_format: str | None) -> Controller:
    source = Path(path)
    data = read_json(source)  # a regular file of strict JSON, else InvalidFileError
    try:
        return from_dict(data, expected_format)
    except ValueError as error:
        raise ValueError(f"{source}: {error}") from None


def load(path: str | os.PathLike[str]) -> Controller:
    """Read an actor or a critic written by :func:`save`.

    Raises:
        FileNotFoundError: If there is no such file.
        ValueError: Prefixed with the path, on anything else: not a regular file (a
            directory or a FIFO is refused without blocking), not UTF-8, not strict JSON
            (:func:`aibo_common.reading.read_json`: a key twice, nested too deeply), or
            malformed content (naming the key).
    """
    return _load(path, None)


def load_actor(path: str | os.PathLike[str]) -> FuzzyActor:
    """Read an actor; a critic file (or anything else) raises ValueError."""
    controller = _load(path, ACTOR_FORMAT)
    assert isinstance(controller, FuzzyActor)
    return controller


def load_critic(path: str | os.PathLike[str]) -> FuzzyCritic:
    """Read a critic; an actor file (or anything else) raises ValueError."""
    controller = _load(path, CRITIC_FORMAT)
    assert isinstance(controller, FuzzyCritic)
    return controller


def to_fll(controller: Controller, name: str = "fuzzy_agent") -> str:
    """Export to fuzzylite's FLL text, reproducing our output exactly.

    A critic's rules each get their own ``Constant`` term ``v<i>`` on an output
    named ``value``.

    Args:
        controller: An actor or a critic.
        name: Engine name.

    Returns:
        FLL text, loadable with ``fuzzylite.FllImporter().from_string``.
    """
    lines = [f"Engine: {name}"]
    for variable in controller.inputs:
        lines += [
            f"InputVariable: {variable.name}",
            "  enabled: true",
            f"  range: {variable.minimum!r} {variable.maximum!r}",
            "  lock-range: true",
        ]
        lines += [
            f"  term: {set_name} Trapezoid {' '.join(repr(v) for v in quad.tolist())}"
            for set_name, quad in zip(variable.set_names, variable.quadruples, strict=True)
        ]
    if isinstance(controller, FuzzyCritic):
        output_name = CRITIC_OUTPUT_NAME
        terms = [(f"v{i}", v) for i, v in enumerate(controller.consequents.tolist())]
        consequent = [f"v{i}" for i in range(controller.n_rules)]
    else:
        output_name = controller.output.name
        terms = list(zip(controller.output.names, controller.output.values.tolist(), strict=True))
        consequent = [controller.output.names[m] for m in controller.rules.consequents.ravel()]
    low, high = min(v for _, v in terms), max(v for _, v in terms)
    lines += [
        f"OutputVariable: {output_name}",
        "  enabled: true",
        f"  range: {low!r} {high!r}",
        "  lock-range: false",
        "  aggregation: none",
        "  defuzzifier: WeightedAverage",
        "  default: nan",
        "  lock-previous: false",
    ]
    lines += [f"  term: {term} Constant {value!r}" for term, value in terms]
    lines += [
        "RuleBlock: rules",
        "  enabled: true",
        "  conjunction: Minimum",
        "  disjunction: none",
        "  implication: none",
        "  activation: General",
    ]
    first, second = controller.inputs
    lines += [
        f"  rule: if {first.name} is {first.set_names[i // second.n_sets]} and {second.name} is "
        f"{second.set_names[i % second.n_sets]} then {output_name} is {term}"
        for i, term in enumerate(consequent)
    ]
    return "\n".join(lines) + "\n"


def save_fll(
    controller: Controller, path: str | os.PathLike[str], name: str = "fuzzy_agent"
) -> Path:
    """Write :func:`to_fll` text to ``path`` atomically; returns the path."""
    destination = Path(path)
    write_text_atomic(destination, to_fll(controller, name))
    return destination
