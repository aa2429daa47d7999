"""The docs are a manual: a short README that works, a nav by what the reader wants, dated studies.

The strict MkDocs build (``tests/test_docs_site.py``) checks the site's links and anchors;
the README and the changelog are read on GitHub too, so their links are checked here, with
the anchors Python-Markdown's ``toc`` (what MkDocs uses) gives the target's headings.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path
from urllib.parse import unquote

import markdown
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
MANUAL = ["Home", "Tutorials", "How-to guides", "Reference", "Explanation", "Studies", "Changelog"]
LINK = re.compile(r"\]\(([^)\s]+)\)")


def fenced_blocks(text: str, language: str) -> list[str]:
    return re.findall(rf"^```{language}\n(.*?)^```", text, re.MULTILINE | re.DOTALL)


def anchors(page: Path) -> set[str]:
    md = markdown.Markdown(extensions=["toc", "tables", "fenced_code"])
    md.convert(page.read_text())

    def walk(tokens: list[dict[str, object]]) -> set[str]:
        ids: set[str] = set()
        for token in tokens:
            ids.add(str(token["id"]))
            ids |= walk(token["children"])  # type: ignore[arg-type]
        return ids

    return walk(md.toc_tokens)  # type: ignore[attr-defined]


def test_the_readme_is_short_and_starts_with_the_two_commands() -> None:
    text = README.read_text()
    assert len(text.splitlines()) <= 150
    first = text.split("```bash\n", 1)
    assert first[0].startswith("# ") and first[0].count("\n") <= 2  # the title, then the commands
    commands = fenced_blocks(text, "bash")[0].strip().splitlines()
    assert len(commands) == 2
    assert "pip install" in commands[0]
    assert commands[0].endswith("-m baselines.compare --preset quick")
    assert "-m pytest" in commands[1]
    # The main job needs no extra; the tests run as CI runs them, with the pinned versions.
    assert (
        "-e ." in commands[0] and "[dev]" not in commands[0] and "-c constraints.txt" in commands[0]
    )
    pytest = commands[1].split("&& ", 1)[1].replace("MUJOCO_GL=egl ", "")
    ci = (ROOT / ".ci" / "run").read_text()
    assert pytest in ci and "-c constraints.txt" in ci


def test_the_readme_example_runs(tmp_path: Path) -> None:
    (example,) = fenced_blocks(README.read_text(), "python")
    assert len(example.splitlines()) <= 20
    script = tmp_path / "readme_example.py"
    script.write_text(example)
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MUJOCO_GL": "egl"}
    done = subprocess.run(
        [sys.executable, str(script)], cwd=tmp_path, env=env, capture_output=True, text=True,
        timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-2000:]
    episode, evaluation = done.stdout.splitlines()
    success, commands = episode.split()
    assert success == "True" and 1 <= int(commands) <= 200
    rate, mean_commands = (float(v) for v in evaluation.split())
    assert rate == 1.0 and 20 < mean_commands < 35  # the handcrafted controller's figures


@pytest.mark.parametrize("name", ["README.md", "CHANGELOG.md"])
def test_the_links_of_the_pages_read_on_github_resolve(name: str) -> None:
    page = ROOT / name
    checked = 0
    for target in LINK.findall(page.read_text()):
        if re.match(r"[a-z]+:", target):
            continue  # https: and the like
        path, _, anchor = unquote(target).partition("#")
        resolved = (page.parent / path).resolve() if path else page
        assert resolved.exists(), f"{name} links {target}: no such file"
        if anchor:
            assert anchor in anchors(resolved), f"{name} links {target}: no such heading"
        checked += 1
    assert checked >= (10 if name == "README.md" else 3)


def nav_pages(items: list[object]) -> list[str]:
    pages: list[str] = []
    for item in items:
        value = next(iter(item.values())) if isinstance(item, dict) else item
        pages += nav_pages(value) if isinstance(value, list) else [str(value)]
    return pages


def test_the_nav_reads_as_a_manual_and_holds_every_handwritten_page() -> None:
    nav = yaml.safe_load((ROOT / "mkdocs.yml").read_text())["nav"]
    assert [next(iter(section)) for section in nav] == MANUAL
    pages = nav_pages(nav)
    docs = ROOT / "docs"
    handwritten = [p.relative_to(docs).as_posix() for p in sorted(docs.glob("*.md"))]
    handwritten += [p.relative_to(docs).as_posix() for p in sorted(docs.glob("*/*.md"))
                    if p.parent.name in ("tutorials", "studies", "api")]  # fmt: skip
    assert not set(handwritten) - set(pages), "pages missing from the nav"
    assert "changelog.md" in pages  # added from CHANGELOG.md by tools/mkdocs_hooks.py


def test_every_study_has_its_date_and_commit_in_its_first_line() -> None:
    studies = sorted((ROOT / "docs" / "studies").glob("*.md"))
    assert len(studies) >= 5
    for study in studies:
        if study.name == "index.md":
            continue
        first = study.read_text().splitlines()[0]
        assert first.startswith("# "), study.name
        assert re.search(r"\b20\d\d-\d\d-\d\d\b", first), f"{study.name}: no date in {first!r}"
        commits = re.findall(r"\b[0-9a-f]{7,40}\b", first)
        assert commits, f"{study.name}: no commit in {first!r}"
        if full_history():
            for commit in commits:  # each names a commit of the history
                done = subprocess.run(
                    ["git", "cat-file", "-e", f"{commit}^{{commit}}"], cwd=ROOT, capture_output=True
                )
                assert done.returncode == 0, f"{study.name}: {commit} is no commit"


def full_history() -> bool:
    """Whether the checkout has the whole history (not a shallow clone, not an sdist)."""
    done = subprocess.run(
        ["git", "rev-parse", "--is-shallow-repository"], cwd=ROOT, capture_output=True, text=True
    )
    return done.returncode == 0 and done.stdout.strip() == "false"
