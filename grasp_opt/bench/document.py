"""A report as a list of blocks, written out as Markdown or as standalone HTML (no dependency).

Blocks: :class:`Heading`, :class:`Paragraph` (inline ``code`` and **bold**), :class:`Table`
(preceded by its one-line title, so reports diff cleanly; a ``|`` in a cell is escaped in
Markdown), :class:`Image`, :class:`Bullets` and :class:`Code` (preformatted text, such as a
traceback).
"""

from __future__ import annotations

import html
import re
from dataclasses import dataclass, field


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


@dataclass
class Document:
    title: str
    blocks: list = field(default_factory=list)

    def add(self, *blocks: object) -> None:
        self.blocks.extend(blocks)


def _align(table: Table) -> str:
    return table.align or "l" + "r" * (len(table.header) - 1)


def to_markdown(doc: Document) -> str:
    out = [f"# {doc.title}", ""]
    for b in doc.blocks:
        if isinstance(b, Heading):
            out += [f"{'#' * b.level} {b.text}", ""]
        elif isinstance(b, Paragraph):
            out += [b.text, ""]
        elif isinstance(b, Bullets):
            out += [f"* {item}" for item in b.items] + [""]
        elif isinstance(b, Table):
            out += [f"**{b.title}**", "", "| " + " | ".join(b.header) + " |",
                    "|" + "|".join("---:" if a == "r" else "---" for a in _align(b)) + "|"]
            out += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in b.rows] + [""]
        elif isinstance(b, Code):
            fence = "````" if "```" in b.text else "```"
            out += [f"{fence}text", b.text.rstrip("\n"), fence, ""]
        elif isinstance(b, Image):
            out += [f"![{b.alt}]({b.path})", ""]
    return "\n".join(out)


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
          "img{max-width:100%}p.t{font-weight:bold;margin-bottom:.2rem}pre{background:#f5f5f5;padding:.5rem;overflow-x:auto}")


def to_html(doc: Document) -> str:
    out = ["<!DOCTYPE html>", "<html><head><meta charset='utf-8'>", f"<title>{html.escape(doc.title)}</title>",
           f"<style>{_STYLE}</style></head><body>", f"<h1>{_inline(doc.title)}</h1>"]
    for b in doc.blocks:
        if isinstance(b, Heading):
            out.append(f"<h{b.level}>{_inline(b.text)}</h{b.level}>")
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
            out.append(f"<p><img src='{html.escape(b.path)}' alt='{html.escape(b.alt)}'></p>")
    out.append("</body></html>")
    return "\n".join(out) + "\n"
