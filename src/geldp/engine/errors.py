"""Failures of a run: :class:`SimulationError` and its classes (no numerical imports, so a
module that only catches or classifies failures does not load py-pde or the kernels)."""

from __future__ import annotations

# detector cause -> class of failure (the stability stress map uses these)
FAILURE_CLASSES = {
    "parabolicity": "ill-posed",
    "oscillation": "ill-posed",
    "step-size": "step-size collapse",
    "J<=0": "unphysical state",
    "Phi_f<=0": "unphysical state",
    "J>max": "unphysical state",
    "nan": "unphysical state",
    "out-of-time": "out of time",
}


class SimulationError(RuntimeError):
    """The run could not produce a trustworthy result (reason and time in the text)."""

    def __init__(self, message: str, t: float | None = None, cause: str = "step-size"):
        super().__init__(message)
        self.t = t
        self.cause = cause

    @property
    def category(self) -> str:
        """ill-posed, step-size collapse, unphysical state or out of time."""
        return FAILURE_CLASSES.get(self.cause, "step-size collapse")
