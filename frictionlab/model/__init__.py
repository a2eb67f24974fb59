"""The physics and the block contracts.

The plant (`plant`: a mass on a LuGre contact, `lugre`), the fuzzy basis (`fuzzy`), the base classes
a block subclasses (`component`), the registries that make blocks known (`registry`), the signals a
run records (`record`), and the block families, one module per block: `references`, `estimators`,
`controllers`, `integrators`. Each block is a pydantic section plus compiled functions that the loop
calls (contracts in `component`).

Layer: imports `base` only; imported by `scenario` and every layer above it
(docs/architecture.md).
"""

from frictionlab.base import cpu_target

# before the first @njit of the process, which fixes the CPU features numba compiles for
cpu_target.prefer_gathers()
