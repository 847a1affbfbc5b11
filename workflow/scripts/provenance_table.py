"""Script job: geldp.pipeline.jobs.provenance_table (the logic lives in the package)."""

from geldp.pipeline.jobs import provenance_table

provenance_table(snakemake)  # noqa: F821
