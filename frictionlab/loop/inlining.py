"""Every block function inlined into the loop that calls it, as a hand-written loop would be.

numba compiles each `@njit` function on its own and the loop calls it through numba's calling
convention: the result through memory, a status code checked after every call, a reference count
taken and dropped on every array passed. LLVM inlines a callee only under its cost threshold (225
at numba's level), which the controller and the integrator exceed, so the generated loop of the
paper's blocks made those calls on every sample. Two things make the loop one function:

- `inlined(f)`: a copy of the block function `f` compiled with LLVM's `alwaysinline`
  (`forceinline=True`) and the block's own options otherwise — its error model above all: a
  block written for Python's (a division by zero raises) keeps it inside the loop. The generated
  modules bind each block function's loop name to such a copy (frictionlab.loop.kernel.header);
  the copies are compiled only with the kernel, which numba caches whole.
- `raise_thresholds()`: LLVM's inline threshold raised to INLINE_THRESHOLD, so that the helpers a
  block calls (`fuzzy.basis`, `plant.derivatives`, …) are inlined into it too; and the number of
  run-time checks of overlapping arrays LLVM may add to vectorise a loop, to MEMORY_CHECKS: the
  batched kernel's loop over lanes of a block reads and writes a row of its arrays per parameter
  and state (a controller with five fuzzy sets: 34 rows), each pair of which LLVM checks once
  per loop rather than prove apart, and at its default (128 checks) it leaves such a loop scalar.
  Both are LLVM command-line options: they hold for everything numba compiles in this process
  afterwards.

A batched kernel (frictionlab.loop.batched) binds its blocks with `bound(f, names)`: the same copy
with some of its module-level names replaced (the vectorised `math.exp`, the sizes a lane form
loops over), in it and in every jitted function it calls, and numpy's error model.

None changes a result: inlining and vectorising move no floating-point operation past another
(no fast-math: no reassociation, no contraction of a multiply and an add), which tests/test_golden.py holds to the bit. What they
save: benchmarks/loop.py.
"""

from __future__ import annotations

import types

import llvmlite.binding as llvm
from numba import njit

INLINE_THRESHOLD = 5000  # LLVM's cost units; numba's own level would be 225
MEMORY_CHECKS = 100_000  # run-time overlap checks per vectorised loop; LLVM's default is 128
_DROPPED = ("cache", "nopython", "forceinline")  # the copy is compiled with its caller, always
_raised = False


def raise_thresholds() -> None:
    """LLVM's inline threshold to INLINE_THRESHOLD and its vectoriser's memory checks to
    MEMORY_CHECKS, for every compile of this process from now."""
    global _raised
    if not _raised:
        llvm.set_option("frictionlab", f"-inline-threshold={INLINE_THRESHOLD}")
        llvm.set_option("frictionlab", f"-vectorize-memory-check-threshold={MEMORY_CHECKS}")
        _raised = True


def inlined(f):
    """A copy of the jitted function `f` that LLVM always inlines into its callers (see the
    module docstring); a plain Python function (NUMBA_DISABLE_JIT) is returned as it is."""
    py_func = getattr(f, "py_func", None)
    if py_func is None:
        return f
    options = {k: v for k, v in f.targetoptions.items() if k not in _DROPPED}
    return njit(forceinline=True, **options)(py_func)


def bound(f, names: dict, _copies: dict | None = None):
    """A copy of the jitted function `f` whose module-level names in `names` are replaced, in it
    and (recursively) in each jitted function it calls, compiled with numpy's error model and
    always inlined (see the module docstring); a plain Python function is returned as it is."""
    py_func = getattr(f, "py_func", None)
    if py_func is None:
        return f
    copies = {} if _copies is None else _copies
    if id(f) in copies:
        return copies[id(f)]
    namespace = dict(py_func.__globals__)
    for name in py_func.__code__.co_names:
        if name in names:
            namespace[name] = names[name]
        elif getattr(namespace.get(name), "py_func", None) is not None:  # a jitted callee
            namespace[name] = bound(namespace[name], names, copies)
    copy = types.FunctionType(
        py_func.__code__, namespace, py_func.__name__, py_func.__defaults__, py_func.__closure__
    )
    options = {k: v for k, v in f.targetoptions.items() if k not in _DROPPED}
    options["error_model"] = "numpy"
    copies[id(f)] = njit(forceinline=True, **options)(copy)
    return copies[id(f)]
