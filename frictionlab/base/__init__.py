"""The vocabulary and plumbing every layer shares (the bottom layer).

User errors (`errors`), how numbers and clipped inputs are shown (`formatting`), structured events
on `logging` and their JSON-lines log (`events`, `jsonlog`), Ctrl-C at any moment (`interrupt`), facts
about paths and bounded reading of inputs (`fs`, `inputs`), the CPU features numba compiles every
kernel for (`cpu_target`).

Layer: imports nothing of frictionlab outside itself; every other layer may import it
(docs/architecture.md).
"""
