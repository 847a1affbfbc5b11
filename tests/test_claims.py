"""The claims registry (geldp.study.claims) is the one place a claim is defined.

A newcomer adds a made-up claim as one registry entry, and without touching any other
file it appears in the headline table, as a column of the fidelity study's table, in
the caption of the figure it names, among the scan targets the configuration check
accepts, and among the calibration's residuals.
"""

from __future__ import annotations

import numpy as np
import pytest
import wfutil

from geldp import report
from geldp.study import claims as C
from geldp.study import fidelity as F
from geldp.study import headline as H

CFG = wfutil.base_config()


def _result(case, h, bound, params):
    t = np.linspace(0.0, 1.0, len(h))
    return {"status": "ok", "case": case, "t": t, "h": np.asarray(h, float),
            "series": {"bound_copper": np.asarray(bound, float)}, "profiles": {"Z": np.array([0.5])},
            "params": {"model": "II", "scenario": 1, "acid_fraction": 0.012, **params}, "solver_stats": {}}


@pytest.fixture
def made_up_claim(monkeypatch):
    """Claim X1: the 2 M strain rate is 0.9/tau (invented), shown by Fig. ch2_figure1."""
    claim = C.Claim("X1", "made up for this test: the 2 M strain rate is 0.9/tau", "ch2_figure1",
                    (C.Quote("it was invented by the test", "nowhere"),))
    number = C.Number("X1 2M", "X1", "s, 2 M (made up)", 0.9, "relative", lambda ev: ev.metric("s1_2M", "s"),
                      ("s1_2M",), fit=True)
    monkeypatch.setitem(C.CLAIMS, "X1", claim)
    monkeypatch.setattr(C, "ROWS", [*C.ROWS, number])  # the one edit a newcomer makes
    return number


def _evidence():
    h = 0.9 + 0.1 * np.sin(np.linspace(0.0, np.pi, 41))  # peak 1.0 at t = 0.5: s = (0.1/0.9)/0.5 = 0.222
    results = {"s1_2M": _result("s1_2M", h, np.exp(-20 * np.linspace(0, 1, 41)), {})}
    return H.evidence(results, {}, CFG["figures"], CFG["headline"], CFG["analysis"])


def test_a_new_claim_appears_everywhere(made_up_claim):
    ev = _evidence()
    # the headline table
    rows = H.evaluate(ev)
    (row,) = [r for r in rows if r["id"] == "X1"]
    assert row["quantity"] == "s, 2 M (made up)" and row["paper"] == "0.9"
    assert row["verdict"] == H.DIFFERS and row["ours"] == "0.2222"
    # the fidelity study: a column of its table, filled from the reading's summary
    summary = F.reading_summary("default", ev.results, {}, CFG["figures"], CFG["headline"], CFG["analysis"])
    assert "X1 2M" in F.table_columns()
    (table_row,) = F.table_rows([summary])
    assert table_row["X1 2M"] == "0.2222 x"
    assert F.paper_row()["X1 2M"] == "0.9"
    # "where we differ": the row, mapped back to the registry
    (diff,) = [d for d in F.differences(rows, [summary], []) if d["id"] == "X1"]
    assert diff["quantity"] == "s, 2 M (made up)"
    # the report: the caption of the figure the claim names, with its verdict
    text = report.caption("ch2_figure1", {"physical": H.verdict_summary(rows)})
    assert "**X1**" in text and "made up for this test" in text and "differs" in text
    # the configuration check accepts it as a scan target; the calibration fits it
    assert "X1 2M" in C.scan_targets()
    assert made_up_claim in C.numbers(fit=True)


def test_without_the_entry_nothing_knows_the_claim():
    """The control: the same checks fail without the registry entry (so the test can fail)."""
    rows = H.evaluate(_evidence())
    assert not [r for r in rows if r["id"] == "X1"]
    assert "X1 2M" not in F.table_columns() and "X1" not in report.caption("ch2_figure1", {})


def test_every_row_maps_back_to_its_entry():
    """Headline rows (as read back from headline.csv) map to their registry entry."""
    ev = _evidence()
    for row in H.evaluate(ev):
        entry = C.entry_for_row({"id": row["id"], "quantity": row["quantity"]})
        assert entry is not None and entry.key == row["key"], row


def test_paper_values_are_defined_once():
    """The parameter table takes the estimated parameters' paper values from the P rows."""
    table = {symbol: paper for symbol, _, paper, _, _ in C.PARAMETER_TABLE}
    assert table["gamma"] == C.entry("P1").paper and table["h0"] == C.entry("P4").paper
    assert C.entry("S1c ratio").paper == pytest.approx(C.entry("S1c 5M").paper / C.entry("S1c 1M").paper)


def _a1_evidence(t_end=1.0, order_at=None, released=True):
    """Scenario 1 at 1, 2, 5 M with force and strain-rate profiles stored at 0.1, 0.15, 0.25 (and
    more); the profiles grow with molarity, except at the time ``order_at`` (2 M > 1 M > 5 M);
    the bound copper decays (``released``) or stays."""
    t = np.unique(np.concatenate([np.linspace(0.0, t_end, 11), [x for x in (0.1, 0.15, 0.25) if x <= t_end]]))
    Z = np.linspace(0.05, 0.95, 10)
    results = {}
    for mol, scale in ((1, 1.0), (2, 2.0), (5, 5.0)):
        amp = np.full(len(t), scale)
        if order_at is not None:
            amp[np.isclose(t, order_at)] = {1: 2.0, 2: 3.0, 5: 1.0}[mol]
        prof = amp[:, None] * np.ones((len(t), len(Z)))
        bound = np.exp(-10 * t / max(t_end, 1e-9)) if released else np.ones(len(t))
        r = _result(f"s1_{mol}M", np.full(len(t), 0.9), bound, {"acid_fraction": 0.006 * mol})
        r["t"] = t
        r["profiles"] = {"Z": Z, "diffusiophoretic_force": prof, "strain_rate": prof}
        results[f"s1_{mol}M"] = r
    return H.evidence(results, {}, CFG["figures"], CFG["headline"], CFG["analysis"])


def test_a1_judges_every_time_the_paper_names():
    assert C.ENTRIES["A1"].evaluate(_a1_evidence()).outcome == C.REPRODUCED
    # right at t = 0.1, wrong at 0.15: the claim is about all three times
    j = C.ENTRIES["A1"].evaluate(_a1_evidence(order_at=0.15))
    assert j.outcome == C.DIFFERS and "t = 0.15 (not increasing)" in j.ours and "every t" in j.criterion


def test_a1_outside_the_simulated_window_is_not_computed():
    """overrides t_end = 1e-6: no stored time is 0.1; the row says so instead of judging t = 1e-6."""
    for released in (True, False):  # a window that short shows no release either: not "absent"
        j = C.ENTRIES["A1"].evaluate(_a1_evidence(t_end=1e-6, released=released))
        assert j.outcome == C.NOT_COMPUTED and "t = 0.1 lies outside the simulated window [0, 1e-06]" in j.note, j


def _paper_text():
    for path in (wfutil.ROOT.parent / "shared" / "paper" / "hyperelastic-gel-diffusiophoresis.tex",
                 wfutil.ROOT / "shared" / "paper" / "hyperelastic-gel-diffusiophoresis.tex"):
        if path.exists():
            return " ".join(path.read_text().split())
    return None


def test_every_claim_quotes_the_paper_verbatim():
    """Each claim's sentences are the paper's own words (its LaTeX source, whitespace aside), each
    criterion says why it judges them, and the document's order lists every claim once."""
    text = _paper_text()
    if text is None:
        pytest.skip("../shared/paper/hyperelastic-gel-diffusiophoresis.tex not found next to the repository")
    for claim in C.CLAIMS.values():
        assert claim.quotes, claim.id
        for quote in claim.quotes:
            assert " ".join(quote.text.split()) in text, (claim.id, quote.text[:80])
            assert quote.where
    assert all(e.rationale for e in C.ROWS if not getattr(e, "reported", False)), [
        e.key for e in C.ROWS if not e.rationale and not getattr(e, "reported", False)]
    assert sorted(C.PAPER_ORDER) == sorted(C.CLAIMS)


def test_the_paper_against_itself():
    """S1a and S1c with t_max >= tau_total imply a 5 M spike >= 0.22 H, against S1b's ~0.1 H."""
    rows = {r["molarity"]: r for r in C.paper_consistency()}
    assert rows["1 M"]["lower_bound"] == pytest.approx(0.44 * 0.9057 * 0.27)
    assert rows["5 M"]["lower_bound"] == pytest.approx(2.02 * 0.9057 * 0.12) and rows["5 M"]["lower_bound"] > 0.1 * 1.3
