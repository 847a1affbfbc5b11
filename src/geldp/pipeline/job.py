"""The job model: every rule of the workflow calls one function of the package, the same way.

::

    rule headline:
        input: ...
        output: ...
        log: ...
        params: ...
        run:
            jobs.headline(Job(input, output, params, wildcards, log, threads, config))

A ``run:`` job executes in the Snakemake process (the default profile's ``force-use-threads``:
the engine and the result files are loaded once per workflow run, not once per job); on a
cluster every job is a Snakemake process of its own, running the same code. :class:`Job`
holds plain copies of what Snakemake passes (the attributes a ``script:`` job's
``snakemake`` object has), so a job function can be called from a test, and its work can be
handed to a worker process (:mod:`geldp.pipeline.pool`). No Snakemake import here.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Mapping
from typing import Any


class Named(list):
    """A plain copy of one of Snakemake's named lists (``input``, ``output``, ``params``, ...):
    its items, and its named items as attributes (``output.csv``, ``output["csv"]``)."""

    def __getitem__(self, key):
        if isinstance(key, str):
            try:
                return getattr(self, key)
            except AttributeError:
                raise KeyError(key) from None
        return super().__getitem__(key)

    def get(self, name: str, default: Any = None) -> Any:
        return getattr(self, name, default)

    def items(self):
        """The named items, as Snakemake's named lists give them."""
        return list(vars(self).items())


def named(**items: Any) -> Named:
    """A :class:`Named` of ``items`` (what a rule's ``output: csv=..., md=...`` makes; tests)."""
    out = Named(items.values())
    for key, value in items.items():
        setattr(out, key, value)
    return out


def plain(value: Any) -> Any:
    """``value`` without Snakemake's types: file names as ``str``, named lists as :class:`Named`."""
    if isinstance(value, str):
        return str(value)  # Snakemake's file names are str subclasses that carry their rule
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        named = Named(plain(v) for v in value)
        for key, item in getattr(value, "items", lambda: [])():
            setattr(named, key, plain(item))
        return named
    return value


class Job:
    """What a rule hands its job function: input, output, params, wildcards, log, threads
    and the configuration, as plain, picklable values. ``in_worker``: the job runs in a
    process of its own (a worker of :mod:`geldp.pipeline.pool`), which it may redirect."""

    def __init__(self, input, output, params, wildcards, log, threads: int = 1, config: Mapping | None = None):
        self.input = plain(input)
        self.output = plain(output)
        self.params = plain(params)
        self.wildcards = plain(wildcards)
        self.log = plain(log)
        self.threads = int(threads)
        self.config = dict(config or {})
        self.in_worker = False

    def __repr__(self) -> str:
        return f"Job(output={list(self.output)!r})"


@contextlib.contextmanager
def job_log(job: Job, c_level: bool = False):
    """The job's log file (``log[0]``), open for writing. A job in a worker process of its own
    also gets it as ``sys.stderr`` (and, with ``c_level``, as file descriptors 1 and 2:
    SUNDIALS writes its warnings from C) until it ends; a job in the Snakemake process leaves
    the process-wide streams alone, since other jobs run beside it in other threads."""
    with open(job.log[0], "w") as log:
        if not job.in_worker:
            yield log
            return
        previous = sys.stderr
        sys.stderr = log
        saved = []
        if c_level:
            for stream in (log, sys.stdout, previous):
                stream.flush()
            saved = [os.dup(1), os.dup(2)]
            os.dup2(log.fileno(), 1)
            os.dup2(log.fileno(), 2)
        try:
            yield log
        finally:
            sys.stderr = previous
            if saved:  # the worker's next job writes where the worker did before
                sys.stdout.flush()
                for fd, saved_fd in zip((1, 2), saved, strict=True):
                    os.dup2(saved_fd, fd)
                    os.close(saved_fd)
