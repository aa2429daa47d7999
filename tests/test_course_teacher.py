"""The teacher's commands: private seeds, the key, the teacher bundle, the Gradescope zip."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from course.evaluation import (
    PRIVATE_SEED_RANGE,
    TRAINING_SEEDS,
    parse_seeds,
    private_seeds,
    seeds_problems,
)
from course.gradescope import bundle as gradescope_bundle
from course.seeds import main as seeds_main
from course.signing import load_key, new_key

ROOT = Path(__file__).resolve().parents[1]


def test_private_seeds_avoid_training_and_public_seeds(tmp_path: Path) -> None:
    seeds = private_seeds(500, np.random.default_rng(0))
    assert len(set(seeds)) == 500 and seeds_problems(seeds) == []
    assert all(s in PRIVATE_SEED_RANGE and s not in TRAINING_SEEDS for s in seeds)
    problems = seeds_problems([7, 1_000_003, 2_000_000])
    assert problems[0].startswith("1 seeds (first 7) are training seeds")
    assert problems[1].startswith("1 seeds (first 1000003) are public seeds")


def test_seeds_command_writes_once_and_checks(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "seeds.txt"
    assert seeds_main(["new", "--count", "20", "--output", str(path)]) == 0
    assert stat.S_IMODE(path.stat().st_mode) == 0o600 and len(parse_seeds(path.read_text())) == 20
    assert seeds_main(["check", str(path)]) == 0
    with pytest.raises(SystemExit):
        seeds_main(["new", "--count", "20", "--output", str(path)])  # never overwritten
    bad = tmp_path / "bad.txt"
    bad.write_text("3 4 1000001")
    assert seeds_main(["check", str(bad)]) == 1
    assert "training seeds" in capsys.readouterr().err


def test_key_files(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    key_file = new_key(tmp_path / "k" / "key.hex")
    assert stat.S_IMODE(key_file.stat().st_mode) == 0o600
    key = load_key(key_file)
    assert key is not None and len(key) == 32 and load_key(None) is None
    with pytest.raises(FileExistsError):
        new_key(key_file)
    (tmp_path / "bad.hex").write_text("not a key")
    with pytest.raises(ValueError, match="is not a key"):
        load_key(tmp_path / "bad.hex")
    monkeypatch.setenv("AIBO_GRADER_KEY_FILE", str(key_file))
    assert load_key(None) == key


def test_teacher_bundle_carries_every_solution(tmp_path: Path) -> None:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run(
        [sys.executable, "-m", "teacher.bundle", "--output", str(tmp_path / "kit.zip")],
        cwd=ROOT, capture_output=True, text=True, env=env, timeout=120,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    names = zipfile.ZipFile(tmp_path / "kit.zip").namelist()
    for expected in ("teacher/README.md", "teacher/solutions/a3/actor.json",
                     "teacher/solutions/a4/models/terminate.zip", "teacher/solutions/a4/answer.md"):  # fmt: skip
        assert expected in names
    assert not [n for n in names if "__pycache__" in n]


def test_gradescope_zip_runs_the_grader_with_its_seeds(tmp_path: Path) -> None:
    seeds = private_seeds(60, np.random.default_rng(1))
    key = bytes(range(32))
    path = gradescope_bundle("a1", tmp_path / "a1.zip", seeds=seeds, key=key)
    archive = zipfile.ZipFile(path)
    assert sorted(archive.namelist()) == sorted(
        ["setup.sh", "run_autograder", "seeds.txt", "key.hex", "package.txt"]
    )
    run = archive.read("run_autograder").decode()
    assert "python -m course.grade a1 /autograder/submission" in run
    assert "--seeds-file /autograder/source/seeds.txt" in run and "--key-file" in run
    assert parse_seeds(archive.read("seeds.txt").decode()) == seeds
    assert (archive.getinfo("run_autograder").external_attr >> 16) & 0o111
    assert "apt-get install -y -qq bubblewrap" in archive.read("setup.sh").decode()
    for script in ("setup.sh", "run_autograder"):
        (tmp_path / script).write_bytes(archive.read(script))
        assert subprocess.run(["bash", "-n", str(tmp_path / script)]).returncode == 0
    with pytest.raises(ValueError, match="training seeds"):
        gradescope_bundle("a1", tmp_path / "x.zip", seeds=[1, 2, 3])
