"""Load forces on the plant (`disturbance:` in a scenario; docs/simulation.md steps 4b and 6).

Each load present adds its force d(t_k) [N] at the sample time; their sum is held over the sample
with the applied force, M y'' + F = u_applied + d (the plant receives them together, as a
zero-order hold receives u). A load that changes within a sample is seen at the samples only.
Kinds: `step`, `sine`, `csv`; several at once add up.
"""

from frictionlab.model.registry import LOADS

LOADS.add_package(__name__, __path__)  # its modules register their blocks, imported as needed
