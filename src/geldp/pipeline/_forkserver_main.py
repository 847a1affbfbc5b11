"""Imported first by the workers' forkserver (:mod:`geldp.pipeline.workers`): runs the
parent's main script once, there, as ``__mp_main__``.

multiprocessing re-runs the parent's main script in every worker it starts (the
``snakemake`` console script: 0.7 s of imports in each). A worker forked from a process that
has already run it skips that. Preloading ``"__main__"`` is meant to do this, but Python
3.11's forkserver never receives the script's path (it asks for a key, ``main_path``, that
the preparation data does not have), so the path comes in the environment.

It also gives every worker one thread in the linear-algebra and OpenMP libraries, before any
of them is loaded: a worker runs one job at a time and there is a worker per core, so a
job's threads are 1. Snakemake sets the same variables to a job's ``threads`` for its shell and
script jobs (which these jobs were), but not for ``run:`` jobs, whose process this one is forked
from. Without it, OpenBLAS's second thread in each worker competed with the other worker for
the two cores: scipy BDF's runs took 1.5-4x longer while another job ran (docs/performance.md).
"""

import os
from multiprocessing import process, spawn

ENV = "GELDP_WORKERS_MAIN"
# the variables Snakemake sets for a job's threads (snakemake/shell.py), here for threads = 1
THREAD_VARIABLES = ("OMP_NUM_THREADS", "GOTO_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                    "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")

_path = os.environ.pop(ENV, None)  # set (maybe empty) only in the forkserver's environment
if _path is not None:
    os.environ.update(dict.fromkeys(THREAD_VARIABLES, "1"))
if _path:
    process.current_process()._inheriting = True
    try:
        spawn.import_main_path(_path)
    finally:
        del process.current_process()._inheriting
