"""Fixed-step integrators of the plant over one sample with the force held (docs/simulation.md step 6)."""

from frictionlab.model.registry import INTEGRATORS

INTEGRATORS.add_package(
    __name__, __path__
)  # each module registers its blocks, imported when needed
