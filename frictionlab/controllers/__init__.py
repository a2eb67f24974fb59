"""Sampled control laws (docs/simulation.md step 4): u_k at t_k, then one forward-Euler step of the state."""

from frictionlab.controllers import adaptive_lugre, pd  # noqa: F401  (registers them)
