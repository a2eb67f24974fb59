"""Sampled control laws (docs/simulation.md step 4): u_k at t_k, then one forward-Euler step of the state."""

from frictionlab.model.registry import CONTROLLERS

# its modules register their blocks, imported as needed
CONTROLLERS.add_package(__name__, __path__)
