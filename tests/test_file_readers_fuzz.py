"""Every file reader, fuzzed: a one-line error naming the file, or a valid result; no write.

Property-based (hypothesis): each reader gets random bytes, random JSON, and (for the
records the project writes) a valid file with one field replaced by random JSON and its
checksum recomputed, as a user who edits files and knows the checksum rule would. The
reader must return a valid result or raise its documented error, whose message is one
line naming the file; it must never raise anything else, block, or write a file.
"""

from __future__ import annotations

import importlib.util
import json
import shutil
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from aibo_common.locks import DirectoryLockedError, LockHolder, read_holder
from aibo_common.reading import InvalidFileError, read_csv, read_json, with_checksum
from baselines.agents import _saved_curve
from baselines.failures import read_failed_episodes, read_job
from baselines.harness.jobs import (
    EPISODE_FIELDS,
    Job,
    JobContext,
    JobOutput,
    evaluate_into,
    job_dir,
    job_fingerprint,
    load_finished,
    read_curve_file,
    read_episodes,
)
from baselines.harness.run import run_jobs
from baselines.sb3.algos import ALGOS
from baselines.sb3.model_files import UntrustedModelError, read_model_bytes
from baselines.sb3.policy import read_run_info
from envs import KINEMATIC_ENV_ID
from fuzzy_agent import handcrafted_actor, handcrafted_critic, io
from fuzzy_agent.learner import CheckpointError, LearnerConfig, load_checkpoint, train
from fuzzy_agent.learner.procedure import make_optimizer

REPO = Path(__file__).resolve().parents[1]
FUZZ = settings(max_examples=120, deadline=None, suppress_health_check=list(HealthCheck))
SLOW_FUZZ = settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))

json_values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(min_value=-(2**80), max_value=2**80)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=12),
    lambda inner: st.lists(inner, max_size=5) | st.dictionaries(st.text(max_size=8), inner, max_size=5),
    max_leaves=25,
)  # fmt: skip
"""Any JSON value (NaN and infinities as Python's json writes them)."""
random_bytes = st.binary(max_size=600)


@contextmanager
def folder() -> Iterator[Path]:
    path = Path(tempfile.mkdtemp(prefix="fuzz_"))
    try:
        yield path
    finally:
        shutil.rmtree(path, ignore_errors=True)


def snapshot(root: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()
    }


def one_line_naming(error: BaseException, path: Path) -> None:
    text = str(error)
    assert str(path) in text, text
    assert "\n" not in text, text


@st.composite
def mutated(draw: st.DrawFn, data: Any) -> Any:
    """``data`` (parsed JSON) with one node replaced by random JSON, or one key removed."""
    copy = json.loads(json.dumps(data))
    parent: Any = None
    key: Any = None
    node = copy
    while isinstance(node, (dict, list)) and node and draw(st.booleans()):
        key = draw(st.sampled_from(sorted(node)) if isinstance(node, dict)
                   else st.integers(0, len(node) - 1))  # fmt: skip
        parent, node = node, node[key]
    if parent is None:
        return draw(json_values)
    if isinstance(parent, dict) and draw(st.booleans()):
        del parent[key]
    else:
        parent[key] = draw(json_values)
    return copy


def file_contents(valid: bytes) -> st.SearchStrategy[bytes]:
    """Random bytes, random JSON, or the valid file's bytes cut or with bytes changed."""
    cut = st.integers(0, len(valid)).map(lambda n: valid[:n])
    flipped = st.tuples(st.integers(0, max(len(valid) - 1, 0)), st.integers(0, 255)).map(
        lambda change: valid[: change[0]] + bytes([change[1]]) + valid[change[0] + 1 :]
    )
    as_json = json_values.map(lambda value: json.dumps(value).encode())
    return random_bytes | as_json | cut | flipped


# --- the generic readers ---------------------------------------------------------------------


@FUZZ
@given(content=random_bytes | json_values.map(lambda v: json.dumps(v).encode()))
def test_read_json_and_read_csv_return_or_name_the_file(content: bytes) -> None:
    with folder() as root:
        path = root / "file"
        path.write_bytes(content)
        for read in (read_json, lambda p: read_csv(p, ("a",))):
            try:
                read(path)
            except InvalidFileError as error:
                one_line_naming(error, path)
        assert snapshot(root) == {"file": content}


# --- controllers and critics ------------------------------------------------------------------

ACTOR = json.dumps(io.to_dict(handcrafted_actor())).encode()
CRITIC = json.dumps(io.to_dict(handcrafted_critic(handcrafted_actor()))).encode()


@FUZZ
@given(
    content=file_contents(ACTOR)
    | mutated(json.loads(ACTOR)).map(lambda v: json.dumps(v).encode())
    | mutated(json.loads(CRITIC)).map(lambda v: json.dumps(v).encode())
)
def test_controller_files_load_or_name_the_file(content: bytes) -> None:
    with folder() as root:
        path = root / "controller.json"
        path.write_bytes(content)
        try:
            controller = io.load(path)
        except ValueError as error:
            one_line_naming(error, path)
        else:
            assert io.load(path) == controller  # a real controller, read the same again
        assert snapshot(root) == {"controller.json": content}


# --- locks --------------------------------------------------------------------------------------

LOCK = json.dumps({"pid": 1, "host": "h", "started": "t", "command": "c", "token": "x",
                   "process_start": None}).encode()  # fmt: skip


@FUZZ
@given(
    content=file_contents(LOCK) | mutated(json.loads(LOCK)).map(lambda v: json.dumps(v).encode())
)
def test_lock_files_are_read_or_refused_naming_the_lock(content: bytes) -> None:
    with folder() as root:
        path = root / ".lock"
        path.write_bytes(content)
        try:
            holder = read_holder(path)
        except DirectoryLockedError as error:
            one_line_naming(error, path)
        else:
            assert isinstance(holder, LockHolder)
            assert isinstance(holder.pid, int) and 1 <= holder.pid < 2**31
        assert snapshot(root) == {".lock": content}


# --- learner checkpoints ----------------------------------------------------------------------

TINY = LearnerConfig(
    generations=2, population=3, trials=1, budget_steps=None, init="handcrafted",
    final_candidates=0, env_id=KINEMATIC_ENV_ID, seed=0,
)  # fmt: skip


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    run_dir = tmp_path_factory.mktemp("fuzz_run") / "run"
    train(TINY, run_dir)
    return run_dir


def _load(path: Path) -> Any:
    template = handcrafted_actor()
    return load_checkpoint(path, TINY, template, handcrafted_critic(template),
                           initial_optimizer=make_optimizer(TINY, template))  # fmt: skip


def test_checkpoint_readers_fuzzed(finished_run: Path) -> None:
    valid = (finished_run / "checkpoint.json").read_bytes()
    data = json.loads(valid)

    @SLOW_FUZZ
    @given(
        content=file_contents(valid)
        | mutated(data).map(lambda v: json.dumps(v).encode())
        | mutated(data).map(
            lambda v: json.dumps(with_checksum(v) if isinstance(v, dict) else v).encode()
        )  # fmt: skip
    )
    def check(content: bytes) -> None:
        with folder() as root:
            path = root / "checkpoint.json"
            path.write_bytes(content)
            try:
                state = _load(path)
            except CheckpointError as error:
                one_line_naming(error, path)
            else:  # accepted: every part the next generation and the run's end use is valid
                template = handcrafted_actor()
                for genes in (*state.optimizer.ask(), state.best_genes, state.initial_best_genes):
                    template.with_parameters(genes)
                assert state.env_steps == state.rows[-1]["env_steps"]
            assert snapshot(root) == {"checkpoint.json": content}

    check()


def test_a_refused_resume_writes_nothing(finished_run: Path) -> None:
    """Through ``train(resume=True)``: refused before any file is written, or resumed."""
    data = json.loads((finished_run / "checkpoint.json").read_bytes())

    @settings(max_examples=15, deadline=None, suppress_health_check=list(HealthCheck))
    @given(edit=mutated(data))
    def check(edit: Any) -> None:
        with folder() as root:
            run_dir = root / "run"
            shutil.copytree(finished_run, run_dir)
            content = with_checksum(edit) if isinstance(edit, dict) else edit
            (run_dir / "checkpoint.json").write_text(json.dumps(content))
            before = snapshot(run_dir)
            try:
                result = train(LearnerConfig(**{**TINY.to_dict(), "generations": 3}), run_dir,
                               resume=True)  # fmt: skip
            except CheckpointError as error:
                one_line_naming(error, run_dir / "checkpoint.json")
                assert snapshot(run_dir) == before
            else:
                assert result.generations == 3

    check()


# --- the harness: result.json, episodes.csv, learning curves ----------------------------------


def evaluating_runner(config: dict[str, Any], context: JobContext) -> JobOutput:
    """Evaluates the handcrafted controller on two held-out episodes; writes a small curve."""
    from fuzzy_agent import as_policy

    evaluation = evaluate_into(as_policy(handcrafted_actor()), context.job_dir, 2)
    curve = context.job_dir / "learning_curve.csv"
    curve.write_text("env_steps,success_rate,mean_return\n0,0.5,1.0\n10,1.0,2.0\n")
    return JobOutput(evaluation=evaluation, learning_curve="learning_curve.csv")


@pytest.fixture(scope="module")
def finished_job(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Job]:
    out = tmp_path_factory.mktemp("fuzz_job")
    job = Job(name="job", group="g", label="G", seed=0, title="job", runner=evaluating_runner)  # type: ignore[arg-type]
    run_jobs([job], out, verbose=0)
    return out, job


@pytest.mark.parametrize("name", ["result.json", "episodes.csv", "learning_curve.csv", "job.json"])
def test_a_finished_job_is_reused_only_when_its_files_agree(
    finished_job: tuple[Path, Job], name: str
) -> None:
    out, job = finished_job
    source = job_dir(out, job)
    honest = load_finished(source, job_fingerprint(job))
    assert honest is not None
    valid = (source / name).read_bytes()
    strategy = file_contents(valid)
    if name.endswith(".json"):
        data = json.loads(valid)
        strategy = strategy | mutated(data).map(
            lambda v: json.dumps(with_checksum(v) if isinstance(v, dict) else v).encode()
        )

    @FUZZ
    @given(content=strategy)
    def check(content: bytes) -> None:
        with folder() as root:
            copy = root / "job"
            shutil.copytree(source, copy)
            (copy / name).write_bytes(content)
            before = snapshot(root)
            record = load_finished(copy, job_fingerprint(job))  # never raises
            if record is not None:  # only files that say the same as the honest ones pass
                assert record["evaluation"] == honest["evaluation"]
                assert read_episodes(copy / "episodes.csv").summary() == honest["evaluation"]
            assert snapshot(root) == before

    check()


def test_episode_curve_and_job_readers_fuzzed(finished_job: tuple[Path, Job]) -> None:
    out, job = finished_job
    source = job_dir(out, job)
    readers: dict[str, tuple[str, Callable[[Path], Any]]] = {
        "episodes": ("episodes.csv", read_episodes),
        "curve": ("learning_curve.csv", read_curve_file),
        "failed episodes": ("episodes.csv", lambda p: read_failed_episodes(p.parent)),
    }
    for file_name, read in readers.values():
        _fuzz_reader(file_name, read, (source / file_name).read_bytes())


def _fuzz_reader(file_name: str, read: Callable[[Path], Any], valid: bytes) -> None:
    @FUZZ
    @given(content=file_contents(valid))
    def check(content: bytes) -> None:
        with folder() as root:
            path = root / file_name
            path.write_bytes(content)
            try:
                read(path)
            except InvalidFileError as error:
                one_line_naming(error, path)
            assert snapshot(root) == {file_name: content}

    check()


@FUZZ
@given(content=file_contents(b'{"config": {"agent": "dqn", "seed": 0}}'))
def test_job_json_of_the_failures_command(content: bytes) -> None:
    with folder() as root:
        (root / "job.json").write_bytes(content)
        (root / "episodes.csv").write_text(",".join(EPISODE_FIELDS) + "\n")
        try:
            agent, seed = read_job(root)
            assert isinstance(agent, str) and isinstance(seed, int) and seed >= 0
        except ValueError as error:
            one_line_naming(error, root / "job.json")


@FUZZ
@given(content=file_contents(b"env_steps,wall_time_s,episodes,success_rate,mean_commands_to_ball,"
                             b"std_commands_to_ball,mean_return,falls\n0,1.5,2,0.5,20.0,0.0,3.0,0\n"))  # fmt: skip
def test_a_fuzzy_jobs_saved_curve_is_used_or_the_job_starts_over(content: bytes) -> None:
    with folder() as root:
        (root / "learning_curve.csv").write_bytes(content)
        rows = _saved_curve(root / "learning_curve.csv")
        if rows is not None:
            assert all(isinstance(int(row["env_steps"]), int) for row in rows)


# --- SB3 run folders ----------------------------------------------------------------------------

RUN_INFO = json.dumps({"args": {"algo": "dqn"}, "hyperparams": {"env_kwargs": {}}}).encode()


@FUZZ
@given(
    content=file_contents(RUN_INFO)
    | mutated(json.loads(RUN_INFO)).map(lambda v: json.dumps(v).encode())
)
def test_run_json_is_read_or_refused_naming_it(content: bytes) -> None:
    with folder() as root:
        (root / "run.json").write_bytes(content)
        try:
            info = read_run_info(root)
            assert info["args"]["algo"] in ALGOS
        except InvalidFileError as error:
            one_line_naming(error, root / "run.json")


@FUZZ
@given(record=file_contents(b"0" * 64 + b"  model.zip\n"))
def test_a_model_digest_record_is_checked_or_refused(record: bytes) -> None:
    with folder() as root:
        model = root / "model.zip"
        model.write_bytes(b"PK not really a zip")
        (root / "model.zip.sha256").write_bytes(record)
        with pytest.raises(UntrustedModelError) as caught:  # no record can match these bytes
            read_model_bytes(model)
        one_line_naming(caught.value, model)


# --- tools/results_diff.py ----------------------------------------------------------------------


def _results_diff() -> Any:
    spec = importlib.util.spec_from_file_location(
        "results_diff", REPO / "tools" / "results_diff.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


RESULTS_DIFF = _results_diff()
REPORT = (REPO / "docs" / "results" / "full" / "episodes.csv").read_bytes()[:2000]


@FUZZ
@given(content=file_contents(REPORT))
def test_results_diff_reads_or_names_the_file(content: bytes) -> None:
    with folder() as root:
        (root / "episodes.csv").write_bytes(content)
        try:
            rows = RESULTS_DIFF.read_episodes(root)
        except InvalidFileError as error:
            one_line_naming(error, root / "episodes.csv")
        else:
            assert all(
                set(RESULTS_DIFF.COLUMNS) <= set(r) for agent in rows.values() for r in agent
            )
