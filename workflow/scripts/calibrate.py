"""Script job: geldp.pipeline.study_jobs.calibrate (the logic lives in the package)."""

from geldp.pipeline.study_jobs import calibrate

calibrate(snakemake)  # noqa: F821
