"""Fixed-step integrators of the plant over one sample with the force held (docs/simulation.md step 6)."""

from frictionlab.model.registry import INTEGRATORS

# its modules register their blocks, imported as needed
INTEGRATORS.add_package(__name__, __path__)
