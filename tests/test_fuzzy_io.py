"""Versioned JSON save/load and FLL text."""

import json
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
