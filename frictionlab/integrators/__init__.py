"""Fixed-step integrators of the plant over one sample with the force held (docs/simulation.md step 6)."""

from frictionlab.integrators import euler, heun, rk4  # noqa: F401  (registers them)
