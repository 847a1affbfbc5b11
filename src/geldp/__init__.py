"""geldp: hyperelastic gel diffusiophoresis (Katke & Kaplan), reproduced with py-pde.

The package has three layers, imported one way (engine <- study <- pipeline):

* :mod:`geldp.engine` -- the physics: options and cases, the model and its compiled
  right-hand side, the integrators, one run, the result files;
* :mod:`geldp.study` -- what the runs mean: analysis, the claims registry, the headline,
  the fidelity study, scans, calibration, benchmarks;
* :mod:`geldp.pipeline` -- the Snakemake glue: the jobs, their renderers, the simulation
  runner, integrity and the plan, configuration checks, provenance;

plus :mod:`geldp.plotting` (the paper's figures and the studies' plots), :mod:`geldp.report`
(the figure registry and captions) and :mod:`geldp.cli` (the ``geldp`` command, entered
through :mod:`geldp.__main__`).

The public API (imported on first use, so ``import geldp`` stays light)::

    from geldp import case_parameters, simulate
    result = simulate(case_parameters("s1_2M", {"n_gel": 64}))
    result.t, result.h, result.series["bound_copper"]
"""

__version__ = "0.1.0"

_API = {
    # engine
    "OPTIONS": "geldp.engine.parameters", "Parameters": "geldp.engine.parameters",
    "ParameterError": "geldp.engine.parameters", "parse_assignments": "geldp.engine.parameters",
    "CASES": "geldp.engine.cases", "case_parameters": "geldp.engine.cases",
    "simulate": "geldp.engine.simulation", "Result": "geldp.engine.simulation",
    "SimulationError": "geldp.engine.solver", "RunInterrupted": "geldp.engine.control",
    "save_result": "geldp.engine.io", "load": "geldp.engine.io", "verify_result": "geldp.engine.io",
    "CorruptResultError": "geldp.engine.io",
    # study
    "CLAIMS": "geldp.study.claims", "ROWS": "geldp.study.claims", "run": "geldp.study.runs",
}
__all__ = ["__version__", *_API]


def __getattr__(name):
    if name in _API:
        import importlib

        return getattr(importlib.import_module(_API[name]), name)
    raise AttributeError(f"module 'geldp' has no attribute {name!r}")
