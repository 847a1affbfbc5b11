"""Imported first by the worker pool's forkserver (:data:`geldp.pipeline.pool.PRELOAD`), and
nowhere else.

Signals: the forkserver, and every worker forked from it, ignores SIGINT, SIGTERM and SIGHUP.
The workflow's process takes them and stops the workers' work through the pool's stop flag
(:mod:`geldp.pipeline.pool`); a signal sent to the whole process group (``timeout``, a closed
terminal, a batch system) would otherwise kill the workers under the jobs that wait for them.
The forkserver is started with these signals blocked (:func:`geldp.pipeline.pool.start`), so
that none can kill it before this line; they are unblocked once they are ignored.

Threads: one thread in the linear-algebra and OpenMP libraries of every worker, set
before numpy loads them. A worker runs one job at a time and there is one worker per core,
so a job's threads are 1, as Snakemake sets these variables for a ``threads: 1`` shell or
script job (not for ``run:`` jobs, whose process the forkserver's environment comes from).
Without it, OpenBLAS's second thread in each worker competed with the other worker for the
cores, and scipy BDF's benchmark runs took 1.5-4 times longer while another job ran."""

import os
import signal

_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
for _sig in _SIGNALS:
    signal.signal(_sig, signal.SIG_IGN)
signal.pthread_sigmask(signal.SIG_UNBLOCK, _SIGNALS)

THREAD_VARIABLES = ("OMP_NUM_THREADS", "GOTO_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                    "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")

os.environ.update(dict.fromkeys(THREAD_VARIABLES, "1"))
