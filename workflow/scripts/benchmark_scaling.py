"""Script job: geldp.pipeline.study_jobs.benchmark_scaling (the logic lives in the package)."""

from geldp.pipeline.study_jobs import benchmark_scaling

benchmark_scaling(snakemake)  # noqa: F821
