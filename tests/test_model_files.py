"""SB3 model files: a recorded SHA-256, checked before any pickled code can run."""

from __future__ import annotations

import base64
import contextlib
import json
import os
import pickle
import zipfile
from pathlib import Path

import pytest

from baselines.sb3.model_files import (
    UntrustedModelError,
    digest_path,
    file_sha256,
    load_model,
    save_model,
)
from baselines.sb3.policy import MODEL_FILE, RUN_FILE, load_policy

stable_baselines3 = pytest.importorskip("stable_baselines3")
DQN = stable_baselines3.DQN


def small_model() -> object:
    return DQN("MlpPolicy", "CartPole-v1", learning_starts=0, buffer_size=100, device="cpu",
               seed=0)  # fmt: skip


class Payload:
    """Unpickling this makes a folder: the stand-in for arbitrary code in a crafted zip."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self) -> tuple[object, tuple[str]]:
        return os.mkdir, (str(self.marker),)


def crafted_zip(source: Path, target: Path, marker: Path) -> Path:
    """A copy of ``source`` whose pickled ``policy_class`` runs :class:`Payload`."""
    with zipfile.ZipFile(source) as original, zipfile.ZipFile(target, "w") as crafted:
        for item in original.infolist():
            content = original.read(item.filename)
            if item.filename == "data":
                data = json.loads(content)
                data["policy_class"][":serialized:"] = base64.b64encode(
                    pickle.dumps(Payload(marker))
                ).decode()
                content = json.dumps(data).encode()
            crafted.writestr(item, content)
    return target


def test_saved_models_load_and_tampered_or_foreign_ones_are_refused(tmp_path: Path) -> None:
    path = save_model(small_model(), tmp_path / "model.zip")
    assert digest_path(path).read_text() == f"{file_sha256(path)}  model.zip\n"
    assert isinstance(load_model(DQN, path, device="cpu"), DQN)

    with path.open("ab") as stream:  # tampered after it was saved
        stream.write(b"\0")
    with pytest.raises(UntrustedModelError, match=r"changed since it was saved: its SHA-256 is"):
        load_model(DQN, path, device="cpu")

    foreign = tmp_path / "foreign.zip"
    small_model().save(foreign)  # saved by plain SB3: no record
    with pytest.raises(UntrustedModelError, match="has no recorded SHA-256.*--trust-model"):
        load_model(DQN, foreign, device="cpu")
    assert isinstance(load_model(DQN, foreign, trust_model=True, device="cpu"), DQN)
    with pytest.raises(FileNotFoundError, match="no model file"):
        load_model(DQN, tmp_path / "none.zip")


def test_a_crafted_zip_in_a_run_folder_runs_nothing_unless_trusted(tmp_path: Path) -> None:
    saved = tmp_path / "saved.zip"
    small_model().save(saved)
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / RUN_FILE).write_text(json.dumps({"args": {"algo": "dqn"}}))
    marker = tmp_path / "payload_ran"
    crafted_zip(saved, run_dir / MODEL_FILE, marker)
    with pytest.raises(UntrustedModelError, match="runs the pickled code"):
        load_policy(run_dir)
    assert not marker.exists()
    # The risk is real: with the opt-in, loading runs the payload.
    with contextlib.suppress(Exception):  # the payload is no policy class, but it ran
        load_policy(run_dir, trust_model=True)
    assert marker.is_dir()


def test_the_bytes_loaded_are_the_bytes_checked_whatever_happens_to_the_file(
    tmp_path: Path,
) -> None:
    """The check-then-load race, made certain: the file is swapped for a crafted zip right
    after the check, before SB3 loads. SB3 gets the checked bytes, so the payload never runs."""
    path = save_model(small_model(), tmp_path / "model.zip")
    marker = tmp_path / "payload_ran"
    crafted = crafted_zip(path, tmp_path / "crafted.zip", marker)

    class SwappedBeforeLoad(DQN):  # type: ignore[misc, valid-type]
        @classmethod
        def load(cls, source: object, **kwargs: object) -> object:  # type: ignore[override]
            os.replace(crafted, path)  # another process swaps the file at the worst moment
            return DQN.load(source, **kwargs)

    assert isinstance(load_model(SwappedBeforeLoad, path, device="cpu"), DQN)
    assert not marker.exists()
    with pytest.raises(UntrustedModelError, match="changed since it was saved"):
        load_model(DQN, path, device="cpu")  # the swapped file itself is refused
    assert not marker.exists()


@pytest.mark.parametrize(
    ("info", "field"),
    [
        ({"hyperparams": {}}, "'args' must be an object (the run's arguments), got None"),
        ({"args": {}}, "'args.algo' must be one of ['a2c', 'dqn'"),
        ({"args": {"algo": ["dqn"]}}, "'args.algo' must be one of"),
        ({"args": {"algo": "dqn"}, "hyperparams": "x"}, "'hyperparams' must be an object"),
        ({"args": {"algo": "dqn"}, "hyperparams": {"env_kwargs": 5}},
         "'hyperparams.env_kwargs' must be an object or null, got 5"),
    ],
)  # fmt: skip
def test_a_run_json_without_what_loading_needs_is_named(
    tmp_path: Path, info: dict[str, object], field: str
) -> None:
    save_model(small_model(), tmp_path / MODEL_FILE)
    (tmp_path / RUN_FILE).write_text(json.dumps(info))
    with pytest.raises(ValueError) as caught:
        load_policy(tmp_path)
    assert str(caught.value).startswith(f"{tmp_path / RUN_FILE}: field {field}")


def test_failures_loads_an_unrecorded_model_only_with_trust_model(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The refusal's advice (``--trust-model``) is an option of the command that loads models."""
    import gymnasium as gym

    import envs  # noqa: F401  (registers the envs)
    from baselines.failures import main
    from baselines.sb3.wrappers import ScaleObservation

    env = ScaleObservation(gym.make("AiboApproachBallKinematic-v0"))
    DQN("MlpPolicy", env, buffer_size=100, device="cpu", seed=0).save(tmp_path / MODEL_FILE)
    env.close()
    (tmp_path / RUN_FILE).write_text(json.dumps({"args": {"algo": "dqn"}}))
    (tmp_path / "job.json").write_text(json.dumps({"config": {"agent": "dqn", "seed": 0}}))
    (tmp_path / "episodes.csv").write_text(
        "seed,success,commands_to_ball,length,episode_return,fell\n1000000,False,,4,0.1,False\n"
    )
    with pytest.raises(SystemExit) as exit_info:
        main([str(tmp_path)])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert "has no recorded SHA-256" in err and "python -m baselines.failures --trust-model" in err
    assert main([str(tmp_path), "--trust-model"]) == 0
    assert "1 failures of 1 episodes" in capsys.readouterr().out
