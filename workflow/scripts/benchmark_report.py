"""Script job: geldp.pipeline.study_jobs.benchmark_report (the logic lives in the package)."""

from geldp.pipeline.study_jobs import benchmark_report

benchmark_report(snakemake)  # noqa: F821
