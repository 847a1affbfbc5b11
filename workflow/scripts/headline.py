"""Script job: geldp.pipeline.jobs.headline (the logic lives in the package)."""

from geldp.pipeline.jobs import headline

headline(snakemake)  # noqa: F821
