"""Script job: geldp.pipeline.jobs.parameter_table (the logic lives in the package)."""

from geldp.pipeline.jobs import parameter_table

parameter_table(snakemake)  # noqa: F821
