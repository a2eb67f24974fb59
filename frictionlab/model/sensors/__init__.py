"""The measurement chain's stages (`sensor:` in a scenario; docs/simulation.md step 2).

The chain reads y_m,k from the true position y(t_k): the additive noise n_k of `noise:` first
(x = y + n_k, as without a chain), then the stages present, in this order: `bias` (x + b), then
`quantization` (a resolution q, by rounding or by the floor of an incremental encoder's count),
then `delay` (x of d samples earlier). The order is physical: an offset of the zero is counted by
the encoder, and the reading is what reaches the controller late.
"""

from frictionlab.model.registry import SENSORS

SENSORS.add_package(__name__, __path__)  # its modules register their blocks, imported as needed
