"""The study: what the engine's runs mean against the paper.

``analysis`` (pure functions: strain rate, release time, forces), ``claims`` (the one
registry of the paper's claims), ``headline`` (every claim judged), ``runs`` (run a case
in this process), ``fidelity`` (readings of the paper's ambiguities), ``scans``
(one-parameter scans), ``calibration`` (the joint fit of the unstated constants) and
``benchmarking`` (work-precision, GCI, the stress map).
"""
