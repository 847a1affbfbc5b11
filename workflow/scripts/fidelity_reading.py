"""Script job: geldp.pipeline.study_jobs.fidelity_reading (the logic lives in the package)."""

from geldp.pipeline.study_jobs import fidelity_reading

fidelity_reading(snakemake)  # noqa: F821
