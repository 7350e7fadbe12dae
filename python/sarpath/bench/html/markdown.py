"""The reports' Markdown as HTML: headings, paragraphs, bullet lists, pipe
tables and the inline marks they use (code, bold, italics, links). Only
what the reports write: they are made here, not by users, so the small
grammar is enough and the page needs no Markdown library.

A report's images are not embedded: the page draws its own (the flights in
3D, the box plots), and the report's PNG files would weigh more than the
rest of the page. Each becomes a link to the file, which works while the
page sits where `--html` wrote it."""

from __future__ import annotations

import html
import os
import re
from pathlib import Path

_INLINE = re.compile(r"\\([\\`*_\[\]()#+.!|-])|`([^`]+)`|\*\*(.+?)\*\*|(?<![\w*])\*(?!\s)(.+?)(?<!\s)\*(?![\w*])|\[([^\]]+)\]\(([^)\s]+)\)")
_IMAGE = re.compile(r"^!\[([^\]]*)\]\(([^)\s]+)\)$")
_RULE = re.compile(r"^\|?\s*:?-+:?\s*(\|\s*:?-+:?\s*)*\|?$")


def inline(text: str) -> str:
    """One line's inline marks as HTML, everything else escaped."""
    out, at = [], 0
    for m in _INLINE.finditer(text):
        out.append(html.escape(text[at:m.start()]))
        escaped, code, bold, italic, label, href = m.groups()
        if escaped is not None:
            out.append(html.escape(escaped))
        elif code is not None:
            out.append(f"<code>{html.escape(code)}</code>")
        elif bold is not None:
            out.append(f"<strong>{inline(bold)}</strong>")
        elif italic is not None:
            out.append(f"<em>{inline(italic)}</em>")
        else:
            out.append(f'<a href="{html.escape(href)}">{inline(label)}</a>')
        at = m.end()
    return "".join(out) + html.escape(text[at:])


def _cells(line: str) -> list[str]:
    body = line.strip()
    body = body[1:] if body.startswith("|") else body
    body = body[:-1] if body.endswith("|") and not body.endswith("\\|") else body
    return [c.strip() for c in re.split(r"(?<!\\)\|", body)]


def _table(lines: list[str]) -> str:
    """A pipe table: its header, its rule (`---:` aligns right) and its rows."""
    head, rule, rows = _cells(lines[0]), _cells(lines[1]), [_cells(x) for x in lines[2:]]
    align = ["right" if r.endswith(":") and not r.startswith(":") else
             "center" if r.startswith(":") and r.endswith(":") else "" for r in rule]

    attrs = [f' class="{a}"' if a else "" for a in align]

    def row(cells: list[str], tag: str) -> str:
        return "<tr>" + "".join(f"<{tag}{a}>{inline(c)}</{tag}>"
                                for c, a in zip(cells, attrs + [""] * len(cells))) + "</tr>"

    body = "\n".join(row(r, "td") for r in rows)
    return f"<table>\n<thead>{row(head, 'th')}</thead>\n<tbody>\n{body}\n</tbody>\n</table>"


def _image(alt: str, src: str, source: Path, page: Path) -> str:
    """A link to a report's figure, relative to the page."""
    target = (source.parent / src).resolve()
    rel = os.path.relpath(target, page.parent.resolve())
    return f'<p class="figure">Figure <a href="{html.escape(rel)}">{html.escape(alt or src)}</a> (PNG beside the report)</p>'


def to_html(text: str, source: Path, page: Path) -> str:
    """The Markdown report `text`, read from `source`, as the HTML of the
    page at `page` (the figures' links are relative to it)."""
    blocks: list[str] = []
    lines = text.split("\n")
    i = 0
    while i < len(lines):
        line = lines[i].rstrip()
        if not line.strip():
            i += 1
            continue
        heading = re.match(r"^(#{1,6})\s+(.*)$", line)
        image = _IMAGE.match(line.strip())
        if heading:
            level = len(heading.group(1))
            blocks.append(f"<h{level}>{inline(heading.group(2))}</h{level}>")
            i += 1
        elif image:
            blocks.append(_image(image.group(1), image.group(2), source, page))
            i += 1
        elif line.lstrip().startswith("|") and i + 1 < len(lines) and _RULE.match(lines[i + 1].strip()):
            end = i + 2
            while end < len(lines) and lines[end].lstrip().startswith("|"):
                end += 1
            blocks.append(_table(lines[i:end]))
            i = end
        elif re.match(r"^\s*[-*]\s+", line):
            items, i = _list(lines, i)
            blocks.append("<ul>\n" + "\n".join(f"<li>{inline(x)}</li>" for x in items) + "\n</ul>")
        else:
            end = i
            while end < len(lines) and lines[end].strip() and not _starts_block(lines[end]):
                end += 1
            end = max(end, i + 1)
            blocks.append("<p>" + inline(" ".join(x.strip() for x in lines[i:end])) + "</p>")
            i = end
    return "\n".join(blocks)


def _list(lines: list[str], i: int) -> tuple[list[str], int]:
    """A bullet list's items from line `i` (an item's continuation lines
    joined to it) and the line after the list."""
    items: list[str] = []
    while i < len(lines) and lines[i].strip():
        m = re.match(r"^\s*[-*]\s+(.*)$", lines[i])
        if m:
            items.append(m.group(1).strip())
        elif items and not _starts_block(lines[i]):
            items[-1] += " " + lines[i].strip()
        else:
            break
        i += 1
    return items, i


def _starts_block(line: str) -> bool:
    s = line.strip()
    return s.startswith(("#", "|")) or bool(_IMAGE.match(s)) or bool(re.match(r"^[-*]\s+", s))
