"""The one table writer of the pipeline: CSV, Markdown and HTML from one pandas frame.

Every table of ``results/`` is written by :func:`write` (or, for pages that hold
several tables, :func:`markdown` and :func:`html_page` directly): CSV by pandas, HTML by
``DataFrame.to_html`` (cells escaped) inside one Jinja2 page template with autoescaping,
Markdown by :func:`markdown` (cells: floats as ``+.3g``, text inert: :func:`md_text`, one row
per line).

Text never becomes markup: a page's title and every block that is a plain ``str`` are
escaped where they land; only :class:`markupsafe.Markup` passes through, and the helpers
here (:func:`html_table`, :func:`paragraph`, :func:`heading`, :func:`bullets`) build it
with their text arguments escaped. In Markdown, every table cell and every piece of text
that is not the writer's own goes through :func:`md_text`. Configuration text (a reading's
label), failure reasons and case names therefore reach a report page or a ``.md`` file as
text, whatever characters they hold.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd
from jinja2 import Environment
from markupsafe import Markup, escape

# the characters that make Markdown (CommonMark, GitHub's tables) of text: emphasis, code, links
# and images, raw HTML, table cells, strike-through; each is written backslash-escaped
_MD_SPECIAL = re.compile(r"([\\`*\[\]<>!|~]|(?<![A-Za-z0-9])_|_(?![A-Za-z0-9]))")  # "_" inside a word is text


def md_text(text: Any) -> str:
    """``text`` as inert Markdown: every character that would start markup escaped (a link, an
    image, raw HTML, emphasis, a table cell), URLs broken so that no autolink forms, on one line."""
    out = _MD_SPECIAL.sub(r"\\\1", " ".join(str(text).splitlines()))
    return out.replace("://", ":\\/\\/").replace("www.", "www\\.")


def _cell(v: Any) -> str:
    if isinstance(v, float):
        return "" if not math.isfinite(v) else f"{v:+.3g}"
    return md_text(v)


def markdown(rows: Sequence[Mapping[str, Any]] | pd.DataFrame, columns: Sequence[str]) -> str:
    """A Markdown table of ``rows`` (dicts or a frame) with ``columns``."""
    if isinstance(rows, pd.DataFrame):
        rows = rows.to_dict("records")
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for r in rows:
        lines.append("| " + " | ".join(_cell(r.get(c, "")) for c in columns) + " |")
    return "\n".join(lines) + "\n"


def html_table(frame: pd.DataFrame, float_format: Callable[[float], str] | None = None, **kw) -> Markup:
    """The frame as an HTML table (pandas escapes every cell)."""
    return Markup(frame.to_html(index=False, na_rep="", float_format=float_format, escape=True, **kw))


def paragraph(text: str, bold: bool = False, anchor: str | None = None) -> Markup:
    """``<p>text</p>`` (``text`` and ``anchor`` escaped)."""
    body = Markup("<b>{}</b>").format(text) if bold else escape(text)
    if anchor:
        return Markup("<p id='{}'>{}</p>").format(anchor, body)
    return Markup("<p>{}</p>").format(body)


def heading(text: str, level: int = 2, anchor: str | None = None) -> Markup:
    """``<hN>text</hN>`` (``text`` and ``anchor`` escaped)."""
    tag = f"h{int(level)}"
    if anchor:
        return Markup(f"<{tag} id='{{}}'>{{}}</{tag}>").format(anchor, text)
    return Markup(f"<{tag}>{{}}</{tag}>").format(text)


def bullets(lines: Iterable[str]) -> Markup:
    """An HTML list of ``lines`` (each escaped)."""
    return Markup("<ul>") + Markup("").join(Markup("<li>{}</li>").format(line) for line in lines) + Markup("</ul>")


_PAGE = Environment(autoescape=True, keep_trailing_newline=True).from_string(
    "<html><head><meta charset='utf-8'><title>{{ title }}</title></head><body>\n"
    "{% for block in blocks %}{{ block }}\n{% endfor %}</body></html>\n")


def html_page(title: str, blocks: Iterable[str | Markup]) -> str:
    """An HTML page (the report embeds it) holding ``blocks``, one per line: markup built by
    this module's helpers, or plain text, which is escaped (as is ``title``)."""
    return _PAGE.render(title=title, blocks=[b if isinstance(b, Markup) else escape(b) for b in blocks])


def write(frame: pd.DataFrame, *, csv: str | Path | None = None, md: str | Path | None = None,
          html: str | Path | None = None, md_columns: Sequence[str] | None = None, md_head: str = "",
          title: str | None = None, html_head: Sequence[str] = (), float_format: Callable[[float], str] | None = None,
          md_rows: Sequence[Mapping[str, Any]] | None = None) -> None:
    """Write ``frame`` as CSV, Markdown (``md_head`` then the table of ``md_columns``; the
    rows ``md_rows`` when they carry more precision than the frame) and HTML (a page titled
    ``title`` with the blocks ``html_head`` above the table, plain text escaped, or the bare
    table)."""
    if csv is not None:
        frame.to_csv(csv, index=False)
    if md is not None:
        columns = list(md_columns or frame.columns)
        Path(md).write_text(md_head + markdown(md_rows if md_rows is not None else frame, columns))
    if html is not None:
        table = html_table(frame, float_format)
        text = table if title is None else html_page(title, [*html_head, table])
        Path(html).write_text(text)
