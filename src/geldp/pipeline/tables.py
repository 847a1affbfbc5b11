"""The one table writer of the pipeline: CSV, Markdown and HTML from one pandas frame.

Every table of ``results/`` is written by :func:`write` (or, for pages that hold
several tables, :func:`markdown` and :func:`html_page` directly): CSV by pandas, HTML by
``DataFrame.to_html`` inside one page template, Markdown by :func:`markdown` (cells:
floats as ``+.3g``, ``|`` escaped, one row per line).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd


def _cell(v: Any) -> str:
    if isinstance(v, float):
        v = "" if not math.isfinite(v) else f"{v:+.3g}"
    return str(v).replace("|", "\\|").replace("\n", " ")


def markdown(rows: Sequence[Mapping[str, Any]] | pd.DataFrame, columns: Sequence[str]) -> str:
    """A Markdown table of ``rows`` (dicts or a frame) with ``columns``."""
    if isinstance(rows, pd.DataFrame):
        rows = rows.to_dict("records")
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for r in rows:
        lines.append("| " + " | ".join(_cell(r.get(c, "")) for c in columns) + " |")
    return "\n".join(lines) + "\n"


def html_table(frame: pd.DataFrame, float_format: Callable[[float], str] | None = None, **kw) -> str:
    return frame.to_html(index=False, na_rep="", float_format=float_format, **kw)


def html_page(title: str, blocks: Iterable[str]) -> str:
    """An HTML page (the report embeds it) holding ``blocks`` (HTML fragments), one per line."""
    return (f"<html><head><meta charset='utf-8'><title>{title}</title></head><body>\n"
            + "".join(b if b.endswith("\n") else b + "\n" for b in blocks) + "</body></html>\n")


def write(frame: pd.DataFrame, *, csv: str | Path | None = None, md: str | Path | None = None,
          html: str | Path | None = None, md_columns: Sequence[str] | None = None, md_head: str = "",
          title: str | None = None, html_head: Sequence[str] = (), float_format: Callable[[float], str] | None = None,
          md_rows: Sequence[Mapping[str, Any]] | None = None) -> None:
    """Write ``frame`` as CSV, Markdown (``md_head`` then the table of ``md_columns``; the
    rows ``md_rows`` when they carry more precision than the frame) and HTML (a page titled
    ``title`` with the paragraphs ``html_head`` above the table, or the bare table)."""
    if csv is not None:
        frame.to_csv(csv, index=False)
    if md is not None:
        columns = list(md_columns or frame.columns)
        Path(md).write_text(md_head + markdown(md_rows if md_rows is not None else frame, columns))
    if html is not None:
        table = html_table(frame, float_format)
        text = table if title is None else html_page(title, [*html_head, table])
        Path(html).write_text(text)
