"""Script job: geldp.pipeline.study_jobs.benchmark_case (the logic lives in the package)."""

from geldp.pipeline.study_jobs import benchmark_case

benchmark_case(snakemake)  # noqa: F821
