"""The CPU features the kernels are compiled for: the host's, with vector gathers allowed.

The batched kernel (frictionlab.loop.batched) calls, per lane, an exp that reads two tables at an
index computed from its argument (frictionlab.loop.libm_exp): in a loop over lanes, that is a
gather — one vector load from several addresses. LLVM emits gather instructions only for CPUs it
tunes as having fast ones ("fast-gather": Intel since Skylake); on others with AVX2 (AMD Zen) it
loads each lane's entry on its own and assembles the vector, which costs more than the gather
does there: on an AMD EPYC (Zen 3), 128 lanes of the paper's loop ran 9 % faster with gathers
(96.7 against 106.3 ns per lane and sample, the same bits).

`prefer_gathers()` tells numba to compile for the host's features plus "fast-gather", by setting
`numba.core.config.CPU_FEATURES` before numba sets up its CPU target, which it does at the first
`@njit` of the process and reads the setting for then, once. frictionlab.model calls it when it is
imported (and frictionlab.loop.libm_exp, the one module with compiled functions that does not
import frictionlab.model): every compiled function of frictionlab is defined after it. A gather
loads the values the scalar loads would: no result changes, which the batched tests hold to the
bit. It changes nothing where the user chose the target (NUMBA_CPU_NAME or
NUMBA_CPU_FEATURES), where the CPU has no AVX2 (no gathers to enable), or once numba's target is
set up (a notebook that compiled something before frictionlab did): the kernels then run as fast
as LLVM's own choice makes them. The features are part of numba's cache key, so kernels cached
without the setting compile once more with it.

Two of the names this reads are numba's internals (`numba.core.codegen.get_host_cpu_features`,
and the attribute `_toplevel_target_context` in which numba's CPU target keeps its context once
set up); where numba moves them, this does nothing or comes too late, which costs speed, never
a result. tests/test_startup.py checks after a numba upgrade that the kernels get the feature.
"""

from __future__ import annotations

import importlib
from typing import Any

GATHERS = "+fast-gather"  # LLVM's X86 tuning flag: emit gathers for AVX2 loops


def prefer_gathers() -> bool:
    """Compile this process's kernels with gathers allowed (see the module docstring); True if the
    setting was made now."""
    config: Any = importlib.import_module("numba.core.config")
    codegen: Any = importlib.import_module("numba.core.codegen")
    registry: Any = importlib.import_module("numba.core.registry")
    host = getattr(codegen, "get_host_cpu_features", None)
    target = getattr(registry, "cpu_target", None)
    if host is None or target is None:  # another numba's layout: its target left as it chooses
        return False
    if getattr(config, "CPU_FEATURES", None) is not None or getattr(config, "CPU_NAME", None):
        return False
    if "_toplevel_target_context" in vars(target):  # set up already: too late to choose
        return False
    features = host()
    if "+avx2" not in features.split(","):
        return False
    config.CPU_FEATURES = f"{features},{GATHERS}"
    return True
