"""Script job: geldp.pipeline.study_jobs.fidelity_scan (the logic lives in the package)."""

from geldp.pipeline.study_jobs import fidelity_scan

fidelity_scan(snakemake)  # noqa: F821
