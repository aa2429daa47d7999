"""One self-contained HTML page per comparison: tables, figures and replays, no external file.

:func:`write_page` writes a page from :class:`PageSection` objects: paragraphs, tables
(header and rows of text, ``**bold**`` allowed), figures (PNG bytes, embedded as base64
``data:`` URIs) and, per agent, :class:`Replay` GIFs with the table of every command
(command, ``theta``, ``d``). The page has no script and loads nothing from elsewhere, so
it opens anywhere, offline; CI opens it in headless Chromium and checks that every image
loads and the console stays empty.
"""

from __future__ import annotations

import base64
import html
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from aibo_common.files import write_text_atomic

STYLE = """
body { font-family: system-ui, sans-serif; margin: 1.5em auto; max-width: 1200px; color: #222; }
table { border-collapse: collapse; margin: 0.6em 0 1.2em; font-size: 0.85em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.5em; text-align: left; vertical-align: top; }
th { background: #eee; }
figure { margin: 1em 0; }
figcaption { font-size: 0.85em; color: #555; }
img { max-width: 100%; }
.replays { display: flex; flex-wrap: wrap; gap: 1em; }
.replay { border: 1px solid #ddd; padding: 0.5em; max-width: 560px; }
.warn { color: #a33; }
details { font-size: 0.8em; }
"""


@dataclass(frozen=True)
class ReplayStep:
    """One command of a replayed episode.

    Attributes:
        command_index: 1-based command number.
        command: The command's name.
        theta: ``theta`` after it (the head's pan target, rad).
        d: ``d`` after it (ball pixels).
    """

    command_index: int
    command: str
    theta: float
    d: int


@dataclass(frozen=True)
class Replay:
    """A rendered episode.

    Attributes:
        title: Its heading (what it shows).
        gif: The animation (GIF bytes): overview and robot's eye, captioned.
        steps: Every command.
        reproduced: Whether the replay is the stored episode (same length and outcome).
        outcome: One line on how it ended.
    """

    title: str
    gif: bytes
    steps: tuple[ReplayStep, ...]
    reproduced: bool = True
    outcome: str = ""


@dataclass
class PageSection:
    """One section of the page.

    Attributes:
        heading: Its heading.
        paragraphs: Text paragraphs (``**bold**`` and ``code`` in backticks allowed).
        tables: ``(header, rows)`` tables.
        figures: ``(name, png_bytes, caption)`` figures.
        replays: Per agent label, its replays.
        notes: Per agent label, a note on replays left out.
    """

    heading: str
    paragraphs: list[str] = field(default_factory=list)
    tables: list[tuple[Sequence[str], Sequence[Sequence[str]]]] = field(default_factory=list)
    figures: list[tuple[str, bytes, str]] = field(default_factory=list)
    replays: dict[str, list[Replay]] = field(default_factory=dict)
    notes: dict[str, str] = field(default_factory=dict)


def _inline(text: str) -> str:
    """Escaped text with ``**bold**`` and backtick code turned into tags."""
    escaped = html.escape(str(text))
    escaped = re.sub(r"\*\*(.+?)\*\*", r"<strong>\1</strong>", escaped)
    return re.sub(r"`(.+?)`", r"<code>\1</code>", escaped)


def data_uri(data: bytes, mime: str) -> str:
    """A ``data:`` URI of ``data``."""
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    head = "".join(f"<th>{_inline(h)}</th>" for h in header)
    body = "".join(
        "<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in row) + "</tr>" for row in rows
    )
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _replay(replay: Replay) -> str:
    steps = "".join(f"<tr><td>{s.command_index}</td><td>{html.escape(s.command)}</td>"
                    f"<td>{s.theta:+.3f}</td><td>{s.d}</td></tr>" for s in replay.steps)  # fmt: skip
    warning = ("" if replay.reproduced else
               '<p class="warn">The replay differs from the stored episode.</p>')  # fmt: skip
    return (
        f'<div class="replay"><h4>{_inline(replay.title)}</h4>'
        f'<img class="replay-gif" alt="{html.escape(replay.title)}" '
        f'src="{data_uri(replay.gif, "image/gif")}">'
        f"<p>{_inline(replay.outcome)}</p>{warning}"
        "<details><summary>every command: command, theta (rad), d (px)</summary>"
        f"<table><thead><tr><th>#</th><th>command</th><th>theta</th><th>d</th></tr></thead>"
        f"<tbody>{steps}</tbody></table></details></div>"
    )


def page_html(title: str, sections: Sequence[PageSection], footer: str = "") -> str:
    """The page's HTML."""
    parts = ['<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">',
             f"<title>{html.escape(title)}</title><style>{STYLE}</style></head><body>",
             f"<h1>{html.escape(title)}</h1>"]  # fmt: skip
    for section in sections:
        parts.append(f"<section><h2>{_inline(section.heading)}</h2>")
        parts += [f"<p>{_inline(p)}</p>" for p in section.paragraphs]
        parts += [_table(header, rows) for header, rows in section.tables]
        for name, png, caption in section.figures:
            parts.append(f'<figure><img alt="{html.escape(caption)}" data-name="{html.escape(name)}" '
                         f'src="{data_uri(png, "image/png")}"><figcaption>{_inline(caption)}'
                         "</figcaption></figure>")  # fmt: skip
        for label, replays in section.replays.items():
            parts.append(f"<h3>{_inline(label)}</h3>")
            if label in section.notes and section.notes[label]:
                parts.append(f"<p>{_inline(section.notes[label])}</p>")
            parts.append('<div class="replays">' + "".join(map(_replay, replays)) + "</div>")
        for label, note in section.notes.items():
            if label not in section.replays and note:
                parts.append(f"<p>{_inline(label)}: {_inline(note)}</p>")
        parts.append("</section>")
    if footer:
        parts.append(f"<footer><p>{_inline(footer)}</p></footer>")
    parts.append("</body></html>\n")
    return "\n".join(parts)


def write_page(
    path: str | Path, title: str, sections: Sequence[PageSection], footer: str = ""
) -> Path:
    """Write the page atomically."""
    return write_text_atomic(Path(path), page_html(title, sections, footer))


def figure_files(folder: Path, names: Mapping[str, str]) -> list[tuple[str, bytes, str]]:
    """The ``(name, png, caption)`` of each file of ``names`` that exists in ``folder``."""
    return [(name, (folder / name).read_bytes(), caption)
            for name, caption in names.items() if (folder / name).is_file()]  # fmt: skip
