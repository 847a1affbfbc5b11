"""Script job: geldp.pipeline.study_jobs.fidelity_table (the logic lives in the package)."""

from geldp.pipeline.study_jobs import fidelity_table

fidelity_table(snakemake)  # noqa: F821
