"""The figures (matplotlib, no pyplot): :mod:`~geldp.plotting.paper` the paper's simulated
figures, :mod:`~geldp.plotting.studies` the studies' plots, :mod:`~geldp.plotting.common`
what they share."""
