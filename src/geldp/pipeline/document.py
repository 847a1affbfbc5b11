"""The reproduction document, ``results/reproduction.html``: what a physicist reads.

One self-contained page (every image embedded, no script, no external file: it opens offline
from any folder), built from the side-by-side headline (``results/tables/headline.json``),
the dashboard and every reading's figures:

1. the readings: what each reproduces, its predicted rows counted apart from the rows it was
   fitted to, and the dashboard;
2. where the paper's own numbers disagree with each other;
3. each reading's choice at every open point of the paper, and why;
4. the paper's claims in the paper's order, each with its sentences (quoted, with section and
   figure), every criterion with its rationale, and per reading our value, the outcome, what
   makes it marginal and, where it is not reproduced, the measured cause; then the claim's
   figure drawn under every reading, side by side.

Every number names the file it comes from: the reading's headline (``.../tables/headline.json``,
row key), the simulations the row reads and the counterfactual runs its cause tried.
Text is escaped everywhere (:mod:`geldp.pipeline.tables`).
"""

from __future__ import annotations

import base64
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from markupsafe import Markup, escape

from . import tables as T

STYLE = """
body { font-family: sans-serif; max-width: 84rem; margin: 1.5rem auto; padding: 0 1rem; line-height: 1.4; color: #222; }
table { border-collapse: collapse; margin: 0.6rem 0; font-size: 0.86rem; }
td, th { border: 1px solid #ccc; padding: 0.25rem 0.45rem; vertical-align: top; text-align: left; }
th { background: #f3f3f3; }
blockquote { margin: 0.4rem 0 0.2rem 0; padding: 0.3rem 0.8rem; border-left: 4px solid #90a4ae; background: #f7f9fa;
             font-family: serif; }
.where, .from { color: #666; font-size: 0.8rem; }
.criterion { margin: 0.5rem 0 0.2rem 0; }
.outcome { font-weight: bold; white-space: nowrap; }
.reproduced { color: #1b5e20; } .differs { color: #b71c1c; } .absent { color: #e65100; }
.fitted { color: #616161; } .not-computed { color: #757575; } .reported { color: #0d47a1; }
.marginal { color: #795548; font-size: 0.8rem; }
.figs { display: flex; flex-wrap: wrap; gap: 0.6rem; }
.figs figure { margin: 0; flex: 1 1 24rem; max-width: 40rem; }
.figs img, img.dashboard { width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.8rem; color: #444; }
section.claim { border-top: 2px solid #cfd8dc; margin-top: 1.6rem; padding-top: 0.4rem; }
"""

OUTCOME_HELP = ("Outcomes: reproduced (within the stated tolerance, or the check holds); differs; absent (the "
                "phenomenon the sentence is about does not occur: not reproduced); not computed (a run failed, or the "
                "runs cannot tell); fitted (the reading was fitted to this number: no prediction, counted apart); "
                "reported (a value the paper does not give).")


def _image(path: str | Path, alt: str, css: str = "") -> Markup:
    data = base64.b64encode(Path(path).read_bytes()).decode()
    return Markup("<img src='data:image/png;base64,{}' alt='{}'{}>").format(
        Markup(data), alt, Markup(f" class='{css}'") if css else Markup(""))


def _outcome(verdict: str) -> Markup:
    return Markup("<span class='outcome {}'>{}</span>").format(verdict.replace(" ", "-"), verdict)


def _quote(text: str) -> str:
    """A quote of the paper's LaTeX source made readable: math and commands as plain symbols."""
    import re

    out = re.sub(r"\\textbf\{([^}]*)\}", r"\1", text)
    for cmd, sym in (("\\tau", "τ"), ("\\phi", "φ"), ("\\Phi", "Φ"), ("\\nu", "ν"), ("\\alpha", "α"), ("\\chi", "χ"),
                     ("\\gamma", "γ"), ("\\Delta", "Δ"), ("\\eta", "η"), ("\\varepsilon", "ε"), ("\\mu", "μ"),
                     ("\\approx", "≈"), ("\\sim", "~"), ("\\gg", "≫"), ("\\gtrsim", "≳"), ("\\partial", "∂"),
                     ("\\equiv", "≡"), ("\\infty", "∞"), ("\\rightarrow", "→"), ("\\times", "×"), ("\\int", "∫"),
                     ("\\bar{p}", "p̄"), ("\\tilde", ""), ("\\lim", "lim"), ("\\mathbf", ""), ("\\text", ""),
                     ("\\,", " "), ("\\;", " "), ("~", " "), ("\\'{e}", "é"), ("--", "–")):
        out = out.replace(cmd, sym)
    out = re.sub(r"\\(?:ref|cite)\{([^}]*)\}", r"[\1]", out)
    out = out.replace("$", "").replace("{", "").replace("}", "").replace("\\", "")
    return " ".join(out.split())


def _row_sources(reading: str, row: Mapping[str, Any], runs: Mapping[str, str]) -> str:
    files = [f"results/readings/{reading}/tables/headline.json (row {row['key']})"]
    files += [f"results/readings/{reading}/sims/{c}.h5" for c in row.get("cases") or ()]
    for t in row.get("causes") or ():
        name = t.get("counterfactual")
        if name:
            files += [runs[run] for run in sorted(runs) if run.endswith("@" + name) and run.split("@")[0] in
                      (row.get("cases") or ())]
    return "from: " + ", ".join(dict.fromkeys(files))


def build(headline: Mapping[str, Any], per_reading: Mapping[str, Mapping[str, Any]], dashboard: str,
          figures: Mapping[str, Mapping[str, str]], figure_titles: Mapping[str, str]) -> str:
    """The document's HTML. ``headline``: results/tables/headline.json; ``per_reading``: each
    reading's headline.json; ``figures``: reading -> figure label -> its PNG; ``figure_titles``:
    label -> its description (:data:`geldp.report.FIGURES`)."""
    from ..study import claims as C
    from ..study.headline import claims_by_reading

    readings = list(headline["rows"])
    rows = {r: {row["key"]: row for row in headline["rows"][r]} for r in readings}
    runs = {r: per_reading[r].get("counterfactual_runs", {}) for r in readings}
    blocks: list[Any] = [
        T.heading("Reproduction of Katke & Kaplan, \"A hyperelastic theory for nonlinear hydrogel diffusiophoresis\"", 1),
        T.paragraph("The paper's claims, each judged on the paper's own sentences under three readings of its open "
                    "choices, with the paper's value, ours, the outcome, what makes a verdict marginal and, for every "
                    "claim a reading does not reproduce, the cause the pipeline measured (analysis choices within their "
                    "stated ranges, counterfactual runs with one choice changed, the other readings). " + OUTCOME_HELP),
        T.heading("The readings", 2, anchor="readings"),
        T.bullets(headline["summaries"]),
    ]
    frame = claims_by_reading(headline["rows"])
    frame.columns = [b if not a else a for a, b in frame.columns]
    blocks += [T.html_table(frame, table_id="claims-by-reading"),
               T.paragraph("predicted: the rows a reading was not fitted to; fitted rows are shown and counted apart."),
               T.heading("The claims at a glance", 2, anchor="dashboard"),
               _image(dashboard, "the claims dashboard", "dashboard")]
    blocks += [T.heading("The paper against itself", 2, anchor="paper"),
               T.paragraph("Where the paper's own numbers cannot hold together (a finding about the paper, not a verdict "
                           "on a reading):")]
    import pandas as pd

    blocks.append(T.html_table(pd.DataFrame(headline.get("paper_consistency") or []), table_id="paper-consistency"))
    blocks += [T.heading("Each reading's choices", 2, anchor="choices"),
               T.paragraph("Every open point of the paper (the project's notes, NOTES 1-10, the release time and the "
                           "engine's cap on J): the paper's words, each reading's values, why, and the published result "
                           "a choice was picked to match (the rows it decides are read as such)."),
               T.html_table(pd.DataFrame(headline.get("choices") or []), table_id="choices")]
    blocks.append(T.heading("The claims, in the paper's order", 2, anchor="claims"))
    for cid in C.PAPER_ORDER:
        blocks.append(_claim(C.CLAIMS[cid], readings, rows, runs, per_reading, figures, figure_titles))
    return T.html_page("Reproduction: the paper's claims under each reading",
                       [Markup("<style>") + Markup(STYLE) + Markup("</style>"), *blocks])


def _claim(claim, readings: Sequence[str], rows, runs, per_reading, figures, figure_titles) -> Markup:
    from ..study import claims as C

    parts: list[Any] = [T.heading(f"{claim.id}: {claim.text}", 3)]
    if not claim.in_notes:
        parts.append(Markup("<p class='where'>{}</p>").format(
            "a claim of the paper's Results with no row in the project's notes (NOTES.md)"))
    for quote in claim.quotes:
        parts.append(Markup("<blockquote>{}</blockquote><p class='where'>{}</p>").format(_quote(quote.text), quote.where))
    for entry in C.ROWS:
        if entry.claim != claim.id:
            continue
        shown = [r for r in readings if entry.key in rows[r]]
        if not shown:
            continue
        first = rows[shown[0]][entry.key]
        parts.append(Markup("<p class='criterion'><b>{}</b> (paper: {}). Criterion: {}. <i>Why:</i> {}</p>").format(
            first["quantity"], first["paper"], first["tolerance"] or "-", entry.rationale or "-"))
        head = Markup("<tr><th>reading</th><th>ours</th><th>outcome</th><th>marginal</th><th>cause (measured)"
                      "</th><th>note</th></tr>")
        body = Markup("").join(
            Markup("<tr id='{}'><td>{}</td><td>{}</td><td>{}</td><td class='marginal'>{}</td><td>{}</td>"
                   "<td>{}<div class='from'>{}</div></td></tr>").format(
                f"row-{r}-{entry.key}".replace(" ", "_"), r, row["ours"], _outcome(row["verdict"]), row.get("marginal", ""),
                row.get("cause", "") or ("-" if row["verdict"] not in ("differs", "absent") else ""),
                " ".join(x for x in (row.get("note", ""), row.get("caveat", "")) if x),
                _row_sources(r, row, runs[r]))
            for r in shown for row in [rows[r][entry.key]])
        parts.append(Markup("<table class='claim-rows'>") + head + body + Markup("</table>"))
    if claim.figure in figure_titles:
        figs = Markup("").join(
            Markup("<figure>{}<figcaption>{}: Fig. {} under reading {} (results/readings/{}/figures/{}.png)"
                   "</figcaption></figure>").format(_image(figures[r][claim.figure], f"{claim.figure}, {r}"), r,
                                                    claim.figure, r, r, claim.figure)
            for r in readings if claim.figure in figures.get(r, {}))
        parts.append(Markup("<p class='where'>{}</p>").format(figure_titles[claim.figure]))
        parts.append(Markup("<div class='figs'>") + figs + Markup("</div>"))
    return Markup("<section class='claim' id='claim-{}'>").format(claim.id) + Markup("").join(
        p if isinstance(p, Markup) else escape(p) for p in parts) + Markup("</section>")


def write(out: str | Path, headline_json: str | Path, reading_jsons: Sequence[str | Path], dashboard: str | Path,
          figures: Mapping[str, Mapping[str, str]], figure_titles: Mapping[str, str]) -> str:
    """Write ``out`` from the files the pipeline made; returns a one-line summary."""
    headline = json.loads(Path(headline_json).read_text())
    per = {}
    for path in reading_jsons:
        data = json.loads(Path(path).read_text())
        per[data["reading"]] = data
    html = build(headline, per, str(dashboard), figures, figure_titles)
    Path(out).write_text(html)
    return f"reproduction document: {len(headline['rows'])} readings, {len(html) / 1e6:.1f} MB"
