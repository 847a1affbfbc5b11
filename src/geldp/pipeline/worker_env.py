"""Imported first by the worker pool's forkserver (:data:`geldp.pipeline.pool.PRELOAD`), and
nowhere else: one thread in the linear-algebra and OpenMP libraries of every worker, set
before numpy loads them. A worker runs one job at a time and there is one worker per core,
so a job's threads are 1, as Snakemake sets these variables for a ``threads: 1`` shell or
script job (not for ``run:`` jobs, whose process the forkserver's environment comes from).
Without it, OpenBLAS's second thread in each worker competed with the other worker for the
cores, and scipy BDF's benchmark runs took 1.5-4 times longer while another job ran."""

import os

THREAD_VARIABLES = ("OMP_NUM_THREADS", "GOTO_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                    "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")

os.environ.update(dict.fromkeys(THREAD_VARIABLES, "1"))
