"""Versioned JSON save/load and FLL text."""

import json
import os
import re
from pathlib import Path

import numpy as np
import pytest

from fuzzy_agent import FuzzyCritic, handcrafted_actor, load, load_actor, load_critic, save
from fuzzy_agent.io import from_dict, save_fll, to_dict, to_fll


def test_actor_round_trip_is_exact(tmp_path: Path) -> None:
    rng = np.random.default_rng(0)
    actor = handcrafted_actor()
    actor = actor.with_parameters(rng.uniform(*actor.parameter_bounds), repair=True)
    path = save(actor, tmp_path / "nested" / "actor.json")
    loaded = load_actor(path)
    assert loaded == actor
    assert loaded.parameters.tobytes() == actor.parameters.tobytes()
    assert load(path) == actor
    data = json.loads(path.read_text())
    assert data["format"] == "fuzzy_agent.actor" and data["version"] == 1
    assert not list(tmp_path.glob("nested/.*tmp")), "no temporary file left behind"


def test_critic_round_trip_is_exact(tmp_path: Path) -> None:
    inputs = handcrafted_actor().inputs
    critic = FuzzyCritic(inputs, np.random.default_rng(1).normal(size=9) / 3)
    loaded = load_critic(save(critic, tmp_path / "critic.json"))
    assert loaded == critic
    assert loaded.consequents.tobytes() == critic.consequents.tobytes()


def test_mismatched_format_is_named(tmp_path: Path) -> None:
    actor_path = save(handcrafted_actor(), tmp_path / "actor.json")
    critic_path = save(FuzzyCritic.constant(handcrafted_actor().inputs, 0.0), tmp_path / "c.json")
    with pytest.raises(ValueError, match="expected 'fuzzy_agent.critic', got 'fuzzy_agent.actor'"):
        load_critic(actor_path)
    with pytest.raises(ValueError, match="expected 'fuzzy_agent.actor', got 'fuzzy_agent.critic'"):
        load_actor(critic_path)


def corrupt(change: str) -> dict:
    data = to_dict(handcrafted_actor())
    if change == "format":
        data["format"] = "something.else"
    elif change == "version":
        data["version"] = 99
    elif change == "missing inputs":
        del data["inputs"]
    elif change == "one input":
        data["inputs"] = data["inputs"][:1]
    elif change == "short quadruple":
        data["inputs"][1]["sets"][2]["quadruple"] = [1, 2, 3]
    elif change == "string in quadruple":
        data["inputs"][0]["sets"][0]["quadruple"][1] = "x"
    elif change == "bad partition":
        data["inputs"][0]["sets"][1]["quadruple"] = [-0.3, -0.005, 0.005, 0.465]
    elif change == "rule shape":
        data["rules"] = data["rules"][:2]
    elif change == "ragged rules":
        data["rules"][0] = [0, 1]
    elif change == "rule index":
        data["rules"][0][0] = 9
    elif change == "singleton value":
        data["output"]["singletons"][0]["value"] = None
    return data


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ("format", r"file.format: 'something.else' is not one of"),
        ("version", r"file.version: 99 is not supported"),
        ("missing inputs", r"file: missing key 'inputs'"),
        ("one input", r"file.inputs: expected 2 inputs, got 1"),
        ("short quadruple", r"file.inputs\[1\].sets\[2\].quadruple: expected 4 numbers, got 3"),
        (
            "string in quadruple",
            r"file.inputs\[0\].sets\[0\].quadruple: expected a list of numbers",
        ),
        ("bad partition", r"input 'theta' is not a valid partition"),
        ("rule shape", r"rule table shape \(2, 3\) must be"),
        ("ragged rules", r"file.rules: rows have different lengths"),
        ("rule index", r"must be < 5"),
        ("singleton value", r"file.output.singletons\[0\].value: expected int/float, got None"),
    ],
)
def test_malformed_files_are_named(tmp_path: Path, change: str, message: str) -> None:
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(corrupt(change)))
    with pytest.raises(ValueError, match=message) as error:
        load(path)
    assert str(path) in str(error.value)


def test_not_json(tmp_path: Path) -> None:
    path = tmp_path / "bad.json"
    path.write_text("{not json")
    with pytest.raises(ValueError, match="not valid JSON"):
        load(path)
    with pytest.raises(ValueError, match="expected an object"):
        from_dict([1, 2])


def test_fll_text_uses_exact_settings(tmp_path: Path) -> None:
    text = to_fll(handcrafted_actor(), "handcrafted")
    for line in [
        "Engine: handcrafted",
        "  lock-range: true",
        "  term: Zero Trapezoid -0.465 -0.005 0.005 0.465",
        "  term: left_turn Constant 2.0",
        "  aggregation: none",
        "  defuzzifier: WeightedAverage",
        "  conjunction: Minimum",
        "  implication: none",
        "  activation: General",
        "  rule: if theta is Left and d is Large then command is left_turn",
    ]:
        assert line in text.splitlines()
    folder = tmp_path / "new" / "folder"
    save_fll(handcrafted_actor(), folder / "h.fll", name="first")
    path = save_fll(handcrafted_actor(), folder / "h.fll", name="second")  # replaces it
    assert path.read_text().startswith("Engine: second\nInputVariable: theta\n")
    assert [p.name for p in folder.iterdir()] == ["h.fll"]  # no temporary file left


def _actor_without(path: tuple[str | int, ...], value: object = None) -> dict:
    """The hand-crafted actor's dict with the key at ``path`` removed, or set to ``value``."""
    data = to_dict(handcrafted_actor())
    parent = data
    for key in path[:-1]:
        parent = parent[key]  # type: ignore[index]
    if value is None:
        del parent[path[-1]]  # type: ignore[arg-type]
    else:
        parent[path[-1]] = value  # type: ignore[index]
    return data


@pytest.mark.parametrize(
    ("path", "value", "message"),
    [
        (("format",), None, "file: missing key 'format' (has ['inputs', 'output', 'rules', 'version'])"),
        (("format",), 1, "file.format: expected str, got 1"),
        (("version",), "1", "file.version: expected int, got '1'"),
        (("version",), True, "file.version: expected int, got True"),
        (("inputs", 0, "sets"), None, "file.inputs[0]: missing key 'sets' (has ['maximum', 'minimum', 'name'])"),
        (("inputs", 0, "sets", 1, "name"), None, "file.inputs[0].sets[1]: missing key 'name' (has ['quadruple'])"),
        (("inputs", 1, "sets", 0, "quadruple"), None, "file.inputs[1].sets[0]: missing key 'quadruple' (has ['name'])"),
        (("inputs", 1, "name"), None, "file.inputs[1]: missing key 'name' (has ['maximum', 'minimum', 'sets'])"),
        (("inputs", 0, "minimum"), "0", "file.inputs[0].minimum: expected int/float, got '0'"),
        (("inputs", 1, "maximum"), [1], "file.inputs[1].maximum: expected int/float, got [1]"),
        (("output",), [], "file.output: expected dict, got []"),
        (("output", "singletons"), None, "file.output: missing key 'singletons' (has ['name'])"),
        (("output", "singletons", 2, "name"), None, "file.output.singletons[2]: missing key 'name' (has ['value'])"),
        (("output", "name"), None, "file.output: missing key 'name' (has ['singletons'])"),
        (("rules",), None, "file: missing key 'rules' (has ['format', 'inputs', 'output', 'version'])"),
        (("rules",), [1, 2], "file.rules: expected a list of lists of integers, got [1, 2]"),
        (("rules", 0, 0), 1.0, "file.rules: expected a list of lists of integers, got [[1.0, 2, 4], [3, 0, 0], [3, 1, 3]]"),
        (("rules", 0, 0), True, "file.rules: expected a list of lists of integers, got [[True, 2, 4], [3, 0, 0], [3, 1, 3]]"),
        (("inputs",), 5, "file.inputs: expected list, got 5"),
    ],
)  # fmt: skip
def test_malformed_actor_messages_exactly(path: tuple, value: object, message: str) -> None:
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        from_dict(_actor_without(path, value))


def test_malformed_critic_and_non_object_messages_exactly() -> None:
    critic = to_dict(FuzzyCritic.constant(handcrafted_actor().inputs, 0.0))
    del critic["consequents"]
    with pytest.raises(
        ValueError,
        match=r"^file: missing key 'consequents' \(has \['format', 'inputs', 'version'\]\)$",
    ):  # noqa: E501
        from_dict(critic)
    critic["consequents"] = ["x"] * 9
    with pytest.raises(
        ValueError, match=r"^file\.consequents: expected a list of numbers, got \['x'(, 'x'){8}\]$"
    ):  # noqa: E501
        from_dict(critic)
    with pytest.raises(ValueError, match=r"^file: expected an object, got list$"):
        from_dict([1, 2])


def test_unreadable_files_are_named_exactly(tmp_path: Path) -> None:
    with pytest.raises(
        ValueError, match=f"^{re.escape(str(tmp_path))}: is a directory, not a file$"
    ):
        load(tmp_path)
    binary = tmp_path / "actor.json"
    binary.write_bytes(b"\xff\xfe\x00\x81")
    with pytest.raises(
        ValueError, match=f"^{re.escape(str(binary))}: is not UTF-8 text \\(byte 0\\)$"
    ):
        load(binary)
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 200_000 + "]" * 200_000)
    with pytest.raises(ValueError, match=f"^{re.escape(str(deep))}: nests deeper than 32 levels$"):
        load(deep)
    fifo = tmp_path / "fifo.json"
    os.mkfifo(fifo)  # opened without blocking, refused without a read
    with pytest.raises(ValueError, match=f"^{re.escape(str(fifo))}: is a FIFO, not a file$"):
        load(fifo)
    twice = tmp_path / "twice.json"
    text = json.dumps(to_dict(handcrafted_actor()))
    twice.write_text(text[:-1] + ', "rules": [[0, 0, 0], [0, 0, 0]]}')  # a second, forged table
    with pytest.raises(ValueError, match="has the key 'rules' twice in one object"):
        load(twice)
    huge = to_dict(handcrafted_actor())
    huge["inputs"][1]["maximum"] = 10**400
    (tmp_path / "huge.json").write_text(json.dumps(huge))
    with pytest.raises(ValueError, match=r"file.inputs\[1\].maximum: 1000.* is beyond the range"):
        load(tmp_path / "huge.json")
    huge = to_dict(handcrafted_actor())
    huge["rules"][0][0] = 2**70
    (tmp_path / "rule.json").write_text(json.dumps(huge))
    with pytest.raises(ValueError, match=r"file.rules\[0\]\[0\]: 1180591620717411303424 is not"):
        load(tmp_path / "rule.json")


def test_saved_json_is_indented_by_two_and_fll_names_its_engine(tmp_path: Path) -> None:
    text = save(handcrafted_actor(), tmp_path / "actor.json").read_text()
    assert text.startswith(
        '{\n  "format": "fuzzy_agent.actor",\n  "version": 1,\n  "inputs": [\n    {\n'
    )
    assert text.endswith("\n}\n")
    assert to_fll(handcrafted_actor()).startswith("Engine: fuzzy_agent\n")
    assert (
        save_fll(handcrafted_actor(), tmp_path / "a.fll")
        .read_text()
        .startswith("Engine: fuzzy_agent\n")
    )
    critic = to_fll(FuzzyCritic.constant(handcrafted_actor().inputs, 0.0)).splitlines()
    assert "OutputVariable: value" in critic
    assert "  rule: if theta is Left and d is Large then value is v8" in critic
