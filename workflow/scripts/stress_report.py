"""Script job: geldp.pipeline.study_jobs.stress_report (the logic lives in the package)."""

from geldp.pipeline.study_jobs import stress_report

stress_report(snakemake)  # noqa: F821
