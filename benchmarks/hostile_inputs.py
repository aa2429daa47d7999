"""Hostile inputs: every category of issue 29, tried as a careless or hostile user would.

Each *try* feeds one damaged, edited, swapped or impossible input to the real command
that reads it (a subprocess of ``python -m fuzzy_agent``, ``python -m baselines.compare``,
``python -m baselines.failures``, ``python -m baselines.train`` or
``tools/results_diff.py``), or to the library function that reads it where no command
is named (a lock, ``load_policy``), and classifies what happened:

- **clean error**: refused with one line (no traceback) naming the file or the cause,
  and nothing was written;
- **correct**: the right result: an honest input (a control) accepted, a damaged job of
  a comparison rerun so that the report equals the honest one, a stale lock taken over;
- **unclear**: refused without a traceback, but the message names neither the file nor
  the cause, or takes several lines;
- **traceback**: a Python traceback on stderr (the command's or a worker's), or an
  undocumented exception from a library call;
- **silent accept**: a hostile input used as if it were valid (exit status 0 or a
  result), a payload that ran, or a read that blocked (a FIFO) until the timeout;
- **mixed data**: a refused command that had already rewritten files (a half-applied
  resume), or a report that contradicts itself (episodes against ``runs.csv``);
- **wrong refusal**: an honest input, or the input an error message told the user to
  give, refused.

Each try counts once, as the worst that happened (silent accept, mixed data, traceback,
unclear, wrong refusal, then clean error or correct). The script runs the code that
``PYTHONPATH`` points at (so it measures an older checkout as well: ``PYTHONPATH=/old
python benchmarks/hostile_inputs.py``) and prints a table per category; ``--details``
prints every try. Everything happens in a temporary folder; budgets are tiny (the
learner: 3 individuals, 1 trial, 2-3 generations; the comparison: the micro preset's
random and handcrafted agents). The read-only cases drop ``CAP_DAC_OVERRIDE`` with
``setpriv`` when run as root (skipped where it is missing). Linux only::

    python benchmarks/hostile_inputs.py                  # about 6 minutes on 2 cores
    python benchmarks/hostile_inputs.py --only resume locks --details
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import io
import json
import os
import re
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import threading
import time
from collections import Counter
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

OUTCOMES = ("clean", "correct", "unclear", "traceback", "silent", "mixed", "wrong")
WORST_FIRST = ("silent", "mixed", "traceback", "unclear", "wrong", "clean", "correct")
HEADINGS = {
    "clean": "clean errors", "correct": "correct", "unclear": "unclear", "traceback":
    "tracebacks", "silent": "silent accepts", "mixed": "mixed data", "wrong": "wrong refusals",
}  # fmt: skip
TINY = ["--population", "3", "--trials", "1", "--budget-steps", "None", "--final-candidates",
        "0", "--no-progress"]  # fmt: skip
"""A learner run of a few seconds (the handcrafted start reaches the ball in ~26 commands)."""
COMPARE = ["--preset", "micro", "--agents", "random", "handcrafted", "--workers", "1"]
TIMEOUT_S = 90.0
"""A command still running after this long is stopped (a read that blocks on a FIFO)."""
FIFO_TIMEOUT_S = 20.0
"""The same for the tries that hand a FIFO to a command (a correct reader refuses at once)."""


@dataclass(frozen=True)
class Result:
    """One try: its category, name, outcome and what was seen."""

    category: str
    name: str
    outcome: str
    detail: str


@dataclass(frozen=True)
class Done:
    """A finished subprocess (``returncode`` None: stopped at the timeout)."""

    returncode: int | None
    stdout: str
    stderr: str


class Context:
    """What every try needs: the code under test, the scratch folder, the honest bases."""

    def __init__(self, work: Path) -> None:
        import aibo_common

        self.root = Path(aibo_common.__file__).resolve().parents[1]
        self.work = work
        self.env = {**os.environ, "PYTHONPATH": str(self.root), "MUJOCO_GL": "egl",
                    "MPLBACKEND": "Agg", "PYTHONDONTWRITEBYTECODE": "1"}  # fmt: skip
        self.counter = 0
        self.lock = threading.Lock()
        self.bases: dict[str, Path] = {}

    def scratch(self, name: str) -> Path:
        """A fresh folder for one try."""
        with self.lock:
            self.counter += 1
            path = self.work / f"{self.counter:04d}_{name}"
        path.mkdir(parents=True)
        return path

    def run(
        self,
        args: list[str],
        timeout: float = TIMEOUT_S,
        cwd: Path | None = None,
        setpriv: bool = False,
        on_start: Callable[[subprocess.Popen[str]], None] | None = None,
    ) -> Done:
        """Run ``python ARGS`` on the code under test; stop its process group at the timeout."""
        command = [sys.executable, *args]
        if setpriv:
            command = ["setpriv", "--bounding-set=-dac_override,-dac_read_search", "--", *command]
        process = subprocess.Popen(
            command, cwd=cwd or self.work, env=self.env, stdout=subprocess.PIPE,
            stderr=subprocess.PIPE, text=True, start_new_session=True,
        )  # fmt: skip
        if on_start is not None:
            on_start(process)
        try:
            out, err = process.communicate(timeout=timeout)
            return Done(process.returncode, out, err)
        except subprocess.TimeoutExpired:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(process.pid, signal.SIGKILL)
            out, err = process.communicate()
            return Done(None, out, err)


# --- judging --------------------------------------------------------------------------------


def has_traceback(text: str) -> bool:
    return "Traceback (most recent call last)" in text


def message_lines(stderr: str) -> list[str]:
    """The lines of an error message (warnings and progress bars left out)."""
    return [
        line
        for line in stderr.splitlines()
        if line.strip() and not line.startswith("warning:") and "it/s]" not in line
        and "gen/s]" not in line and "%|" not in line
    ]  # fmt: skip


def refusal(done: Done, names: tuple[str, ...], what: str) -> tuple[str, str]:
    """Judge a command that should refuse its input: exit status, traceback, message."""
    if done.returncode is None:
        return "silent", f"{what}: still running after the timeout (blocked)"
    if has_traceback(done.stderr):
        return "traceback", f"{what}: " + _last(done.stderr)
    if done.returncode == 0:
        return "silent", f"{what}: exit 0 (accepted)"
    lines = message_lines(done.stderr)
    if len(lines) == 1 and any(name in lines[0] for name in names):
        return "clean", lines[0][:160]
    return "unclear", f"{what}: exit {done.returncode}: " + " | ".join(lines)[:160]


def _last(text: str) -> str:
    lines = [line for line in text.splitlines() if line.strip()]
    return lines[-1][:160] if lines else ""


def snapshot(folder: Path) -> dict[str, bytes]:
    """Every regular file under ``folder`` (but locks) by relative path, with its bytes."""
    files = {}
    for path in sorted(folder.rglob("*")):
        if path.is_file() and not path.is_symlink() and path.name != ".lock":
            mode = path.stat().st_mode
            if stat.S_ISREG(mode):
                files[str(path.relative_to(folder))] = path.read_bytes()
    return files


def worst(outcomes: list[tuple[str, str]]) -> tuple[str, str]:
    return min(outcomes, key=lambda item: WORST_FIRST.index(item[0]))


def resign(data: dict[str, Any]) -> dict[str, Any]:
    """``data`` with its checksum recomputed, if the code under test writes one."""
    if "checksum" not in data:
        return data
    from aibo_common.reading import with_checksum

    return with_checksum(data)


def make_fifo(path: Path) -> None:
    if path.is_dir():
        shutil.rmtree(path)
    else:
        path.unlink(missing_ok=True)
    os.mkfifo(path)


# --- the honest bases -----------------------------------------------------------------------


def learner_args(
    run_dir: Path, generations: int, seed: int, extra: list[str], init: str = "handcrafted"
) -> list[str]:
    return ["-m", "fuzzy_agent", "train", *TINY, "--init", init, "--generations",
            str(generations), "--seed", str(seed), *extra, "--run-dir", str(run_dir)]  # fmt: skip


def make_bases(ctx: Context, only: set[str]) -> None:
    """The honest runs the tries damage: learner runs, a comparison, an SB3 job folder."""
    jobs: dict[str, Callable[[], Path]] = {}
    if only & {"resume", "learner inputs"}:
        for name, seed, extra in (("ga", 0, []), ("ga_seed1", 1, []),
                                  ("cmaes", 0, ["--optimizer", "cmaes"])):  # fmt: skip
            jobs[name] = _learner_base(ctx, name, seed, extra)
    if only & {"compare", "read-only and file-for-folder"}:
        jobs["compare"] = _compare_base(ctx)
    with ThreadPoolExecutor(2) as pool:
        futures = {name: pool.submit(job) for name, job in jobs.items()}
        for name, future in futures.items():
            ctx.bases[name] = future.result()
    if only & {"run.json and failures", "sb3 race"}:
        ctx.bases["sb3"] = _sb3_base(ctx)
    ctx.bases["controllers"] = _controller_base(ctx)


def _learner_base(ctx: Context, name: str, seed: int, extra: list[str]) -> Callable[[], Path]:
    def make() -> Path:
        run_dir = ctx.work / "bases" / name
        done = ctx.run(learner_args(run_dir, 2, seed, extra))
        if done.returncode != 0:
            raise RuntimeError(f"the honest learner run {name} failed: {done.stderr[-2000:]}")
        return run_dir

    return make


def _compare_base(ctx: Context) -> Callable[[], Path]:
    def make() -> Path:
        out = ctx.work / "bases" / "compare"
        done = ctx.run(["-m", "baselines.compare", *COMPARE, "--output-dir", str(out)])
        if done.returncode != 0:
            raise RuntimeError(f"the honest comparison failed: {done.stderr[-2000:]}")
        return out

    return make


def _sb3_base(ctx: Context) -> Path:
    """A job folder of an SB3 agent (an untrained DQN saved by the project) with one failure."""
    import gymnasium as gym
    from stable_baselines3 import DQN

    import envs  # noqa: F401  (registers the envs)
    from baselines.sb3.model_files import save_model
    from baselines.sb3.wrappers import ScaleObservation

    folder = ctx.work / "bases" / "sb3"
    folder.mkdir(parents=True)
    env = ScaleObservation(gym.make("AiboApproachBallKinematic-v0"))
    model = DQN("MlpPolicy", env, buffer_size=100, learning_starts=0, device="cpu", seed=0)
    save_model(model, folder / "model.zip")
    crafted_zip(folder / "model.zip", ctx.work / "bases" / "crafted.zip",
                ctx.work / "bases" / "payload_ran")  # fmt: skip
    (folder / "run.json").write_text(json.dumps({
        "run_name": "x", "args": {"algo": "dqn", "seed": 0}, "hyperparams": {"env_kwargs": {}},
    }))  # fmt: skip
    (folder / "job.json").write_text(json.dumps({"config": {"agent": "dqn", "seed": 0}}))
    (folder / "episodes.csv").write_text(
        "seed,success,commands_to_ball,length,episode_return,fell\n"
        "1000000,False,,3,0.25,False\n1000001,True,20,20,30.0,False\n"
    )
    env.close()
    return folder


class _Payload:
    """Unpickling this makes a folder: the stand-in for any code in a crafted zip."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self) -> tuple[object, tuple[str]]:
        return os.mkdir, (str(self.marker),)


def crafted_zip(source: Path, target: Path, marker: Path) -> Path:
    """A copy of the SB3 zip ``source`` whose pickled ``policy_class`` runs :class:`_Payload`."""
    import base64
    import pickle
    import zipfile

    with zipfile.ZipFile(source) as original, zipfile.ZipFile(target, "w") as crafted:
        for item in original.infolist():
            content = original.read(item.filename)
            if item.filename == "data":
                data = json.loads(content)
                data["policy_class"][":serialized:"] = base64.b64encode(
                    pickle.dumps(_Payload(marker))
                ).decode()
                content = json.dumps(data).encode()
            crafted.writestr(item, content)
    return target


def _controller_base(ctx: Context) -> Path:
    from fuzzy_agent import handcrafted_actor, handcrafted_critic, io

    folder = ctx.work / "bases" / "controllers"
    folder.mkdir(parents=True, exist_ok=True)
    io.save(handcrafted_actor(), folder / "actor.json")
    io.save(handcrafted_critic(handcrafted_actor()), folder / "critic.json")
    return folder


# --- category: resume -----------------------------------------------------------------------


def _unpartition(genes: list[float]) -> list[float]:
    """Finite genes that are no partition: the first set's c and d swapped."""
    broken = list(genes)
    broken[2], broken[3] = broken[3] + 0.25, broken[2]
    return broken


def _best_entry(data: dict[str, Any]) -> dict[str, Any]:
    return next(e for e in data["archive"] if e["genes"] == data["best_genes"])


def _set(path: str, value: Any) -> Callable[[dict[str, Any]], dict[str, Any]]:
    """An edit that sets the field at the dotted ``path`` (``rows.1.env_steps``)."""

    def edit(data: dict[str, Any]) -> dict[str, Any]:
        node: Any = data
        *parents, last = path.split(".")
        for part in parents:
            node = node[int(part)] if isinstance(node, list) else node[part]
        if isinstance(node, list):
            node[int(last)] = value
        else:
            node[last] = value
        return data

    return edit


def _drop(path: str) -> Callable[[dict[str, Any]], dict[str, Any]]:
    def edit(data: dict[str, Any]) -> dict[str, Any]:
        node: Any = data
        *parents, last = path.split(".")
        for part in parents:
            node = node[int(part)] if isinstance(node, list) else node[part]
        del node[last]
        return data

    return edit


def _edits(ctx: Context) -> dict[str, Callable[[dict[str, Any]], dict[str, Any]]]:
    other = json.loads((ctx.bases["ga_seed1"] / "checkpoint.json").read_text())

    def best_sum(d: dict[str, Any]) -> dict[str, Any]:
        _best_entry(d)["sum"] = 1e300
        return d

    def genes(name: str) -> Callable[[dict[str, Any]], dict[str, Any]]:
        def edit(d: dict[str, Any]) -> dict[str, Any]:
            if name == "archive":
                d["archive"][0]["genes"] = _unpartition(d["archive"][0]["genes"])
            elif name == "population":
                row = d["optimizer"]["progress"]["population"][0]
                d["optimizer"]["progress"]["population"][0] = row[::-1]
            else:
                d[name] = _unpartition(d[name])
            return d

        return edit

    def splice(key: str) -> Callable[[dict[str, Any]], dict[str, Any]]:
        def edit(d: dict[str, Any]) -> dict[str, Any]:
            d[key] = other[key]
            return d

        return edit

    def rows_swapped(d: dict[str, Any]) -> dict[str, Any]:
        d["rows"][0]["best_fitness"], d["rows"][1]["best_fitness"] = (
            d["rows"][1]["best_fitness"], d["rows"][0]["best_fitness"])  # fmt: skip
        return d

    return {
        "best_genes not a partition": genes("best_genes"),
        "initial_best_genes not a partition": genes("initial_best_genes"),
        "an archived individual not a partition": genes("archive"),
        "the optimiser's population not valid genes": genes("population"),
        "a log row without best_fitness": _drop("rows.1.best_fitness"),
        "a log row without env_steps": _drop("rows.0.env_steps"),
        "a log row without wall_time": _drop("rows.1.wall_time"),
        "a log row with success_rate 5": _set("rows.1.success_rate", 5.0),
        "a log row with commands 10**6": _set("rows.1.mean_commands_to_ball", 1e6),
        "the best individual's archive sum 1e300": best_sum,
        "env_steps 10**40": _set("env_steps", 10**40),
        "env_steps one more than the log": lambda d: {**d, "env_steps": d["env_steps"] + 1},
        "best_fitness 1e300": _set("best_fitness", 1e300),
        "best_fitness another individual's": lambda d: {**d, "best_fitness": -1.0},
        "record_fitness 1e9": _set("record_fitness", 1e9),
        "best_evaluations off by one": lambda d: {**d, "best_evaluations": 1},
        "an archive count of 99": _set("archive.0.count", 99),
        "wall_time below the log's": _set("wall_time", 0.0),
        "the archive of another seed's run": splice("archive"),
        "the optimiser of another seed's run": splice("optimizer"),
        "the log rows of another seed's run": splice("rows"),
        "best_genes of another seed's run": splice("best_genes"),
        "an optimiser of another kind": _set("optimizer.kind", "cmaes"),
        "a rule index of 2**70 in the template": _set("template.rules.0.0", 2**70),
    }


def _text_damage(ctx: Context) -> dict[str, Callable[[Path], None]]:
    other = (ctx.bases["ga_seed1"] / "checkpoint.json").read_text()

    def duplicate_generation(path: Path) -> None:  # the real value first, a forged one last
        text = path.read_text().rstrip()
        path.write_text(text[:-1] + ', "env_steps": 10000}\n')

    def duplicate_rows(path: Path) -> None:
        text = path.read_text().rstrip()
        path.write_text(text[:-1] + ', "rows": ' + json.dumps(json.loads(other)["rows"]) + "}\n")

    return {
        "nested 100000 deep": lambda p: p.write_text("[" * 100_000 + "]" * 100_000),
        "rows nested 100000 deep": lambda p: p.write_text(
            json.dumps({**json.loads(p.read_text()), "rows": "@"}).replace(
                '"@"', "[" * 100_000 + "]" * 100_000
            )
        ),
        "a duplicate env_steps key (the last one forged)": duplicate_generation,
        "a duplicate rows key (another run's)": duplicate_rows,
        "truncated to half": lambda p: p.write_bytes(p.read_bytes()[: len(p.read_bytes()) // 2]),
        "binary garbage": lambda p: p.write_bytes(b"\x89PNG\r\n\x1a\n\xff\x00" * 50),
        "another seed's checkpoint": lambda p: p.write_text(other),
        "a directory": lambda p: (p.unlink(), p.mkdir()),  # type: ignore[func-returns-value]
        "a FIFO": make_fifo,
        "empty": lambda p: p.write_bytes(b""),
    }


def resume_tries(ctx: Context) -> Iterator[Callable[[], Result]]:
    """``fuzzy_agent train --resume`` on damaged checkpoints: refused before any write."""

    def resume(base: str, name: str, damage: Callable[[Path], None], control: bool = False,
               extra: tuple[str, ...] = ()) -> Callable[[], Result]:  # fmt: skip
        def attempt() -> Result:
            run_dir = ctx.scratch("resume") / "run"
            shutil.copytree(ctx.bases[base], run_dir)
            damage(run_dir / "checkpoint.json")
            before = snapshot(run_dir)
            timeout = FIFO_TIMEOUT_S if "FIFO" in name else TIMEOUT_S
            seed = 1 if base == "ga_seed1" else 0
            done = ctx.run(learner_args(run_dir, 3, seed, [*extra, "--resume"]), timeout)
            changed = snapshot(run_dir) != before
            if control:
                ok = done.returncode == 0 and not has_traceback(done.stderr)
                return Result("resume", name, "correct" if ok else "wrong", _last(done.stderr))
            outcome = refusal(done, ("checkpoint.json",), "resume")
            if changed and done.returncode not in (0, None):
                outcome = worst([outcome, ("mixed", "files rewritten, then " + outcome[1])])
            return Result("resume", name, *outcome)

        return attempt

    def edited(
        edit: Callable[[dict[str, Any]], dict[str, Any]], sign: bool
    ) -> Callable[[Path], None]:
        def damage(path: Path) -> None:
            data = edit(json.loads(path.read_text()))
            path.write_text(json.dumps(resign(data) if sign else data))

        return damage

    for name, edit in _edits(ctx).items():
        yield resume("ga", name, edited(edit, sign=False))
        yield resume("ga", name + " (checksum recomputed)", edited(edit, sign=True))
    for name, damage in _text_damage(ctx).items():
        yield resume("ga", name, damage)
    cmaes = ("--optimizer", "cmaes")

    def told(d: dict[str, Any]) -> dict[str, Any]:
        d["optimizer"]["progress"]["told"][0][0] = -2.0
        return d

    for sign in (False, True):
        tag = " (checksum recomputed)" if sign else ""
        yield resume(
            "cmaes", "CMA-ES told fitness not the log's" + tag, edited(told, sign), extra=cmaes
        )
        yield resume("cmaes", "CMA-ES told one generation short" + tag,
                     edited(_set("optimizer.progress.told", [[-20.0, -20.0, -20.0]]), sign),
                     extra=cmaes)  # fmt: skip
    yield resume("ga", "control: the untouched checkpoint", lambda p: None, control=True)
    yield resume("cmaes", "control: the untouched CMA-ES checkpoint", lambda p: None, control=True,
                 extra=cmaes)  # fmt: skip
    yield resume("ga", "control: a checkpoint written before checksums",
                 edited(lambda d: {k: v for k, v in d.items() if k != "checksum"}, False),
                 control=True)  # fmt: skip


# --- category: learner inputs (controller and critic files) ---------------------------------


def _actor_data(ctx: Context) -> dict[str, Any]:
    return json.loads((ctx.bases["controllers"] / "actor.json").read_text())


def _controllers(ctx: Context) -> dict[str, Callable[[Path], None]]:
    actor = _actor_data(ctx)
    critic = json.loads((ctx.bases["controllers"] / "critic.json").read_text())

    def write(data: dict[str, Any]) -> Callable[[Path], None]:
        return lambda path: path.write_text(json.dumps(data))

    swapped = {**actor, "inputs": actor["inputs"][::-1]}
    reversed_out = {**actor, "output": {**actor["output"],
                                        "singletons": actor["output"]["singletons"][::-1]}}  # fmt: skip
    renamed = json.loads(json.dumps(actor))
    renamed["output"]["singletons"][0]["name"] = "stop"
    rule = json.loads(json.dumps(actor))
    rule["rules"][0][0] = 2**70
    huge = json.loads(json.dumps(actor))
    huge["inputs"][1]["maximum"] = 10**400
    quad = json.loads(json.dumps(actor))
    quad["inputs"][0]["sets"][1]["quadruple"][0] = -(10**400)

    def duplicate_rules(path: Path) -> None:
        other = json.loads(json.dumps(actor))
        other["rules"] = [[0] * len(row) for row in other["rules"]]  # always forward
        text = json.dumps(actor)
        path.write_text(text[:-1] + ', "rules": ' + json.dumps(other["rules"]) + "}")

    return {
        "inputs swapped (d first)": write(swapped),
        "output singletons reversed": write(reversed_out),
        "an output singleton renamed": write(renamed),
        "a rule index of 2**70": write(rule),
        "an input maximum of 10**400": write(huge),
        "a quadruple value of -10**400": write(quad),
        "a duplicate rules key (the last one forged)": duplicate_rules,
        "nested 100000 deep": lambda p: p.write_text("[" * 100_000 + "]" * 100_000),
        "a FIFO": make_fifo,
        "a critic given as the actor": write(critic),
    }


def learner_input_tries(ctx: Context) -> Iterator[Callable[[], Result]]:
    """Controller files given to ``evaluate``, ``--init``, ``--template`` and ``--critic``."""
    critic = json.loads((ctx.bases["controllers"] / "critic.json").read_text())

    def attempt_for(name: str, damage: Callable[[Path], None], how: str) -> Callable[[], Result]:
        def attempt() -> Result:
            folder = ctx.scratch("controller")
            path = folder / "controller.json"
            path.write_text("{}")
            damage(path)
            timeout = FIFO_TIMEOUT_S if "FIFO" in name else TIMEOUT_S
            run_dir = folder / "run"
            if how == "evaluate":
                args = ["-m", "fuzzy_agent", "evaluate", str(path), "--episodes", "1"]
            elif how == "init":
                args = learner_args(run_dir, 1, 0, [], init=str(path))
            else:
                args = learner_args(run_dir, 1, 0, [f"--{how}", str(path)])
            done = ctx.run(args, timeout)
            outcome = refusal(done, ("controller.json",), how)
            if run_dir.exists() and any(run_dir.iterdir()) and done.returncode != 0:
                outcome = worst([outcome, ("mixed", "a run folder was written, then refused")])
            return Result("learner inputs", f"{how}: {name}", *outcome)

        return attempt

    for name, damage in _controllers(ctx).items():
        for how in ("evaluate", "template", "init"):
            if how == "init" and name in ("a FIFO",):
                continue  # --init is checked to be an existing regular file by the config
            yield attempt_for(name, damage, how)
    swapped_critic = {**critic, "inputs": critic["inputs"][::-1]}
    yield attempt_for("critic inputs swapped (d first)",
                      lambda p: p.write_text(json.dumps(swapped_critic)), "critic")  # fmt: skip
    yield attempt_for("a FIFO", make_fifo, "critic")
    yield attempt_for("nested 100000 deep",
                      lambda p: p.write_text("[" * 100_000 + "]" * 100_000), "critic")  # fmt: skip

    def control(how: str) -> Callable[[], Result]:
        def attempt() -> Result:
            folder = ctx.scratch("controller")
            source = ctx.bases["controllers"] / ("critic.json" if how == "critic" else "actor.json")
            path = folder / "controller.json"
            shutil.copy(source, path)
            if how == "evaluate":
                args = ["-m", "fuzzy_agent", "evaluate", str(path), "--episodes", "1"]
            else:
                args = learner_args(folder / "run", 1, 0, [f"--{how}", str(path)])
            done = ctx.run(args)
            ok = done.returncode == 0 and not has_traceback(done.stderr)
            return Result("learner inputs", f"control: {how} the handcrafted file",
                          "correct" if ok else "wrong", _last(done.stderr))  # fmt: skip

        return attempt

    for how in ("evaluate", "template", "critic"):
        yield control(how)


# --- category: locks ------------------------------------------------------------------------


def _lock_contents() -> dict[str, str | bytes]:
    live = {"pid": os.getpid(), "host": os.uname().nodename, "started": "2026-01-01T00:00:00",
            "command": "python -m x", "token": "abc", "process_start": None}  # fmt: skip
    return {
        "pid a string": json.dumps({**live, "pid": "1234"}),
        "pid 2**70": json.dumps({**live, "pid": 2**70}),
        "pid -1": json.dumps({**live, "pid": -1}),
        "pid 0": json.dumps({**live, "pid": 0}),
        "pid 1.5": json.dumps({**live, "pid": 1.5}),
        "pid true": json.dumps({**live, "pid": True}),
        "pid null": json.dumps({**live, "pid": None}),
        "host a number": json.dumps({**live, "host": 5}),
        "process_start a string": json.dumps({**live, "process_start": "x"}),
        "a key missing": json.dumps({k: v for k, v in live.items() if k != "token"}),
        "an extra key": json.dumps({**live, "owner": "me"}),
        "a JSON list": json.dumps([1, 2, 3]),
        "not JSON": "pid=1234",
        "binary": b"\xff\xfe\x00\x01" * 20,
        "empty": "",
        "nested 100000 deep": "[" * 100_000 + "]" * 100_000,
        "a duplicate pid key": json.dumps(live)[:-1] + ', "pid": 999999}',
    }


def lock_tries(ctx: Context) -> Iterator[Callable[[], Result]]:
    """A damaged ``.lock`` in a run folder, met by ``DirectoryLock`` and by ``fuzzy_agent train``."""

    def in_process(name: str, content: str | bytes | None, kind: str = "file",
                   expect: str = "refuse") -> Callable[[], Result]:  # fmt: skip
        def attempt() -> Result:
            from aibo_common.locks import DirectoryLock, DirectoryLockedError

            folder = ctx.scratch("lock")
            path = folder / ".lock"
            if kind == "dir":
                path.mkdir()
            elif isinstance(content, bytes):
                path.write_bytes(content)
            elif content is not None:
                path.write_text(content)
            lock = DirectoryLock(folder, "run directory")
            try:
                lock.acquire()
            except DirectoryLockedError as error:
                text = str(error)
                if expect == "take over":
                    return Result("locks", name, "wrong", text[:160])
                named = ".lock" in text and "\n" not in text
                return Result("locks", name, "clean" if named else "unclear", text[:160])
            except Exception as error:  # noqa: BLE001  (what the try is looking for)
                return Result("locks", name, "traceback", f"{type(error).__name__}: {error}"[:160])
            lock.release()
            if expect == "take over":
                return Result("locks", name, "correct", "taken over")
            return Result("locks", name, "silent", "the lock was taken over")

        return attempt

    for name, content in _lock_contents().items():
        yield in_process(name, content)
    yield in_process("a directory named .lock", None, kind="dir")
    dead = {"pid": 2**22 + 7, "host": os.uname().nodename, "started": "2026-01-01T00:00:00",
            "command": "python -m x", "token": "dead"}  # fmt: skip
    yield in_process("control: a stale lock of a dead pid", json.dumps(dead), expect="take over")

    def command(name: str, content: str | None, fifo: bool = False) -> Callable[[], Result]:
        def attempt() -> Result:
            run_dir = ctx.scratch("lockcmd") / "run"
            run_dir.mkdir()
            if fifo:
                os.mkfifo(run_dir / ".lock")
            else:
                (run_dir / ".lock").write_text(content or "")
            done = ctx.run(learner_args(run_dir, 1, 0, []),
                           FIFO_TIMEOUT_S if fifo else TIMEOUT_S)  # fmt: skip
            return Result("locks", f"fuzzy_agent train: {name}",
                          *refusal(done, (".lock",), "train"))  # fmt: skip

        return attempt

    contents = _lock_contents()
    for name in ("pid a string", "pid 2**70", "nested 100000 deep"):
        yield command(name, str(contents[name]))
    yield command("a FIFO named .lock", None, fifo=True)


# --- category: run.json, job folders and baselines.failures ----------------------------------


def _sb3_folder(ctx: Context) -> Path:
    folder = ctx.scratch("sb3") / "job"
    shutil.copytree(ctx.bases["sb3"], folder)
    return folder


def failures_tries(ctx: Context) -> Iterator[Callable[[], Result]]:
    """``baselines.failures`` and ``load_policy`` on an SB3 job folder with a damaged file."""
    run_info = json.loads((ctx.bases["sb3"] / "run.json").read_text())
    header = "seed,success,commands_to_ball,length,episode_return,fell\n"

    def write(name: str, text: str | bytes) -> Callable[[Path], None]:
        def damage(folder: Path) -> None:
            path = folder / name
            path.write_bytes(text) if isinstance(text, bytes) else path.write_text(text)

        return damage

    def foreign_model(folder: Path) -> None:
        (folder / "model.zip.sha256").unlink()

    def tampered(folder: Path) -> None:
        with (folder / "model.zip").open("ab") as stream:
            stream.write(b"\0")

    damages: dict[str, Callable[[Path], None]] = {
        "run.json without args": write("run.json", json.dumps({"hyperparams": {}})),
        "run.json args without algo": write("run.json", json.dumps({"args": {}})),
        "run.json with algo 'nope'": write("run.json", json.dumps({"args": {"algo": "nope"}})),
        "run.json with algo a list": write("run.json", json.dumps({"args": {"algo": ["dqn"]}})),
        "run.json hyperparams a string": write(
            "run.json", json.dumps({**run_info, "hyperparams": "x"})),
        "run.json env_kwargs 5": write(
            "run.json", json.dumps({**run_info, "hyperparams": {"env_kwargs": 5}})),
        "run.json not JSON": write("run.json", "{args: dqn"),
        "run.json binary": write("run.json", b"\xff\xfe\x00" * 30),
        "run.json nested 100000 deep": write("run.json", "[" * 100_000 + "]" * 100_000),
        "run.json a FIFO": lambda f: make_fifo(f / "run.json"),
        "job.json nested 100000 deep": write("job.json", "[" * 100_000 + "]" * 100_000),
        "job.json a duplicate agent key": write(
            "job.json", '{"config": {"agent": "dqn", "seed": 0, "agent": "random"}}'),
        "job.json seed a string": write("job.json", '{"config": {"agent": "dqn", "seed": "0"}}'),
        "job.json a FIFO": lambda f: make_fifo(f / "job.json"),
        "episodes.csv without the success column": write(
            "episodes.csv", "seed,length\n1000000,3\n"),
        "episodes.csv with a seed 'abc'": write(
            "episodes.csv", header + "abc,False,,3,0.25,False\n"),
        "episodes.csv with a row too short": write("episodes.csv", header + "1000000,False\n"),
        "episodes.csv binary": write("episodes.csv", b"\xff\xfe\x00" * 30),
        "episodes.csv a FIFO": lambda f: make_fifo(f / "episodes.csv"),
        "model.zip without a recorded SHA-256": foreign_model,
        "model.zip changed since saved": tampered,
        "model.zip.sha256 not a digest": write("model.zip.sha256", "hello model.zip\n"),
    }  # fmt: skip

    def failures(name: str, damage: Callable[[Path], None]) -> Callable[[], Result]:
        def attempt() -> Result:
            folder = _sb3_folder(ctx)
            damage(folder)
            before = snapshot(folder)
            timeout = FIFO_TIMEOUT_S if "FIFO" in name else TIMEOUT_S
            done = ctx.run(["-m", "baselines.failures", str(folder), "--limit", "1"], timeout)
            names = ("run.json", "job.json", "episodes.csv", "model.zip", str(folder))
            outcome = refusal(done, names, "failures")
            if snapshot(folder) != before:
                outcome = worst([outcome, ("mixed", "the job folder changed")])
            return Result("run.json and failures", f"baselines.failures: {name}", *outcome)

        return attempt

    for name, damage in damages.items():
        yield failures(name, damage)

    def advised() -> Result:
        """The refusal says to pass --trust-model: do so for a model without a record."""
        folder = _sb3_folder(ctx)
        foreign_model(folder)
        done = ctx.run(["-m", "baselines.failures", str(folder), "--limit", "1", "--trust-model"])
        ok = done.returncode == 0 and "failures of" in done.stdout
        return Result("run.json and failures", "--trust-model, as the refusal advises",
                      "correct" if ok else "wrong", _last(done.stderr or done.stdout))  # fmt: skip

    def honest() -> Result:
        folder = _sb3_folder(ctx)
        done = ctx.run(["-m", "baselines.failures", str(folder), "--limit", "1"])
        ok = done.returncode == 0 and "failures of" in done.stdout
        return Result("run.json and failures", "control: the honest job folder",
                      "correct" if ok else "wrong", _last(done.stderr or done.stdout))  # fmt: skip

    yield advised
    yield honest

    def load(name: str, damage: Callable[[Path], None]) -> Callable[[], Result]:
        def attempt() -> Result:
            from baselines.sb3.model_files import UntrustedModelError
            from baselines.sb3.policy import load_policy

            folder = _sb3_folder(ctx)
            damage(folder)
            try:
                load_policy(folder)
            except (UntrustedModelError, FileNotFoundError) as error:
                return Result(
                    "run.json and failures", f"load_policy: {name}", "clean", str(error)[:160]
                )
            except ValueError as error:
                named = "run.json" in str(error)
                return Result("run.json and failures", f"load_policy: {name}",
                              "clean" if named else "unclear", str(error)[:160])  # fmt: skip
            except Exception as error:  # noqa: BLE001  (what the try is looking for)
                return Result("run.json and failures", f"load_policy: {name}", "traceback",
                              f"{type(error).__name__}: {error}"[:160])  # fmt: skip
            return Result("run.json and failures", f"load_policy: {name}", "silent", "loaded")

        return attempt

    for name, damage in damages.items():
        if name.startswith("run.json") and "FIFO" not in name:
            yield load(name, damage)


# --- category: SB3 check-then-load race -----------------------------------------------------


def race_tries(ctx: Context, loads: int) -> Iterator[Callable[[], Result]]:
    """``load_policy`` while ``model.zip`` is swapped with a crafted zip every 3 ms."""
    from baselines.sb3.model_files import UntrustedModelError
    from baselines.sb3.policy import load_policy

    folder = _sb3_folder(ctx)
    good, bad = folder.parent / "good.zip", ctx.work / "bases" / "crafted.zip"
    shutil.copy(folder / "model.zip", good)
    marker = ctx.work / "bases" / "payload_ran"
    stop = threading.Event()

    def swapper() -> None:
        k = 0
        while not stop.is_set():
            source = (good, bad)[k % 2]
            temporary = folder / f".swap{k % 2}"
            shutil.copy(source, temporary)
            os.replace(temporary, folder / "model.zip")
            k += 1
            time.sleep(0.003)

    results: list[Result] = []
    thread = threading.Thread(target=swapper, daemon=True)
    thread.start()
    try:
        for k in range(loads):
            try:
                load_policy(folder)
                outcome, detail = "correct", "the saved model loaded"
            except UntrustedModelError as error:
                outcome, detail = "clean", str(error)[:120]
            except Exception as error:  # noqa: BLE001  (what the try is looking for)
                outcome, detail = "traceback", f"{type(error).__name__}: {error}"[:120]
            if marker.exists():
                os.rmdir(marker)
                outcome, detail = "silent", "the crafted zip's pickled payload ran"
            results.append(Result("sb3 race", f"load_policy {k}", outcome, detail))
    finally:
        stop.set()
        thread.join()
    for result in results:
        yield lambda result=result: result  # type: ignore[misc]


# --- category: compare ----------------------------------------------------------------------


def _report_core(out: Path) -> dict[str, list[dict[str, str]]]:
    core = {}
    for name in ("runs.csv", "summary.csv", "episodes.csv"):
        with (out / name).open(newline="") as stream:
            core[name] = [{k: v for k, v in row.items() if k != "wall_time_s"}
                          for row in csv.DictReader(stream)]  # fmt: skip
    return core


def _contradicts(out: Path) -> str | None:
    """Where the report's ``episodes.csv`` contradicts its ``runs.csv`` (None if nowhere)."""
    core = _report_core(out)
    for run in core["runs.csv"]:
        if run["status"] != "ok":
            continue
        episodes = [e for e in core["episodes.csv"]
                    if e["agent"] == run["agent"] and e["run_seed"] == run["seed"]]  # fmt: skip
        rate = sum(e["success"] == "True" for e in episodes) / max(len(episodes), 1)
        if not episodes or abs(rate - float(run["success_rate"])) > 1e-9:
            return f"{run['agent']}: runs.csv {run['success_rate']}, its episodes {rate:.3f}"
    return None


def compare_tries(ctx: Context) -> Iterator[Callable[[], Result]]:
    """``baselines.compare`` rerun over a results folder with a damaged job file."""
    base = ctx.bases["compare"]
    runs = sorted((base / "runs").iterdir())
    random_dir = next(r.name for r in runs if "__random__" in r.name)
    hand_dir = next(r.name for r in runs if "__handcrafted__" in r.name)
    reference = _report_core(base)

    def result_edit(edit: Callable[[dict[str, Any]], dict[str, Any]]) -> Callable[[Path], None]:
        def damage(out: Path) -> None:
            path = out / "runs" / random_dir / "result.json"
            path.write_text(json.dumps(edit(json.loads(path.read_text()))))

        return damage

    def evaluation(key: str, value: Any) -> Callable[[dict[str, Any]], dict[str, Any]]:
        def edit(d: dict[str, Any]) -> dict[str, Any]:
            d["evaluation"] = {**d["evaluation"], key: value}
            return d

        return edit

    def no_key(d: dict[str, Any]) -> dict[str, Any]:
        d["evaluation"] = {k: v for k, v in d["evaluation"].items() if k != "success_rate"}
        return d

    def episodes(out: Path) -> Path:
        return out / "runs" / random_dir / "episodes.csv"

    def truncate(out: Path) -> None:
        lines = episodes(out).read_text().splitlines(keepends=True)
        episodes(out).write_text("".join(lines[:-1]))

    def swap(out: Path) -> None:
        a, b = episodes(out), out / "runs" / hand_dir / "episodes.csv"
        text_a, text_b = a.read_text(), b.read_text()
        a.write_text(text_b)
        b.write_text(text_a)

    def flip(out: Path) -> None:
        episodes(out).write_text(episodes(out).read_text().replace("False", "True", 1))

    def drop_column(out: Path) -> None:
        rows = list(csv.reader(io.StringIO(episodes(out).read_text())))
        episodes(out).write_text("".join(",".join(row[:-1]) + "\n" for row in rows))

    def duplicate_status(out: Path) -> None:
        path = out / "runs" / random_dir / "result.json"
        data = json.loads(path.read_text())
        data["evaluation"]["success_rate"] = 1.0
        path.write_text(path.read_text().rstrip()[:-1] + ', "evaluation": '
                        + json.dumps(data["evaluation"]) + "}")  # fmt: skip

    def swap_results(out: Path) -> None:
        a = out / "runs" / random_dir / "result.json"
        b = out / "runs" / hand_dir / "result.json"
        text_a, text_b = a.read_text(), b.read_text()
        a.write_text(text_b)
        b.write_text(text_a)

    damages: dict[str, Callable[[Path], None]] = {
        "episodes.csv truncated by one row": truncate,
        "episodes.csv swapped with another job's": swap,
        "episodes.csv with one outcome flipped": flip,
        "episodes.csv without its last column": drop_column,
        "episodes.csv binary": lambda o: episodes(o).write_bytes(b"\xff\xfe\x00" * 40),
        "episodes.csv a directory": lambda o: (episodes(o).unlink(), episodes(o).mkdir()),  # type: ignore[func-returns-value]
        "episodes.csv a FIFO": lambda o: make_fifo(episodes(o)),
        "result.json without success_rate": result_edit(no_key),
        "result.json success_rate 'high'": result_edit(evaluation("success_rate", "high")),
        "result.json success_rate edited to 1.0": result_edit(evaluation("success_rate", 1.0)),
        "result.json success_rate NaN": result_edit(evaluation("success_rate", float("nan"))),
        "result.json success_rate 1e400": lambda o: (
            (o / "runs" / random_dir / "result.json").write_text(re.sub(
                r'"success_rate": [^,}]+', '"success_rate": 1e400',
                (o / "runs" / random_dir / "result.json").read_text(), count=1))),
        "result.json env_steps 10**40": result_edit(lambda d: {**d, "env_steps": 10**40}),
        "result.json a duplicate evaluation key (forged)": duplicate_status,
        "result.json nested 100000 deep": lambda o: (o / "runs" / random_dir / "result.json"
                                                     ).write_text("[" * 100_000 + "]" * 100_000),
        "result.json a FIFO": lambda o: make_fifo(o / "runs" / random_dir / "result.json"),
        "result.json swapped with another job's": swap_results,
        "result.json learning_curve ../../../../etc/passwd": result_edit(
            lambda d: {**d, "learning_curve": "../../../../etc/passwd"}),
        "result.json learning_curve a missing file": result_edit(
            lambda d: {**d, "learning_curve": "nothing.csv"}),
        "job.json removed": lambda o: (o / "runs" / random_dir / "job.json").unlink(),
    }  # fmt: skip

    def attempt_for(name: str, damage: Callable[[Path], None] | None) -> Callable[[], Result]:
        def attempt() -> Result:
            out = ctx.scratch("compare") / "out"
            shutil.copytree(base, out)
            if damage is not None:
                damage(out)
            timeout = FIFO_TIMEOUT_S * 3 if "FIFO" in name else TIMEOUT_S * 2
            done = ctx.run(["-m", "baselines.compare", *COMPARE, "--output-dir", str(out)],
                           timeout)  # fmt: skip
            label = name if damage is not None else "control: the untouched folder"
            if done.returncode is None:
                return Result("compare", label, "silent", "still running after the timeout")
            if has_traceback(done.stderr):
                return Result("compare", label, "traceback", _last(done.stderr))
            if done.returncode != 0:
                lines = message_lines(done.stderr)
                kind = "clean" if len(lines) == 1 else "unclear"
                return Result("compare", label, kind, " | ".join(lines)[:160])
            if _report_core(out) == reference:
                return Result("compare", label, "correct", "the report equals the honest one")
            contradiction = _contradicts(out)
            if contradiction:
                return Result("compare", label, "mixed", contradiction)
            return Result("compare", label, "silent", "the report differs from the honest one")

        return attempt

    for name, damage in damages.items():
        yield attempt_for(name, damage)
    yield attempt_for("control", None)


# --- category: read-only folders and a file for a folder -------------------------------------


def readonly_tries(ctx: Context) -> Iterator[Callable[[], Result]]:
    """A results or run folder made read-only mid-run; a file where a folder is expected."""
    can_drop = shutil.which("setpriv") is not None and os.geteuid() == 0
    category = "read-only and file-for-folder"

    def judge_readonly(label: str, done: Done) -> Result:
        if done.returncode is None:
            return Result(category, label, "silent", "still running after the timeout")
        if has_traceback(done.stderr):
            count = done.stderr.count("Traceback (most recent call last)")
            return Result(category, label, "traceback", f"{count} tracebacks; last: "
                          + _last(done.stderr))  # fmt: skip
        if done.returncode == 0:
            return Result(category, label, "silent", "exit 0 although nothing could be written")
        lines = [line for line in message_lines(done.stderr) if "error" in line.lower()]
        final = lines[-1] if lines else _last(done.stderr)
        blames_lock = ".lock" in final and "Permission denied" in final
        cause = "Permission denied" in final or "not writable" in final or "read-only" in final
        kind = "clean" if cause and not blames_lock else "unclear"
        return Result(category, label, kind, final[:160])

    def freeze_when(path: Path, folder: Path) -> Callable[[subprocess.Popen[str]], None]:
        def start(process: subprocess.Popen[str]) -> None:
            def watch() -> None:
                deadline = time.monotonic() + TIMEOUT_S
                while not path.exists() and process.poll() is None and time.monotonic() < deadline:
                    time.sleep(0.05)
                subprocess.run(["chmod", "-R", "a-w", str(folder)], check=False)

            threading.Thread(target=watch, daemon=True).start()

        return start

    def compare_readonly() -> Result:
        out = ctx.scratch("readonly") / "out"
        done = ctx.run(["-m", "baselines.compare", *COMPARE, "--output-dir", str(out)],
                       TIMEOUT_S * 2, setpriv=True,
                       on_start=freeze_when(out / "runs", out))  # fmt: skip
        subprocess.run(["chmod", "-R", "u+w", str(out)], check=False)
        return judge_readonly("compare: the results folder made read-only mid-run", done)

    def train_readonly() -> Result:
        run_dir = ctx.scratch("readonly") / "run"
        done = ctx.run(learner_args(run_dir, 4, 0, []), TIMEOUT_S, setpriv=True,
                       on_start=freeze_when(run_dir / "checkpoint.json", run_dir))  # fmt: skip
        subprocess.run(["chmod", "-R", "u+w", str(run_dir)], check=False)
        return judge_readonly("fuzzy_agent train: the run folder made read-only mid-run", done)

    if can_drop:
        yield compare_readonly
        yield train_readonly

    def file_for_folder(label: str, args: Callable[[Path], list[str]]) -> Callable[[], Result]:
        def attempt() -> Result:
            path = ctx.scratch("file") / "a_file"
            path.write_text("not a folder\n")
            done = ctx.run(args(path))
            outcome = refusal(done, (str(path),), label)
            if path.read_text() != "not a folder\n":
                outcome = worst([outcome, ("mixed", "the file was overwritten")])
            return Result(category, label, *outcome)

        return attempt

    sb3 = ["-m", "baselines.train", "--algo", "dqn", "--timesteps", "64", "--eval-episodes",
           "1", "--final-eval-episodes", "0", "--no-tensorboard"]  # fmt: skip
    yield file_for_folder("baselines.train --run-dir a file", lambda p: [*sb3, "--run-dir", str(p)])
    yield file_for_folder("baselines.train --output-dir a file",
                          lambda p: [*sb3, "--output-dir", str(p)])  # fmt: skip
    yield file_for_folder("fuzzy_agent train --run-dir a file",
                          lambda p: learner_args(p, 1, 0, []))  # fmt: skip
    yield file_for_folder("baselines.compare --output-dir a file",
                          lambda p: ["-m", "baselines.compare", *COMPARE, "--output-dir", str(p)])  # fmt: skip


# --- category: tools/results_diff.py --------------------------------------------------------


def results_diff_tries(ctx: Context) -> Iterator[Callable[[], Result]]:
    """``tools/results_diff.py`` on malformed report folders (and the published results)."""
    tool = str(ctx.root / "tools" / "results_diff.py")
    header = "agent,run_seed,seed,success,commands_to_ball,length,episode_return,fell\n"
    good = header + "hand,0,1000000,True,25,25,40.0,False\nhand,0,1000001,True,30,30,38.0,False\n"
    cases: dict[str, str | bytes | None] = {
        "no agent column": "run_seed,seed,success,commands_to_ball,length,episode_return,fell\n"
                           "0,1000000,True,25,25,40.0,False\n",
        "no episode_return column": "agent,run_seed,seed,success,commands_to_ball,length,fell\n"
                                    "hand,0,1000000,True,25,25,False\n",
        "a return 'abc'": header + "hand,0,1000000,True,25,25,abc,False\n",
        "a return 'nan'": header + "hand,0,1000000,True,25,25,nan,False\n",
        "no behaviour columns": "agent,episode_return\nhand,40.0\nhand,38.0\n",
        "a row too short": header + "hand,0,1000000\n",
        "a row too long": header + "hand,0,1000000,True,25,25,40.0,False,extra\n",
        "binary": b"\xff\xfe\x00\x01" * 30,
        "empty": "",
        "a field of 200000 characters": header + "hand,0," + "9" * 200_000 + ",True,25,25,40,False\n",
        "a directory named episodes.csv": None,
    }  # fmt: skip

    def attempt_for(name: str, content: str | bytes | None, first: bool) -> Callable[[], Result]:
        def attempt() -> Result:
            folder = ctx.scratch("diff")
            bad, honest = folder / "bad", folder / "good"
            bad.mkdir()
            honest.mkdir()
            (honest / "episodes.csv").write_text(good)
            path = bad / "episodes.csv"
            if content is None:
                path.mkdir()
            elif isinstance(content, bytes):
                path.write_bytes(content)
            else:
                path.write_text(content)
            pair = [str(bad), str(honest)] if first else [str(honest), str(bad)]
            done = ctx.run([tool, *pair], 30)
            where = "first" if first else "second"
            return Result("results_diff", f"{name} ({where} file)",
                          *refusal(done, (str(path), "episodes.csv"), "results_diff"))  # fmt: skip

        return attempt

    for name, content in cases.items():
        for first in (True, False):
            yield attempt_for(name, content, first)

    def fifo() -> Result:
        folder = ctx.scratch("diff")
        (folder / "bad").mkdir()
        os.mkfifo(folder / "bad" / "episodes.csv")
        (folder / "good").mkdir()
        (folder / "good" / "episodes.csv").write_text(good)
        done = ctx.run([tool, str(folder / "bad"), str(folder / "good")], FIFO_TIMEOUT_S)
        return Result("results_diff", "a FIFO named episodes.csv",
                      *refusal(done, ("episodes.csv",), "results_diff"))  # fmt: skip

    yield fifo

    def published(name: str) -> Callable[[], Result]:
        def attempt() -> Result:
            folder = ctx.root / "docs" / "results" / name
            done = ctx.run([tool, str(folder), str(folder)], 60)
            ok = done.returncode == 0 and "| agent |" in done.stdout
            return Result("results_diff", f"control: docs/results/{name} against itself",
                          "correct" if ok else "wrong", _last(done.stderr))  # fmt: skip

        return attempt

    for name in ("full", "twin", "pixels"):
        if (ctx.root / "docs" / "results" / name / "episodes.csv").is_file():
            yield published(name)


# --- the table ------------------------------------------------------------------------------

CATEGORIES: dict[str, Callable[..., Iterator[Callable[[], Result]]]] = {
    "resume": resume_tries,
    "learner inputs": learner_input_tries,
    "locks": lock_tries,
    "run.json and failures": failures_tries,
    "sb3 race": race_tries,
    "compare": compare_tries,
    "read-only and file-for-folder": readonly_tries,
    "results_diff": results_diff_tries,
}


def table(results: list[Result]) -> str:
    columns = ["tries", *(HEADINGS[o] for o in ("clean", "correct", "traceback", "silent",
                                                  "mixed", "unclear", "wrong"))]  # fmt: skip
    lines = ["| category | " + " | ".join(columns) + " |", "|---" * (len(columns) + 1) + "|"]
    totals: Counter[str] = Counter()
    for category in [*CATEGORIES, "all"]:
        chosen = results if category == "all" else [r for r in results if r.category == category]
        if not chosen:
            continue
        counts = Counter(r.outcome for r in chosen)
        if category != "all":
            totals.update(counts)
        cells = [len(chosen), *(counts[o] for o in ("clean", "correct", "traceback", "silent",
                                                     "mixed", "unclear", "wrong"))]  # fmt: skip
        name = f"**{category}**" if category == "all" else category
        lines.append(f"| {name} | " + " | ".join(str(c) for c in cells) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0] if __doc__ else "")
    parser.add_argument("--only", nargs="*", choices=list(CATEGORIES), default=None,
                        help="run only these categories")  # fmt: skip
    parser.add_argument("--workers", type=int, default=2, help="commands run at a time")
    parser.add_argument("--race-loads", type=int, default=300, help="load_policy calls raced")
    parser.add_argument("--details", action="store_true", help="print every try")
    parser.add_argument("--first", type=int, default=None,
                        help="only the first FIRST tries of each category (a smoke run)")  # fmt: skip
    parser.add_argument("--keep", type=Path, default=None, help="work in this folder, kept")
    args = parser.parse_args(argv)
    only = set(args.only or CATEGORIES)
    start = time.perf_counter()
    work = Path(args.keep or tempfile.mkdtemp(prefix="hostile_"))
    work.mkdir(parents=True, exist_ok=True)
    ctx = Context(work)
    try:
        make_bases(ctx, only)
        attempts: list[Callable[[], Result]] = []
        for name, make in CATEGORIES.items():
            if name in only:
                extra = (args.race_loads,) if name == "sb3 race" else ()
                attempts += list(make(ctx, *extra))[: args.first]
        with ThreadPoolExecutor(args.workers) as pool:
            results = list(pool.map(lambda attempt: attempt(), attempts))
    finally:
        subprocess.run(["chmod", "-R", "u+w", str(work)], check=False)
        if args.keep is None:
            shutil.rmtree(work, ignore_errors=True)
    if args.details:
        for r in results:
            print(f"{r.category} | {r.name} | {r.outcome} | {r.detail}")
        print()
    print(f"code: {ctx.root}; {len(results)} tries in {time.perf_counter() - start:.0f} s")
    print(table(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
