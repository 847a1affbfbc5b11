"""Draw one figure of the paper from the simulation files (PNG and PDF)."""

import sys

import matplotlib

matplotlib.use("Agg")

from geldp import analysis as A  # noqa: E402
from geldp import plotting as P  # noqa: E402
from geldp.provenance import figure_metadata  # noqa: E402

smk = snakemake  # noqa: F821
with open(smk.log[0], "w") as log:
    sys.stderr = log
    results = A.load_results(smk.input.sims)
    fig = P.make_figure(smk.params.figure, results, dict(smk.params.spec), dict(smk.params.analysis))
    # provenance (code version, config hash, package versions) in the PNG/PDF metadata
    fig.savefig(smk.output.png, dpi=smk.params.dpi, metadata=figure_metadata(smk.config, "png", figure=smk.params.figure))
    fig.savefig(smk.output.pdf, metadata=figure_metadata(smk.config, "pdf", figure=smk.params.figure))
    failed = [c for c, r in results.items() if not A.is_ok(r)]
    print(f"{smk.params.figure}: {len(results)} cases, failed: {failed or 'none'}", file=log)
