"""A small document model rendered to one self-contained HTML file and to Markdown.

The same :class:`Document` gives ``report.html`` (figures embedded as base64
PNG, inline CSS, no remote ``src``/``href``/``url()``; every string escaped with
:func:`html.escape`) and ``report.md`` (figures referenced as
``figures/<name>.png``), so both carry the same content.
"""

from __future__ import annotations

import base64
import html
import re
from dataclasses import dataclass, field

from ccrobot.errors import ConfigError


@dataclass(frozen=True)
class Para:
    text: str


@dataclass(frozen=True)
class Code:
    text: str


@dataclass(frozen=True)
class Link:
    """A link to a file inside the output directory (relative path only)."""

    text: str
    href: str

    def __post_init__(self) -> None:
        if re.match(r"^\s*([a-zA-Z][a-zA-Z0-9+.-]*:|//|/)", self.href) or ".." in self.href.split(
            "/"
        ):
            raise ConfigError(
                f"report link {self.href!r} must be a relative path inside the output directory"
            )


Cell = str | Link


@dataclass(frozen=True)
class Table:
    header: list[str]
    rows: list[list[Cell]]
    verdict_column: int | None = None


@dataclass(frozen=True)
class Fig:
    name: str
    caption: str
    png: bytes


Block = Para | Code | Table | Fig


@dataclass
class Section:
    title: str
    blocks: list[Block] = field(default_factory=list)
    level: int = 2


@dataclass
class Document:
    title: str
    sections: list[Section] = field(default_factory=list)

    def figures(self) -> list[Fig]:
        return [b for s in self.sections for b in s.blocks if isinstance(b, Fig)]


# ----------------------------------------------------------------------------- Markdown
def _md_cell(c: Cell) -> str:
    if isinstance(c, Link):
        return f"[{_md_text(c.text)}]({c.href})"
    return _md_text(c).replace("|", "\\|").replace("\n", " ")


def _md_text(s: str) -> str:
    """Plain text for Markdown: no raw HTML (``<``) and no inline link (``](``), e.g. a run
    name ``[x](javascript:…)`` would otherwise render as a link."""
    return s.replace("<", "&lt;").replace("](", "]\\(")


def to_markdown(doc: Document) -> str:
    out = [f"# {_md_text(doc.title)}", ""]
    for s in doc.sections:
        out += [f"{'#' * s.level} {_md_text(s.title)}", ""]
        for b in s.blocks:
            if isinstance(b, Para):
                out += [_md_text(b.text), ""]
            elif isinstance(b, Code):
                fence = "````" if "```" in b.text else "```"
                out += [fence, b.text.rstrip("\n"), fence, ""]
            elif isinstance(b, Table):
                out.append("| " + " | ".join(_md_cell(h) for h in b.header) + " |")
                out.append("|" + "---|" * len(b.header))
                for r in b.rows:
                    out.append("| " + " | ".join(_md_cell(c) for c in r) + " |")
                out.append("")
            elif isinstance(b, Fig):
                out += [
                    f"![{_md_cell(b.name)}](figures/{b.name}.png)",
                    "",
                    f"*{_md_text(b.caption)}*",
                    "",
                ]
    return "\n".join(out).rstrip() + "\n"


# ----------------------------------------------------------------------------- HTML
_CSS = """
body { font-family: system-ui, -apple-system, Segoe UI, Helvetica, Arial, sans-serif; max-width: 1100px;
       margin: 2em auto; padding: 0 1em; color: #222; line-height: 1.45; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2em; }
table { border-collapse: collapse; margin: 1em 0; font-size: .85em; }
th, td { border: 1px solid #ccc; padding: .3em .5em; vertical-align: top; text-align: left; }
th { background: #f2f2f2; }
td.PASS { background: #d9f2d9; font-weight: bold; } td.FAIL { background: #f8d0d0; font-weight: bold; }
td.PARTIAL { background: #fbecc4; font-weight: bold; }
figure { margin: 1.5em 0; } figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { font-size: .9em; color: #444; margin-top: .4em; }
pre { background: #f7f7f7; padding: .7em; overflow-x: auto; font-size: .8em; }
"""


def _esc(s: str) -> str:
    return html.escape(str(s), quote=True)


def _html_cell(c: Cell) -> str:
    if isinstance(c, Link):
        return f'<a href="{_esc(c.href)}">{_esc(c.text)}</a>'
    return _esc(c)


def to_html(doc: Document) -> str:
    """One self-contained HTML page (figures as ``data:image/png;base64``)."""
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{_esc(doc.title)}</title>",
        f"<style>{_CSS}</style></head><body>",
        f"<h1>{_esc(doc.title)}</h1>",
    ]
    for s in doc.sections:
        lvl = min(max(s.level, 2), 6)
        anchor = re.sub(r"[^a-z0-9]+", "-", s.title.lower()).strip("-")
        parts.append(f'<h{lvl} id="{_esc(anchor)}">{_esc(s.title)}</h{lvl}>')
        for b in s.blocks:
            if isinstance(b, Para):
                parts.append(f"<p>{_esc(b.text)}</p>")
            elif isinstance(b, Code):
                parts.append(f"<pre>{_esc(b.text)}</pre>")
            elif isinstance(b, Table):
                rows = [
                    "<table>",
                    "<tr>" + "".join(f"<th>{_esc(h)}</th>" for h in b.header) + "</tr>",
                ]
                for r in b.rows:
                    cells = []
                    for i, c in enumerate(r):
                        word = c.split(" ", 1)[0] if isinstance(c, str) else None
                        cls = (
                            f' class="{_esc(word)}"'
                            if i == b.verdict_column and word in ("PASS", "FAIL", "PARTIAL")
                            else ""
                        )
                        cells.append(f"<td{cls}>{_html_cell(c)}</td>")
                    rows.append("<tr>" + "".join(cells) + "</tr>")
                rows.append("</table>")
                parts.append("\n".join(rows))
            elif isinstance(b, Fig):
                data = base64.b64encode(b.png).decode("ascii")
                parts.append(
                    f'<figure id="fig-{_esc(b.name)}"><img alt="{_esc(b.name)}" src="data:image/png;base64,{data}">'
                    f"<figcaption>{_esc(b.caption)}</figcaption></figure>"
                )
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"
