"""A Griffe extension for the API pages: the docstrings' reST markup as Markdown.

The packages' docstrings are Google style with some reStructuredText inside (Sphinx
roles such as ``:class:`~fuzzy_agent.actor.FuzzyActor``` and ``:math:`x```, and
``.. math::`` blocks), which mkdocstrings would show verbatim. Roles become inline code
(``~`` keeps the last name only, as Sphinx does) and math blocks become fenced LaTeX
blocks, so the formulas read as formulas without a network-loaded math renderer.
"""

from __future__ import annotations

import re
import textwrap
from typing import Any

import griffe

_ROLE = re.compile(r":(?:math|class|func|meth|mod|data|attr|obj|exc):`(~?)([^`]+)`")
_MATH_BLOCK = re.compile(r"^([ \t]*)\.\. math::[ \t]*\n((?:\1[ \t]+.*\n|[ \t]*\n)+)", re.MULTILINE)


def _role(match: re.Match[str]) -> str:
    text = match.group(2)
    return f"`{text.rsplit('.', 1)[-1] if match.group(1) else text}`"


def _math(match: re.Match[str]) -> str:
    indent, body = match.group(1), textwrap.dedent(match.group(2)).strip("\n")
    return f"{indent}```latex\n" + textwrap.indent(body, indent) + f"\n{indent}```\n\n"


def rst_to_markdown(text: str) -> str:
    """Rewrite reST roles and ``.. math::`` blocks of a docstring as Markdown."""
    return _ROLE.sub(_role, _MATH_BLOCK.sub(_math, text + "\n")).rstrip("\n")


class RestructuredTextToMarkdown(griffe.Extension):
    """Applies :func:`rst_to_markdown` to every docstring Griffe loads."""

    def on_instance(self, *, obj: griffe.Object, **kwargs: Any) -> None:
        """Rewrite the object's docstring in place."""
        if obj.docstring is not None:
            obj.docstring.value = rst_to_markdown(obj.docstring.value)
