"""Imported first by the workers' forkserver (:mod:`geldp.pipeline.workers`): runs the
parent's main script once, there, as ``__mp_main__``.

multiprocessing re-runs the parent's main script in every worker it starts (the
``snakemake`` console script: 0.7 s of imports in each). A worker forked from a process that
has already run it skips that. Preloading ``"__main__"`` is meant to do this, but Python
3.11's forkserver never receives the script's path (it asks for a key, ``main_path``, that
the preparation data does not have), so the path comes in the environment.
"""

import os
from multiprocessing import process, spawn

ENV = "GELDP_WORKERS_MAIN"

_path = os.environ.pop(ENV, None)
if _path:
    process.current_process()._inheriting = True
    try:
        spawn.import_main_path(_path)
    finally:
        del process.current_process()._inheriting
