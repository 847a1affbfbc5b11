"""Text never becomes markup: the report's HTML pages escape labels, failure reasons and every
cell (geldp.pipeline.tables, a Jinja2 template with autoescaping), and the figures draw labels
and reasons as text, not as mathtext. The configuration check refuses markup in labels too
(tests/test_config_trust.py); these tests bypass it, as a hand-edited file or a reason
written by the engine would."""

import json
from pathlib import Path

import wfutil

from geldp.engine.errors import SimulationError
from geldp.engine.io import save_marker
from geldp.engine.parameters import Parameters
from geldp.pipeline import jobs
from geldp.pipeline import tables as T
from geldp.pipeline.job import Job, named

CONFIG = wfutil.base_config()
HOSTILE = "<img src=x onerror=alert(1)><script>alert(2)</script>"


def _marker(tmp_path: Path, case: str, reason: str) -> str:
    path = tmp_path / "sims" / f"{case}.h5"
    save_marker(path, case, {}, SimulationError(reason, 0.1, "parabolicity"))
    return str(path)


def test_headline_page_escapes_the_label_and_failure_reasons(tmp_path):
    sim = _marker(tmp_path, "s1_1M", HOSTILE)
    estimates = tmp_path / "parameters.json"
    estimates.write_text(json.dumps(Parameters().estimates()))
    out = {k: str(tmp_path / f"headline.{k}") for k in ("csv", "md", "json", "html")}
    params = named(analysis=CONFIG["analysis"], headline=CONFIG["headline"], figures=CONFIG["figures"],
                   reading="physical", label=HOSTILE, plan=None)
    jobs.headline(Job(named(sims=[sim], estimates=str(estimates)), named(**out), params, named(),
                      [str(tmp_path / "h.log")], 1, CONFIG))
    page = Path(out["html"]).read_text()
    assert "<img" not in page and "<script" not in page
    assert page.count("&lt;img src=x onerror=alert(1)&gt;") >= 3  # the reading line, the failure line
    # the Markdown table too, as a Markdown renderer (CommonMark + GitHub's tables, autolinks) shows it
    shown = _rendered(Path(out["md"]).read_text())
    assert "<img" not in shown and "<script" not in shown and "<a " not in shown, shown
    assert "onerror=alert(1)" in shown  # still there, as text


MARKDOWN_HOSTILE = ["[z](http://evil.example/)", "![i](http://evil.example/i.png)", HOSTILE, "<http://evil.example>",
                    "http://evil.example/bare", "www.evil.example", "`code`", "a | b", "*em* _em_ ~~s~~", "line\nbreak"]


def _rendered(text: str) -> str:
    from markdown_it import MarkdownIt

    return MarkdownIt("gfm-like").render(text)


def test_markdown_text_is_inert():
    """Every text that reaches a .md file (a cell, a label in a heading or a list) renders as the
    text it is: no link, no image, no raw HTML, no emphasis, no extra table cell, on one line."""
    for text in MARKDOWN_HOSTILE:
        cell = _rendered(T.markdown([{"a": text, "b": 1.0}], ["a", "b"]))
        assert "<a " not in cell and "<img" not in cell and "<script" not in cell and "<em>" not in cell, (text, cell)
        assert cell.count("<td>") == 2 and "<code>" not in cell and "<s>" not in cell, (text, cell)
        line = _rendered("* " + T.md_text(text))
        assert "<a " not in line and "<img" not in line and "<em>" not in line and "<code>" not in line, (text, line)


def test_the_readings_table_renders_a_label_as_text(tmp_path):
    """results/tables/readings.md and headline.md: a reading's label with a link and an image."""
    import pandas as pd

    from geldp.pipeline import render

    label = "[z](http://evil.example/) ![i](http://evil.example/i.png)"
    table = pd.DataFrame([["P1", "6.08", label, "reproduced"]],
                         columns=pd.MultiIndex.from_tuples([("", "id"), ("", "paper"), ("x", "ours"), ("x", "verdict")]))
    out = named(**{k: str(tmp_path / f"{k}.out") for k in ("csv", "md", "html", "json", "claims_csv", "claims_md",
                                                            "claims_html")})
    render.readings_headline(table, table, [f"reading x ({label}): 1 reproduced"], out)
    for key in ("md", "claims_md"):
        shown = _rendered(Path(out[key]).read_text())
        assert "<a " not in shown and "<img" not in shown and "evil.example" in shown, shown


def test_page_blocks_and_title_are_text_unless_built_as_markup():
    page = T.html_page("<b>t</b>", ["<script>x</script>", T.paragraph("a < b"), T.heading("<h>", 3),
                                    T.bullets(["<li>", "ok"])])
    assert "<script>" not in page and "<title>&lt;b&gt;t&lt;/b&gt;</title>" in page
    assert "<p>a &lt; b</p>" in page and "<h3>&lt;h&gt;</h3>" in page and "<li>&lt;li&gt;</li>" in page


def test_a_figure_draws_a_label_and_reasons_as_text(tmp_path):
    sim = _marker(tmp_path, "s1_1M", r"reason with $\frac{1$ math")
    summary = jobs.draw_figure("ch2_figure1", [sim], CONFIG["figures"]["ch2_figure1"], CONFIG["analysis"], 40,
                               str(tmp_path / "f.png"), str(tmp_path / "f.pdf"), {}, {}, label=r"$\frac{1$")
    assert "ch2_figure1" in summary and (tmp_path / "f.png").stat().st_size > 0 and (tmp_path / "f.pdf").exists()
