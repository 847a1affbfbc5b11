"""Script job: geldp.pipeline.jobs.figure (the logic lives in the package)."""

from geldp.pipeline.jobs import figure

figure(snakemake)  # noqa: F821
