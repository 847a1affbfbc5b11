"""Joint least-squares calibration of the paper's unstated constants (docs/calibration.md).

Question: is there any combination of the constants the paper leaves open that reproduces
*every* published number within its printed precision, and if not, which numbers are
mutually inconsistent under this model?

* :mod:`.targets` -- what is fitted: the published numbers (the claims registry's
  ``fit=True`` entries, judged with the config's tolerances), the free constants and their
  transforms, the discrete readings;
* :mod:`.forward` -- the forward runs: the engine in this process or a pool of forked
  workers, a cache keyed by the run's options, the grids and windows;
* :mod:`.problem` -- the least-squares problem: scaled residuals, the failure barrier, the
  finite-difference Jacobian;
* :mod:`.fit` -- fits, multi-start, standard errors, profiles, predictions, the audit;
* :mod:`.study` -- the whole study (:func:`~.study.study`), timed;
* :mod:`.report` -- its tables, as rows and Markdown;
* :mod:`.verdict` -- the verdict and the identifiability paragraph, generated from the numbers.

Pure Python (no Snakemake): the pipeline job is :func:`geldp.pipeline.study_jobs.calibrate`.
"""
