"""The docs site: generated pages are current, the strict build passes, a browser shows it."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path
from urllib.parse import unquote, urlparse

import imageio.v2 as imageio
import pytest
from _chromium import dump_dom

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(ROOT), "NO_MKDOCS_2_WARNING": "1"}


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("site")
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
        cwd=ROOT, env=ENV, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    return out


def test_generated_pages_are_up_to_date() -> None:
    done = subprocess.run(
        [sys.executable, "tools/docs_site.py", "pages", "--check"],
        cwd=ROOT, env=ENV, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stdout + done.stderr


def test_env_page_is_the_class_docstring() -> None:
    import envs

    page = (ROOT / "docs" / "envs" / "aibo_approach_ball.md").read_text()
    for heading in re.findall(r"^## .+$", envs.AiboApproachBallEnv.__doc__ or "", re.MULTILINE):
        assert heading in page
    assert '| `episode_ending` | str | `"absorbing"` |' in page


def test_episode_gif_is_an_animation() -> None:
    frames = imageio.mimread(ROOT / "docs" / "assets" / "episode.gif")
    assert len(frames) > 5 and frames[0].shape[0] >= 200
    assert any((a != b).any() for a, b in zip(frames, frames[1:]))


PAGES = {
    "index.html": ["AIBO approach-the-ball", "episode.gif"],
    "envs/aibo_approach_ball/index.html": [
        "Action Space",
        "Observation Space",
        "Episode End",
        "Arguments",
    ],
    "course/index.html": ["AIBO_GRADER_SEEDS", "python -m course.grade", "bubblewrap"],
    "course/a2/index.html": ['class="katex"', "eligibility traces"],
    "course/a4/index.html": ["reward-design pitfall", "hovers"],
    "api/learner/index.html": ["TDLearner", "next_generation"],
    "api/course/index.html": ["LockedEvaluationEnv", "make_results"],
    "api/baselines/index.html": ["compare_paired", "KeepBestOnValidation", "job_estimate"],
    "api/envs/index.html": ["TaskVariant", "greedy_policy", "evaluate_policy"],
    "tutorials/getting_started/index.html": ["Getting started", "report.html", "results/quick/"],
    "baselines/index.html": ["Published results", "The task suite", "full_mujoco"],
    "studies/index.html": ["Studies", "mutation_testing/", "learner_study/"],
    "studies/mutation_testing/index.html": ["2026-12-16 to 2026-12-17", "package stands"],
    "changelog/index.html": ["Keep a Changelog", "Unreleased", "versioning/"],
    "results/full/summary/index.html": ["Handcrafted FLC", "learning_curves.png"],
    "ray/index.html": ["ray start --head", "ASHA", "no-op job"],
}


@pytest.mark.parametrize("page", sorted(PAGES))
def test_browser_renders_page_without_errors_or_dead_links(site: Path, page: str) -> None:
    dom, console = dump_dom(site / page)
    assert console == [], console
    for text in PAGES[page]:
        assert text in dom, f"{text!r} missing from {page}"
    assert ":math:`" not in dom and ".. math::" not in dom and ":class:`" not in dom
    base = (site / page).parent
    for link in re.findall(r'(?:href|src)="([^"#?]+)', dom):
        parsed = urlparse(link)
        if parsed.scheme or link.startswith("//"):
            assert parsed.scheme in ("file", "data", "mailto", "https"), link
            continue
        target = (base / unquote(parsed.path)).resolve()
        assert target.exists(), f"{page} links {link}, missing from the site"


def test_gif_command_renders_an_episode(tmp_path: Path) -> None:
    import importlib.util

    spec = importlib.util.spec_from_file_location("docs_site", ROOT / "tools" / "docs_site.py")
    assert spec is not None and spec.loader is not None
    docs_site = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(docs_site)
    frames = imageio.mimread(docs_site.write_gif(tmp_path / "episode.gif"))
    shipped = imageio.mimread(ROOT / "docs" / "assets" / "episode.gif")
    assert len(frames) == len(shipped)  # the same episode: the command reproduces the file


def test_formulas_are_typeset_by_the_local_katex(site: Path) -> None:
    dom, console = dump_dom(site / "course" / "a2" / "index.html")
    assert console == [] and "katex-error" not in dom
    assert dom.count('class="katex"') >= 10  # every formula of the handout, typeset
    scripts = re.findall(r'<script[^>]* src="([^"]+)"', dom)
    assert any("assets/katex/katex.min.js" in s for s in scripts)
    assert not [s for s in scripts if urlparse(s).scheme]  # all local: no network to view it
    assert (site / "assets" / "katex" / "fonts").is_dir()
