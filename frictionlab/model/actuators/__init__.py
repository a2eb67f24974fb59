"""The actuator's stages between the controller and the plant (`actuator:` in a scenario;
docs/simulation.md step 4a).

The controller asks for u_k (recorded as `control`); the stages present turn it into the force the
plant receives (recorded as `applied_force`), in this order: `delay` (u computed at k applied at
k + d: the computation takes a sample), `deadband` (no force for |u| ≤ w), `saturation`
(|u| ≤ u_max, the amplifier's limit), `rate_limit` (|Δu| ≤ r·Ts, its slew rate). The limiter
follows the saturated command, so its output never leaves ±u_max and it does not wind up
beyond it.
"""

from frictionlab.model.registry import ACTUATORS

ACTUATORS.add_package(__name__, __path__)  # its modules register their blocks, imported as needed
