"""Text never becomes markup: the report's HTML pages escape labels, failure reasons and every
cell (geldp.pipeline.tables, a Jinja2 template with autoescaping), and the figures draw labels
and reasons as text, not as mathtext. The configuration check refuses markup in labels too
(tests/test_config_trust.py); these tests bypass it, as a hand-edited file or a reason
written by the engine would."""

import json
from pathlib import Path

import wfutil
import yaml

from geldp.engine.errors import SimulationError
from geldp.engine.io import save_marker
from geldp.engine.parameters import Parameters
from geldp.pipeline import jobs
from geldp.pipeline import tables as T
from geldp.pipeline.job import Job, named

CONFIG = yaml.safe_load((wfutil.ROOT / "config" / "config.yaml").read_text())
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
