"""The pipeline: the Snakemake workflow's jobs as plain functions (no Snakemake import).

``job`` (the job model: every rule calls ``jobs.<name>`` or ``study_jobs.<name>`` with a
``Job``), ``jobs`` and ``study_jobs`` (the jobs: short adapters), ``render`` (every result
written as CSV, Markdown, HTML, figures), ``tables`` (the one table writer), ``runner`` (one
simulation run and written; what each simulation stores), ``integrity`` (read-back checks,
the plan, quarantine), ``config_schema`` and ``validation`` (the one configuration check),
``provenance``, ``pool`` (the worker processes of the figure and study jobs) and ``cluster``
(the pre-flight of a SLURM run).
"""
