"""MkDocs hooks (``hooks:`` in mkdocs.yml).

Some pages under ``docs/`` link other pages by their path from the repository root
(``docs/baselines.md#...``), which the repository browser may resolve but MkDocs does
not; :func:`on_page_markdown` rewrites those links relative to the page, so the strict
build checks them like every other link.
"""

from __future__ import annotations

import posixpath
import re
from typing import Any

_ROOT_LINK = re.compile(r"\]\(docs/([^)#\s]+)(#[^)\s]*)?\)")


def on_page_markdown(markdown: str, page: Any, config: Any, files: Any) -> str:
    """Rewrite ``](docs/X.md)`` links to X relative to the page."""
    here = posixpath.dirname(page.file.src_uri)

    def relative(match: re.Match[str]) -> str:
        target = posixpath.relpath(match.group(1), here or ".")
        return f"]({target}{match.group(2) or ''})"

    return _ROOT_LINK.sub(relative, markdown)
