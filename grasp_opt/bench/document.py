"""A report as a list of blocks, written out as Markdown or as standalone HTML (no dependency).

Blocks: :class:`Heading`, :class:`Paragraph` (inline ``code`` and **bold**), :class:`Table`
(preceded by its one-line title, so reports diff cleanly; a ``|`` in a cell is escaped in
Markdown), :class:`Image`, :class:`Bullets`, :class:`Code` (preformatted text, such as a
traceback) and :class:`Contents` (links to every heading of the document).

Headings are anchored by GitHub's rule (:func:`slug`), so the Markdown table of contents links
work where the report is rendered (GitHub, GitLab, most viewers) and the HTML headings carry the
same ids. The HTML page stands alone: :func:`to_html` embeds each image as a base64 data URI.
"""

from __future__ import annotations

import base64
import html
import re
from dataclasses import dataclass, field
from pathlib import Path


@dataclass(frozen=True)
class Heading:
    text: str
    level: int = 2


@dataclass(frozen=True)
class Paragraph:
    text: str


@dataclass(frozen=True)
class Bullets:
    items: tuple[str, ...]


@dataclass(frozen=True)
class Table:
    title: str
    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    align: str = ""  # one of "l"/"r" per column; default: first column left, the rest right


@dataclass(frozen=True)
class Code:
    text: str  # shown verbatim


@dataclass(frozen=True)
class Image:
    path: str  # relative to the report
    alt: str


@dataclass(frozen=True)
class Contents:
    """Links to the document's headings of level 2 to ``depth``, where this block stands."""

    depth: int = 2


@dataclass
class Document:
    title: str
    blocks: list = field(default_factory=list)

    def add(self, *blocks: object) -> None:
        self.blocks.extend(blocks)


def _align(table: Table) -> str:
    return table.align or "l" + "r" * (len(table.header) - 1)


def slug(text: str) -> str:
    """A heading's anchor by GitHub's rule: lower case, characters other than letters, digits,
    ``_``, ``-`` and spaces dropped (so inline-code backticks go), spaces as ``-``."""
    return re.sub(r"[^\w\- ]", "", text.strip().lower()).replace(" ", "-")


def anchors(doc: Document) -> dict[int, str]:
    """The anchor of each heading (by its index in ``doc.blocks``), a repeated one suffixed
    ``-1``, ``-2``, ... as GitHub does; the title's own anchor is taken first."""
    seen = {slug(doc.title): 1}
    out = {}
    for i, b in enumerate(doc.blocks):
        if isinstance(b, Heading):
            base = slug(b.text)
            n = seen.get(base, 0)
            out[i] = base if n == 0 else f"{base}-{n}"
            seen[base] = n + 1
    return out


def _contents(doc: Document, depth: int) -> list[tuple[int, str, str]]:
    """(level, text, anchor) of each heading the table of contents lists."""
    ids = anchors(doc)
    return [(b.level, b.text, ids[i]) for i, b in enumerate(doc.blocks) if isinstance(b, Heading) and 2 <= b.level <= depth]


def to_markdown(doc: Document) -> str:
    out = [f"# {doc.title}", ""]
    for b in doc.blocks:
        if isinstance(b, Contents):
            entries = _contents(doc, b.depth)
            if entries:
                out += ["**Contents**", ""] + [f"{'  ' * (lvl - 2)}* [{text}](#{a})" for lvl, text, a in entries] + [""]
        elif isinstance(b, Heading):
            out += [f"{'#' * b.level} {b.text}", ""]
        elif isinstance(b, Paragraph):
            out += [b.text, ""]
        elif isinstance(b, Bullets):
            out += [f"* {item}" for item in b.items] + [""]
        elif isinstance(b, Table):
            out += [f"**{b.title}**", "", markdown_table(b), ""]
        elif isinstance(b, Code):
            fence = "````" if "```" in b.text else "```"
            out += [f"{fence}text", b.text.rstrip("\n"), fence, ""]
        elif isinstance(b, Image):
            out += [f"![{b.alt}]({b.path})", ""]
    return "\n".join(out)


def markdown_table(table: Table) -> str:
    """The table alone as a GitHub-flavoured Markdown pipe table (no title), one line per row."""
    lines = ["| " + " | ".join(table.header) + " |", "|" + "|".join("---:" if a == "r" else "---" for a in _align(table)) + "|"]
    return "\n".join(lines + ["| " + " | ".join(_cell(c) for c in row) + " |" for row in table.rows])


def _cell(text: str) -> str:
    """A Markdown table cell: ``|`` escaped, line breaks as spaces."""
    return text.replace("|", "\\|").replace("\n", " ")


def _inline(text: str) -> str:
    s = html.escape(text, quote=False)
    s = re.sub(r"`([^`]+)`", r"<code>\1</code>", s)
    return re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", s)


_STYLE = ("body{font-family:system-ui,sans-serif;max-width:80rem;margin:2rem auto;padding:0 1rem;line-height:1.45}"
          "table{border-collapse:collapse;margin:.3rem 0 1.2rem}th,td{border:1px solid #ccc;padding:.2rem .5rem}"
          "th{background:#f3f3f3}td.r,th.r{text-align:right}code{background:#f5f5f5;padding:0 .2rem}"
          "img{max-width:100%}p.t{font-weight:bold;margin-bottom:.2rem}pre{background:#f5f5f5;padding:.5rem;overflow-x:auto}"
          "nav ul{list-style:none;padding-left:0}nav li.l3{padding-left:1.5rem}figure{margin:.5rem 0 1.2rem}"
          "figcaption{font-size:.85rem;color:#555}")


#: Media types of the images :func:`to_html` embeds, by file suffix.
_MEDIA_TYPES = {".png": "image/png", ".svg": "image/svg+xml", ".jpg": "image/jpeg", ".jpeg": "image/jpeg", ".gif": "image/gif"}


def data_uri(path: Path) -> str:
    """The file at ``path`` as a ``data:`` URI (base64), so a page needs no file beside it."""
    media = _MEDIA_TYPES.get(path.suffix.lower(), "application/octet-stream")
    return f"data:{media};base64,{base64.b64encode(path.read_bytes()).decode('ascii')}"


def to_html(doc: Document, base: Path | None = None) -> str:
    """The document as one HTML page. Images are embedded as data URIs read from ``base`` (the
    folder their paths are relative to; the current one when None); an image that cannot be
    read is shown as its alt text, never as a link to a file the page may be parted from."""
    folder = Path(".") if base is None else Path(base)
    ids = anchors(doc)
    out = ["<!DOCTYPE html>", "<html><head><meta charset='utf-8'>", f"<title>{html.escape(doc.title)}</title>",
           f"<style>{_STYLE}</style></head><body>", f"<h1 id='{slug(doc.title)}'>{_inline(doc.title)}</h1>"]
    for i, b in enumerate(doc.blocks):
        if isinstance(b, Contents):
            entries = _contents(doc, b.depth)
            if entries:
                items = "".join(f"<li class='l{lvl}'><a href='#{a}'>{_inline(text)}</a></li>" for lvl, text, a in entries)
                out.append(f"<nav><p class='t'>Contents</p><ul>{items}</ul></nav>")
        elif isinstance(b, Heading):
            out.append(f"<h{b.level} id='{ids[i]}'>{_inline(b.text)}</h{b.level}>")
        elif isinstance(b, Paragraph):
            out.append(f"<p>{_inline(b.text)}</p>")
        elif isinstance(b, Bullets):
            out.append("<ul>" + "".join(f"<li>{_inline(i)}</li>" for i in b.items) + "</ul>")
        elif isinstance(b, Table):
            align = _align(b)
            head = "".join(f"<th class='{a}'>{_inline(h)}</th>" for h, a in zip(b.header, align, strict=True))
            body = "".join("<tr>" + "".join(f"<td class='{a}'>{_inline(c)}</td>" for c, a in zip(row, align, strict=True)) + "</tr>"
                           for row in b.rows)
            out.append(f"<p class='t'>{_inline(b.title)}</p><table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")
        elif isinstance(b, Code):
            out.append(f"<pre>{html.escape(b.text.rstrip(chr(10)), quote=False)}</pre>")
        elif isinstance(b, Image):
            try:
                src = data_uri(folder / b.path)
            except OSError:
                out.append(f"<p><em>[figure missing: {html.escape(b.alt)}]</em></p>")
                continue
            # The caption names the file too, for whoever wants the figure on its own.
            out.append(f"<figure><img src='{src}' alt='{html.escape(b.alt)}'>"
                       f"<figcaption>{html.escape(b.alt)} (<code>{html.escape(b.path)}</code>)</figcaption></figure>")
    out.append("</body></html>")
    return "\n".join(out) + "\n"
