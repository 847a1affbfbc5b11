"""The figures' layout (geldp.plotting.common.tight_layout): done once, so that saving a PNG and
a PDF draws the figure twice, with the same bytes as matplotlib's extra layout pass; figures
drawn in threads of one process, one at a time (geldp.plotting.common.LOCK)."""

import io

from geldp.plotting import common, paper

LABELS = [r"$t/\tau$", r"$\phi^{(b)}_{total} = \int_0^1 \Phi^{(b)} dZ$", r"$R_e/R$ = 1.25", r"$\alpha$ = 20"]


def figure_bytes() -> tuple[bytes, bytes]:
    """A small figure with math in its labels, legend and title at two font sizes, and in its
    log axis's tick labels, as PNG and PDF."""
    fig, ax = common.subplots(figsize=(3, 2), dpi=60)
    for i, lab in enumerate(LABELS):
        ax.plot([1, 2], [i + 1, 10 * i + 3], label=lab)
    ax.set_yscale("log")  # tick labels in mathtext: $\mathdefault{10^{0}}$
    ax.set_xlabel(LABELS[0], fontsize=11)
    ax.set_title(LABELS[1], fontsize=7)
    ax.legend(fontsize=6)
    return save_both(fig)


def test_figures_drawn_in_threads_are_those_drawn_alone():
    """Figures drawn by several threads at once (the jobs of one Snakemake process) are drawn one
    at a time (a figure function under common.LOCK) and give the bytes of a figure drawn alone:
    matplotlib's mathtext parser fails when two threads parse at once."""
    import threading

    alone = figure_bytes()
    got = []
    draw = common.drawn_alone(lambda: got.append(figure_bytes()))
    threads = [threading.Thread(target=draw) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert got == [alone] * 4


def save_both(fig) -> tuple[bytes, bytes]:
    """``fig`` as PNG and PDF, without the metadata that changes from run to run."""
    png, pdf = io.BytesIO(), io.BytesIO()
    fig.savefig(png, format="png", dpi=fig.dpi, metadata={"Software": None})
    fig.savefig(pdf, format="pdf", metadata={"CreationDate": None, "Producer": None, "Creator": None})
    return png.getvalue(), pdf.getvalue()


def test_a_figure_is_laid_out_once_and_saved_in_two_draws(tmp_path, monkeypatch):
    """A pipeline figure (one of its cases simulated, the others listed as missing) has no layout
    engine once made, so its PNG and PDF take one draw each; with matplotlib's placeholder engine
    (what Figure.tight_layout leaves) they take two each, for the same bytes."""
    import wfutil
    from matplotlib.figure import Figure

    from geldp.engine.cases import case_parameters
    from geldp.engine.io import load, save_result
    from geldp.engine.simulation import simulate

    cfg = wfutil.base_config()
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

    fig = paper.make_figure(name, results, spec, cfg["analysis"], dpi=60)
    assert fig.get_layout_engine() is None
    draws.clear()
    once = save_both(fig)
    assert len(draws) == 2
    fig.set_layout_engine("tight")
    fig.set_layout_engine("none")  # matplotlib's placeholder, as Figure.tight_layout leaves it
    draws.clear()
    assert save_both(fig) == once
    assert len(draws) == 4
