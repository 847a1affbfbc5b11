"""Script job: geldp.pipeline.jobs.tables (the logic lives in the package)."""

from geldp.pipeline.jobs import tables

tables(snakemake)  # noqa: F821
