"""MkDocs hooks (``hooks:`` in mkdocs.yml).

Some pages under ``docs/`` link other pages by their path from the repository root
(``docs/baselines.md#...``), which the repository browser may resolve but MkDocs does
not; :func:`on_page_markdown` rewrites those links relative to the page, so the strict
build checks them like every other link.

The changelog is ``CHANGELOG.md`` at the repository's root, the file a release edits;
:func:`on_files` adds it to the site as ``changelog.md`` (its ``](docs/...)`` links
rewritten like the pages' below), so the site's copy cannot drift from it.

The formulas are typeset by KaTeX from a local copy, never a CDN: :func:`on_files` adds
Debian's ``libjs-katex`` (``/usr/share/javascript/katex``: the script, its auto-render
extension, the style sheet and its fonts) to the site under ``assets/katex/``, so
neither the build nor a reader's browser needs the network.
"""

from __future__ import annotations

import posixpath
import re
from pathlib import Path
from typing import Any

from mkdocs.exceptions import PluginError
from mkdocs.structure.files import File

KATEX = Path("/usr/share/javascript/katex")
"""Debian's KaTeX (``apt-get install libjs-katex``)."""
KATEX_FILES = ("katex.min.js", "katex.min.css", "contrib/auto-render.min.js")
"""What the pages load (``extra_javascript`` / ``extra_css`` in mkdocs.yml), besides the fonts."""
CHANGELOG = Path(__file__).resolve().parents[1] / "CHANGELOG.md"
"""The repository's changelog, published as the site's ``changelog.md``."""


def on_files(files: Any, config: Any) -> Any:
    """Add the changelog (``changelog.md``) and the local KaTeX (``assets/katex/...``)."""
    files.append(File.generated(config, "changelog.md", content=CHANGELOG.read_text()))
    if not (KATEX / "katex.min.js").is_file():
        raise PluginError(f"KaTeX is not installed at {KATEX}: apt-get install libjs-katex")
    sources = {name: KATEX / name for name in KATEX_FILES}
    sources["contrib/auto-render.min.js"] = KATEX / "contrib" / "auto-render.js"
    for font in sorted((KATEX / "fonts").glob("*.woff2")):
        sources[f"fonts/{font.name}"] = font
    for name, source in sources.items():
        files.append(
            File.generated(config, f"assets/katex/{name}", abs_src_path=str(source.resolve()))
        )
    return files


_ROOT_LINK = re.compile(r"\]\(docs/([^)#\s]+)(#[^)\s]*)?\)")


def on_page_markdown(markdown: str, page: Any, config: Any, files: Any) -> str:
    """Rewrite ``](docs/X.md)`` links to X relative to the page."""
    here = posixpath.dirname(page.file.src_uri)

    def relative(match: re.Match[str]) -> str:
        target = posixpath.relpath(match.group(1), here or ".")
        return f"]({target}{match.group(2) or ''})"

    return _ROOT_LINK.sub(relative, markdown)
