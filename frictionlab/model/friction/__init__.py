"""Friction models of the plant's contact (docs/model.md §1, §10), one module per model.

Each is a `Friction` block (frictionlab.model.component): a scenario section under
`plant.friction`, chosen by `kind` (default `lugre`), and the compiled functions `rates`, `force`,
`update` and `deflection` that the plant's right-hand side (frictionlab.model.plant) calls. The
model's states s follow y and v in the plant state x = [y, v, s…]; their number is fixed by the
model's parameters (1 for LuGre, none for a static curve, 2N for N Maxwell-slip elements).
"""

from frictionlab.model.registry import FRICTIONS

FRICTIONS.add_package(__name__, __path__)  # its modules register their blocks, imported as needed
