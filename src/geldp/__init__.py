"""geldp: hyperelastic gel diffusiophoresis (Katke & Kaplan), reproduced with py-pde."""

__version__ = "0.1.0"
