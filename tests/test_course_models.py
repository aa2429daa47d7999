"""a4's model files read as data: the grader's policy acts as SB3's, and garbage is refused."""

from __future__ import annotations

import io
import json
import zipfile
from pathlib import Path

import numpy as np
import pytest

from course.models import ModelError, read_model

MODELS = Path(__file__).resolve().parents[1] / "teacher" / "solutions" / "a4" / "models"


def test_the_graders_policy_acts_as_sb3s_loaded_model() -> None:
    from stable_baselines3 import PPO

    from baselines.sb3.wrappers import scale_observation

    path = MODELS / "absorbing.zip"
    model = read_model(path.read_bytes(), "absorbing.zip")
    assert (model.algorithm, model.architecture) == ("PPO", {"pi": (64, 64), "vf": (64, 64)})
    assert model.num_timesteps == 30208 and model.hyperparameters["gamma"] == 0.99
    reference = PPO.load(path, device="cpu")  # the test trusts the shipped file
    rng = np.random.default_rng(0)
    observations = np.stack([rng.uniform(-1.6, 1.6, 500), rng.uniform(0, 5280, 500)], axis=1)
    policy = model.as_policy()
    expected = [
        int(reference.predict(scale_observation(o), deterministic=True)[0]) for o in observations
    ]
    assert [policy(o.astype(np.float32)) for o in observations] == expected


def _rezip(source: Path, change: dict[str, bytes]) -> bytes:
    buffer = io.BytesIO()
    with zipfile.ZipFile(source) as old, zipfile.ZipFile(buffer, "w") as new:
        for name in old.namelist():
            new.writestr(name, change.get(name, old.read(name)))
    return buffer.getvalue()


def test_models_not_for_this_env_or_not_sb3_are_refused() -> None:
    source = MODELS / "absorbing.zip"
    data = json.loads(zipfile.ZipFile(source).read("data"))
    raw = {**data, "observation_space": {**data["observation_space"], "low": "[-1.6  0.]",
                                          "high": "[1.6e+00 5.28e+03]"}}  # fmt: skip
    cases = {
        b"": "is empty",
        b"PK\x03\x04 not really": "is not a zip file",
        _rezip(source, {"data": json.dumps(raw).encode()}): "not the scaled",
        _rezip(source, {"data": b"[1, 2]"}): "'data' is not a JSON object",
        _rezip(source, {"data": json.dumps({**data, "num_timesteps": "many"}).encode()}): "num_timesteps",
        _rezip(source, {"data": json.dumps({**data, "policy_kwargs": {":type:": "<class 'dict'>",
               ":serialized:": "gASVMgAAAAAAAAB9lIwNYWN0aXZhdGlvbl9mbpSMCGJ1aWx0aW5zlIwEZXZhbJSTlIwDMSsxlIWUUpRzLg=="}}).encode()}):
            "names builtins.eval",
    }  # fmt: skip
    for model, message in cases.items():
        with pytest.raises(ModelError, match=message):
            read_model(model, "m.zip")
