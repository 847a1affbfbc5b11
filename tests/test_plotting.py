"""The figures' shared mathtext parses (geldp.plotting.shared_mathtext_parses): in effect with
this matplotlib, one parse per label across renderers, and the same pixels and PDF bytes as
matplotlib's own per-renderer cache. The figures' layout (geldp.plotting.tight_layout): done
once, so that saving a PNG and a PDF draws the figure twice, with the same bytes as matplotlib's
extra layout pass."""

import io
from pathlib import Path

import pytest

from geldp import plotting

LABELS = [r"$t/\tau$", r"$\phi^{(b)}_{total} = \int_0^1 \Phi^{(b)} dZ$", r"$R_e/R$ = 1.25", r"$\alpha$ = 20"]


def figure_bytes() -> tuple[bytes, bytes]:
    """A small figure with math in its labels, legend and title at two font sizes, and in its
    log axis's tick labels, as PNG and PDF."""
    fig, ax = plotting.subplots(figsize=(3, 2), dpi=60)
    for i, lab in enumerate(LABELS):
        ax.plot([1, 2], [i + 1, 10 * i + 3], label=lab)
    ax.set_yscale("log")  # tick labels in mathtext: $\mathdefault{10^{0}}$
    ax.set_xlabel(LABELS[0], fontsize=11)
    ax.set_title(LABELS[1], fontsize=7)
    ax.legend(fontsize=6)
    return save_both(fig)


def save_both(fig) -> tuple[bytes, bytes]:
    """``fig`` as PNG and PDF, without the metadata that changes from run to run."""
    png, pdf = io.BytesIO(), io.BytesIO()
    fig.savefig(png, format="png", dpi=fig.dpi, metadata={"Software": None})
    fig.savefig(pdf, format="pdf", metadata={"CreationDate": None, "Producer": None, "Creator": None})
    return png.getvalue(), pdf.getvalue()


def test_the_shared_cache_is_in_effect_with_this_matplotlib():
    """Fails where a matplotlib upgrade changed the private function it wraps (the figures
    then fall back to matplotlib's own cache: correct, but slower)."""
    assert plotting.MATHTEXT_SHARED, "geldp.plotting could not share mathtext parses with this matplotlib"


def test_a_label_is_parsed_once_across_figures_and_renderers():
    from matplotlib import mathtext

    info = mathtext.MathTextParser._parse_cached.cache_info
    figure_bytes()
    before = info()
    figure_bytes()  # new renderers (Agg and PDF), the same labels: nothing parsed again
    after = info()
    assert after.misses == before.misses
    assert after.hits > before.hits + 2 * len(LABELS)


def test_shared_parses_draw_what_matplotlib_draws():
    shared = figure_bytes(), figure_bytes()  # the second from the cache alone
    try:
        assert plotting.shared_mathtext_parses(False) is False
        stock = figure_bytes()
    finally:
        assert plotting.shared_mathtext_parses(True)
    for got in shared:
        assert got[0] == stock[0], "PNG differs from matplotlib's own drawing"
        assert got[1] == stock[1], "PDF differs from matplotlib's own drawing"


# a custom math font set reads its fonts from rcParams (mathtext.it, ...), which the font
# properties do not hold; the size is in the font properties
@pytest.mark.parametrize("changed", [{"mathtext.it": "serif:italic"}, {"font.size": 14}])
def test_a_changed_math_setting_is_parsed_again(changed):
    import matplotlib

    base = {"mathtext.fontset": "custom"}
    with matplotlib.rc_context(base):
        before = figure_bytes()  # cached with the base settings
    with matplotlib.rc_context({**base, **changed}):
        shared = figure_bytes()
        try:
            plotting.shared_mathtext_parses(False)
            stock = figure_bytes()
        finally:
            plotting.shared_mathtext_parses(True)
    assert shared == stock
    assert shared != before


def test_a_figure_is_laid_out_once_and_saved_in_two_draws(tmp_path, monkeypatch):
    """A pipeline figure (one of its cases simulated, the others listed as missing) has no layout
    engine once made, so its PNG and PDF take one draw each; with matplotlib's placeholder engine
    (what Figure.tight_layout leaves) they take two each, for the same bytes."""
    import yaml
    from matplotlib.figure import Figure

    from geldp.engine.cases import case_parameters
    from geldp.engine.io import load, save_result
    from geldp.engine.simulation import simulate

    cfg = yaml.safe_load((Path(__file__).resolve().parents[1] / "config" / "config.yaml").read_text())
    name = "ch2_figure1"
    spec = cfg["figures"][name]
    case = spec["cases"][0]
    path = tmp_path / f"{case}.h5"
    options = {"n_gel": 8, "n_supernatant": 16, "n_output": 21, "t_end": 0.5, "profiles": "all"}
    save_result(path, simulate(case_parameters(case, options)), case)
    results = {case: load(path)}
    draws = []
    draw = Figure.draw
    monkeypatch.setattr(Figure, "draw", lambda fig, renderer: draws.append(fig) or draw(fig, renderer))

    fig = plotting.make_figure(name, results, spec, cfg["analysis"], dpi=60)
    assert fig.get_layout_engine() is None
    draws.clear()
    once = save_both(fig)
    assert len(draws) == 2
    fig.set_layout_engine("tight")
    fig.set_layout_engine("none")  # matplotlib's placeholder, as Figure.tight_layout leaves it
    draws.clear()
    assert save_both(fig) == once
    assert len(draws) == 4
