"""The pipeline: the Snakemake workflow's jobs as plain functions.

``runner`` (the in-process simulation and stress jobs, the consumers table), ``jobs``
and ``study_jobs`` (every script job, a function of the ``snakemake`` object),
``tables`` (the one table writer), ``integrity`` (read-back checks, quarantine),
``validation`` (the one configuration check), ``provenance``, ``workers`` (the figure and
engine worker pools) and ``shutdown`` (the end of a run).
"""
