"""Kill -9 soak: interrupted runs end byte-identical to uninterrupted ones, no orphans left.

Two targets, each run once uninterrupted (the reference) and once under repeated
``kill -9`` of the *parent* process at random moments, restarted by the same command
each time (``--resume`` for the learner) until it completes:

- ``train``: ``python -m fuzzy_agent train --workers 2`` on a small config
  (:data:`GENERATIONS_PER_KILL` generations per requested kill). Compared with
  the reference: ``actor.json``, ``initial_actor.json``, ``critic.json`` byte for byte,
  and ``log.csv`` and ``checkpoint.json`` without their wall-clock fields.
- ``compare``: ``python -m baselines.compare --preset micro --workers 2`` (every
  agent). Compared: every job's ``episodes.csv`` and the report's
  ``episodes.csv``, byte for byte.

After each kill it counts worker processes that outlived their parent by more than two
seconds (orphans; the workers must exit by themselves, ``aibo_common.processes``) and whether
the next start met the dead run's lock (recovered as stale, ``aibo_common.locks``). Prints one
line per target (a run that completes before all the requested kills ends the soak of
its target: the kills made are printed). Linux only (reads ``/proc``)::

    python benchmarks/kill_resume_soak.py --kills 20          # about 10 minutes
    python benchmarks/kill_resume_soak.py --target train --kills 3   # a smoke run
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from aibo_common.locks import LOCK_FILE

REPO = Path(__file__).resolve().parents[1]
TRAIN = ["--population", "4", "--trials", "1", "--seed", "3", "--budget-steps", "None",
         "--workers", "2", "--no-progress"]  # fmt: skip
GENERATIONS_PER_KILL = 10
"""The learner runs this many generations per requested kill (at least 20), so that the
kills, a few seconds apart, land before the run completes."""
COMPARE = ["--preset", "micro", "--workers", "2", "--verbose", "0"]


def descendants(pid: int) -> set[int]:
    """Live processes whose parent chain reaches ``pid`` (from /proc)."""
    parents: dict[int, int] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except (OSError, IndexError):
                continue
            if fields[0] != "Z":
                parents[int(entry.name)] = int(fields[1])
    found: set[int] = set()
    frontier = {pid}
    while frontier:
        frontier = {child for child, parent in parents.items() if parent in frontier} - found
        found |= frontier
    return found


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state != "Z"


def command_for(target: str, folder: Path, resume: bool, kills: int) -> list[str]:
    if target == "train":
        extra = ["--generations", str(max(20, GENERATIONS_PER_KILL * kills))]
        extra += ["--resume"] if resume else []
        return [sys.executable, "-m", "fuzzy_agent", "train", "--run-dir", str(folder),
                *TRAIN, *extra]  # fmt: skip
    return [sys.executable, "-m", "baselines.compare", *COMPARE, "--output-dir", str(folder)]


def run_once(target: str, folder: Path, kills: int) -> None:
    completed = subprocess.run(command_for(target, folder, False, kills), cwd=REPO,
                               capture_output=True, text=True)  # fmt: skip
    if completed.returncode != 0:
        raise SystemExit(f"reference {target} run failed:\n{completed.stderr[-2000:]}")


def soak(target: str, folder: Path, kills: int, rng: np.random.Generator) -> dict[str, int]:
    """Kill the parent ``kills`` times at random moments, restart until it completes."""
    counts = {"kills": 0, "starts": 0, "orphans": 0, "stale_locks": 0}
    low, high = (2.5, 7.0) if target == "train" else (4.0, 15.0)
    while True:
        resume = target == "train" and (folder / "checkpoint.json").exists()
        counts["stale_locks"] += (folder / LOCK_FILE).exists()
        process = subprocess.Popen(command_for(target, folder, resume, kills), cwd=REPO,
                                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)  # fmt: skip
        counts["starts"] += 1
        if counts["kills"] < kills:
            try:
                process.wait(timeout=float(rng.uniform(low, high)))
            except subprocess.TimeoutExpired:
                workers = descendants(process.pid)
                process.send_signal(signal.SIGKILL)
                process.wait()
                counts["kills"] += 1
                time.sleep(2.0)
                counts["orphans"] += sum(alive(p) for p in workers)
                continue
        _, err = process.communicate()
        if process.returncode != 0:
            raise SystemExit(f"{target} run failed after {counts['kills']} kills:\n{err[-2000:]}")
        return counts


def without_wall_time(text: str) -> str:
    rows = list(csv.DictReader(io.StringIO(text)))
    return json.dumps([{k: v for k, v in row.items() if k != "wall_time"} for row in rows])


def checkpoint_core(path: Path) -> str:
    data = json.loads(path.read_text())
    data.pop("wall_time")
    data.pop("checksum", None)  # a checksum over the content, wall times included
    for row in data["rows"]:
        row.pop("wall_time")
    return json.dumps(data, sort_keys=True)


def differences(target: str, reference: Path, soaked: Path) -> list[str]:
    """Names of the compared files that differ between the two folders."""
    if target == "train":
        exact = ["actor.json", "initial_actor.json", "critic.json"]
        differ = [n for n in exact if (reference / n).read_bytes() != (soaked / n).read_bytes()]
        if without_wall_time((reference / "log.csv").read_text()) != without_wall_time(
            (soaked / "log.csv").read_text()
        ):
            differ.append("log.csv")
        if checkpoint_core(reference / "checkpoint.json") != checkpoint_core(
            soaked / "checkpoint.json"
        ):
            differ.append("checkpoint.json")
        return differ
    names = sorted(str(p.relative_to(reference)) for p in reference.rglob("episodes.csv"))
    return [n for n in names if (reference / n).read_bytes() != (soaked / n).read_bytes()]


def main(argv: list[str] | None = None) -> int:
    """Run the soak; returns 1 if a soaked run differs from its reference or left orphans."""
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--target", choices=("train", "compare", "both"), default="both")
    parser.add_argument("--kills", type=int, default=20, help="kill -9 per target (>= 1)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the kill times")
    args = parser.parse_args(argv)
    if args.kills < 1:
        parser.error(f"--kills must be >= 1, got {args.kills}")
    if not Path("/proc/self/stat").exists():
        parser.error("needs Linux /proc")
    rng = np.random.default_rng(args.seed)
    bad = 0
    for target in ("train", "compare") if args.target == "both" else (args.target,):
        root = Path(tempfile.mkdtemp(prefix=f"soak_{target}_"))
        try:
            started = time.perf_counter()
            run_once(target, root / "reference", args.kills)
            counts = soak(target, root / "soaked", args.kills, rng)
            differ = differences(target, root / "reference", root / "soaked")
            bad += bool(differ) + counts["orphans"]
            print(
                f"{target}: {counts['kills']} kill -9 of the parent, {counts['starts']} starts, "
                f"{counts['stale_locks']} stale locks recovered, {counts['orphans']} orphaned "
                f"workers; result {'byte-identical' if not differ else 'DIFFERS: ' + ', '.join(differ)}"
                f" ({time.perf_counter() - started:.0f} s)",
                flush=True,
            )
        finally:
            shutil.rmtree(root, ignore_errors=True)
    return 1 if bad else 0


if __name__ == "__main__":
    os.environ.setdefault("MPLBACKEND", "Agg")
    sys.exit(main())
