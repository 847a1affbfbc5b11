"""Tidy tables of every simulated case (failed cases appear with their reason), and the solver
timings (measurements of the machine) apart from them."""

import sys

import pandas as pd

from geldp import analysis as A

smk = snakemake  # noqa: F821
cfg = smk.params.analysis
with open(smk.log[0], "w") as log:
    sys.stderr = log
    results = A.load_results(smk.input.sims)
    metrics, series, profiles, timings = [], [], [], []
    for case, r in results.items():
        metrics.append(A.case_metrics(r, cfg))
        timings.append(A.solver_timing(r))
        if A.is_ok(r):
            series += A.tidy_series(r)
            profiles += A.tidy_profiles(r, cfg["profile_times"])
        else:
            print(f"{case}: failed: {r.get('reason')}", file=log)
    pd.DataFrame(metrics).to_csv(smk.output.metrics, index=False)
    pd.DataFrame(timings).to_csv(smk.output.timings, index=False)
    pd.DataFrame(series, columns=["case", "t", "h", "phi_b_total", "f_dp", "f_el"]).to_csv(smk.output.timeseries, index=False)
    pd.DataFrame(profiles, columns=["case", "t_requested", "t", "Z", "F_DP", "strain_rate", "elastic_force", "J", "Phi0",
                                    "Phi_b"]).to_csv(smk.output.profiles, index=False)
    print(f"{len(metrics)} cases, {len(series)} series rows, {len(profiles)} profile rows", file=log)
