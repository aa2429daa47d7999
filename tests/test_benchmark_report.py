"""The comparison's report pages: Ctrl-C at each stage still writes it; the HTML page in Chromium."""

from __future__ import annotations

import io
import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from _chromium import dump_dom

from baselines import agents as agents_module
from baselines.compare import PRESETS, main, run_comparison
from baselines.harness.contract import TrainOutcome, TrainRequest
from baselines.harness.html_page import PageSection, Replay, ReplayStep, write_page
from baselines.harness.jobs import Task, execute

REPORT_FILES = ("summary.md", "summary.txt", "comparison.md", "report.html", "episodes.csv")
MICRO = replace(PRESETS["micro"], agents=("random", "handcrafted", "privileged_bearing", "ppo"),
                final_eval_episodes=3)  # fmt: skip


@dataclass(frozen=True)
class StopAfter:
    """A backend that runs jobs in this process and hits Ctrl-C after ``finished`` of them."""

    finished: int
    order: Sequence[str] = ()

    def map_unordered(self, tasks: Sequence[Task]) -> Iterator[tuple[int, dict[str, Any]]]:
        ranked = sorted(
            range(len(tasks)),
            key=lambda k: (
                self.order.index(tasks[k][0].group) if tasks[k][0].group in self.order else 99,
                k,
            ),
        )
        for count, k in enumerate(ranked):
            if count == self.finished:
                raise KeyboardInterrupt
            yield k, execute(*tasks[k])


def interrupted_training(request: TrainRequest) -> TrainOutcome:
    """A trainer that writes part of its run, then gets Ctrl-C (mid-job)."""
    (request.run_dir / "learning_curve.csv").write_text("env_steps,success_rate\n0,0.0\n")
    raise KeyboardInterrupt


def check_report(folder: Path, finished: set[str]) -> str:
    for name in REPORT_FILES:
        assert (folder / name).is_file(), name
    summary = (folder / "summary.md").read_text()
    for path in folder.glob("*.*"):
        if path.suffix in (".md", ".txt", ".csv"):
            # A NaN printed as a word ("provenance.json" is not one).
            assert not re.search(r"\bnan\b", path.read_text().lower()), path.name
    rows = set(re.findall(r"^\| ([^|]+?) \| \d", summary, flags=re.M))
    labels = {agents_module.get_agent(a).label for a in finished}
    assert labels <= rows
    return summary


@pytest.mark.parametrize("stage", ["no job done", "one agent without successes", "mid-job"])
@pytest.mark.slow
def test_ctrl_c_at_each_stage_still_writes_the_report(
    stage: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    if stage == "no job done":
        backend, finished = StopAfter(0), set()
    elif stage == "one agent without successes":
        # Random reaches the ball in none of its 3 episodes: the commands figure has no box.
        backend, finished = StopAfter(1, order=("random",)), {"random"}
    else:
        spec = replace(agents_module.AGENTS["ppo"], train=interrupted_training)
        monkeypatch.setitem(agents_module.AGENTS, "ppo", spec)
        backend = StopAfter(3, order=("handcrafted", "privileged_bearing", "random", "ppo"))
        finished = {"handcrafted", "privileged_bearing", "random"}
    comparison = run_comparison(MICRO, tmp_path, verbose=0, backend=backend)
    assert comparison.run.interrupted
    done = {r["group"] for r in comparison.run.records if r["status"] == "ok"}
    assert done == finished
    summary = check_report(tmp_path, finished)
    page = (tmp_path / "report.html").read_text()
    assert "Not rendered for this report" in page  # no slow replays after Ctrl-C
    if stage == "one agent without successes":
        assert "n/a (no successful episode)" in summary
    if stage == "mid-job":
        # The paired table of what finished, against the handcrafted controller.
        assert "## Paired against Handcrafted FLC" in summary
        assert "Privileged: true bearing" in (tmp_path / "comparison.md").read_text()


def test_cli_ctrl_c_exits_130_with_the_report(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                              capsys: pytest.CaptureFixture[str]) -> None:  # fmt: skip
    import baselines.compare as compare

    monkeypatch.setattr(
        compare, "make_backend", lambda *a, **k: StopAfter(1, order=("handcrafted",))
    )
    status = main(["--preset", "micro", "--agents", "handcrafted", "ppo", "--output-dir",
                   str(tmp_path), "--verbose", "0"])  # fmt: skip
    assert status == 130
    assert "interrupted (Ctrl-C): 1 of 2 jobs finished" in capsys.readouterr().err
    check_report(tmp_path, {"handcrafted"})


def _png(colour: tuple[int, int, int]) -> bytes:
    from PIL import Image

    buffer = io.BytesIO()
    Image.new("RGB", (8, 6), colour).save(buffer, format="PNG")
    return buffer.getvalue()


def _gif() -> bytes:
    from PIL import Image

    frames = [Image.new("RGB", (8, 6), (i * 60, 0, 0)) for i in range(3)]
    buffer = io.BytesIO()
    frames[0].save(buffer, format="GIF", save_all=True, append_images=frames[1:], duration=200)
    return buffer.getvalue()


def images_loaded(page: Path, tmp_path: Path) -> tuple[str, list[str]]:
    """Chromium's DOM of ``page`` with a probe appended that counts the decoded images."""
    probe = tmp_path / "probe.html"
    probe.write_text(
        page.read_text().replace(
            "</body>",
            (
                "<script>window.addEventListener('load', () => { const imgs = [...document.images];"
                "document.body.setAttribute('data-images', imgs.length + '/' + imgs.filter("
                "i => i.complete && i.naturalWidth > 0).length); });</script></body>"
            ),
        )
    )
    return dump_dom(probe, "--virtual-time-budget=5000")


def test_the_page_renders_every_image_without_console_errors(tmp_path: Path) -> None:
    steps = (ReplayStep(1, "forward", 0.1, 40), ReplayStep(2, "left_turn", -0.25, 1500))
    section = PageSection("Task <x>", ["A **bold** `code` paragraph."],
                          [(["Agent", "Value"], [["PPO <b>", "+0.29 (-0.48 to +0.92)"]])],
                          [("a.png", _png((0, 128, 0)), "a figure")],
                          {"PPO": [Replay("typical episode", _gif(), steps, True, "reached")]},
                          {"Random": "no replay"})  # fmt: skip
    page = write_page(tmp_path / "report.html", "Comparison & co", [section])
    text = page.read_text()
    assert 'src="http' not in text and "<script" not in text  # self-contained, no script
    assert "PPO &lt;b&gt;" in text and "<strong>bold</strong>" in text
    dom, console = images_loaded(page, tmp_path)
    assert console == [], console
    assert 'data-images="2/2"' in dom
    assert "left_turn" in dom and "-0.250" in dom and "Random: no replay" in dom


@pytest.mark.render
@pytest.mark.slow
def test_micro_comparison_writes_a_page_with_replays_chromium_opens(tmp_path: Path) -> None:
    preset = replace(PRESETS["micro"], agents=("random", "handcrafted", "privileged_bearing", "ppo"),
                     final_eval_episodes=2)  # fmt: skip
    run_comparison(preset, tmp_path, verbose=0)
    page = tmp_path / "report.html"
    text = page.read_text()
    for name in ("paired.png", "aggregates.png", "profiles.png", "learning_curves.png"):
        assert f'data-name="{name}"' in text, name
    gifs = text.count('class="replay-gif"')
    assert gifs >= 3  # a typical episode of handcrafted, privileged_bearing and ppo
    assert "Random: random: no replay" in text or "no replay" in text
    dom, console = images_loaded(page, tmp_path)
    assert console == [], console
    total, loaded = map(int, re.search(r'data-images="(\d+)/(\d+)"', dom).groups())  # type: ignore[union-attr]
    assert total == loaded and total >= gifs + 4
    assert np.isfinite(total)


def _write_folder(folder: Path) -> None:
    """A tiny report folder: random, handcrafted, the true-bearing reference and a learner."""
    from aibo_common.files import write_csv_atomic

    episodes, curves = [], []
    commands = {"random": [None, None, 150, None], "handcrafted": [20, 30, 25, 25],
                "privileged_bearing": [18, 26, 22, 24], "ppo": [21, 30, 24, 27]}  # fmt: skip
    for agent, values in commands.items():
        for run_seed in (0, 1) if agent in ("random", "ppo") else (0,):
            for i, c in enumerate(values):
                c = c if c is None else c + run_seed
                episodes.append({"agent": agent, "run_seed": run_seed, "seed": 1_000_000 + i,
                                 "success": c is not None, "commands_to_ball": c,
                                 "length": c or 200, "episode_return": 1.0, "fell": False})  # fmt: skip
        if agent == "ppo":
            curves += [{"agent": agent, "seed": s, "env_steps": step, "success_rate": rate,
                        "mean_return": 1.0, "mean_commands_to_ball": 30.0 if rate else ""}
                       for s in (0, 1) for step, rate in ((0, 0.0), (500, 0.5), (1000, 1.0))]  # fmt: skip
    write_csv_atomic(folder / "episodes.csv", episodes, list(episodes[0]))
    write_csv_atomic(folder / "learning_curves.csv", curves, list(curves[0]))
    write_csv_atomic(folder / "summary.csv", [{"agent": "ppo", "label": "PPO"}], ["agent", "label"])


def test_a_published_folder_is_reanalysed_from_its_csv_files(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from baselines.comparison_report import main as reanalyse

    _write_folder(tmp_path)
    assert reanalyse([str(tmp_path), "--bootstrap-reps", "100"]) == 0
    comparison = (tmp_path / "comparison.md").read_text()
    # PPO's runs: +1 and +2 on average over the handcrafted controller's (0.5 + 1.5) / 2.
    assert "| PPO | 2 | 4 | +1.00 (" in comparison
    assert "| Privileged: true bearing |" not in comparison or "privileged_bearing" in comparison
    for name in ("paired.png", "aggregates.png", "profiles.png", "sample_efficiency.png"):
        assert (tmp_path / name).read_bytes().startswith(b"\x89PNG"), name
    assert "Not rendered for this report" in (tmp_path / "report.html").read_text()
    for argv, message in (([str(tmp_path / "none")], "episodes.csv not found"),
                          ([str(tmp_path), "--reference", "dqn"], "--reference 'dqn' has no episodes")):  # fmt: skip
        with pytest.raises(SystemExit) as exit_info:
            reanalyse(argv)
        assert exit_info.value.code == 2
        assert message in capsys.readouterr().err


def test_the_published_paired_table_is_what_the_code_computes() -> None:
    import csv

    from baselines.harness.paired import compare_all, episode_matrices

    full = Path(__file__).resolve().parents[1] / "docs" / "results" / "full"
    with (full / "episodes.csv").open(newline="") as stream:
        computed = {c.agent: c for c in compare_all(episode_matrices(list(csv.DictReader(stream))),
                                                    "handcrafted")}  # fmt: skip
    with (full / "paired.csv").open(newline="") as stream:
        published = list(csv.DictReader(stream))
    assert {row["agent"] for row in published} == set(computed)
    for row in published:
        c = computed[row["agent"]]
        assert float(row["commands_difference"]) == pytest.approx(c.commands.value, abs=1e-6)
        assert float(row["commands_difference_ci95_low"]) == pytest.approx(c.commands.low, abs=1e-6)
        assert row["verdict"] == c.verdict
