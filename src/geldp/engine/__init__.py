"""The engine: the physics of the paper, and nothing else.

``parameters`` (the option registry, the estimation of gamma, chi, a, b), ``cases`` (the
named runs), ``model`` (the py-pde PDE class: constitutive laws, discretisation),
``kernel`` (the compiled right-hand side), ``solver`` (py-pde solver classes around
CVODE and scipy's BDF, the well-posedness monitor), ``control`` (wall-clock budgets and
stop requests inside every step), ``simulation`` (one run through py-pde's Controller)
and ``io`` (the result-file format). A change to any file here re-runs the simulations.
"""
