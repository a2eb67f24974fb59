"""numba's BLAS probe, deferred: no scipy.linalg in a process whose kernels do no linear algebra.

numba refreshes its CPU target before it compiles (and before it loads cached code, which
frictionlab.loop.cache_load mostly spares it), and that refresh imports `numba.np.arraymath`,
whose module body probes for a BLAS (numba 0.59–0.68:
`_HAVE_BLAS = _check_blas()` → `numba.np.linalg.ensure_blas()` → `import scipy.linalg.cython_blas`).
That import runs all of `scipy.linalg` (its LAPACK wrappers, scipy's array-API layer, numpy.f2py
and scipy's own OpenBLAS with its thread pool): 0.17–0.24 s of CPU in every process that runs a
kernel, of the ≈ 1 s a `frictionlab run` costs, for a check no kernel of frictionlab needs — the
loop does no linear algebra.

`defer()` has that probe run, whenever numba imports `numba.np.arraymath` in this process (its
target's refresh before a compile or a cache load; the rebuild of a cached function whose code
refers to that module), with `ensure_blas` replaced by a no-op, so that it answers "a BLAS is
there" (numba's own answer whenever scipy is installed, and scipy is a dependency of
frictionlab), and puts the real function back at once. It does so by a finder on `sys.meta_path`
that acts on that one module's import, once, and then leaves: the module is found and executed
as ever, only with the no-op in place during its body. The probe's answer is read in one place
(`np.dot` of two vectors picks BLAS's ddot over a plain loop); every numba function that does
use BLAS or LAPACK (`np.dot`, `@`, `np.linalg.*`) calls the real `ensure_blas()` itself when it
is compiled. So a plugin block that uses `np.dot` compiles and runs as before, scipy.linalg
being imported then, for it alone; where scipy.linalg cannot be imported, that compile fails
with numba's line "scipy 0.16+ is required for linear algebra", which the loop reports as one
line (`frictionlab.loop.simulate`), as without the deferral.

This touches two private names of numba (the module `numba.np.arraymath`, the function
`numba.np.linalg.ensure_blas`): it does nothing if either is not what it expects, and
tests/test_startup.py checks after a numba upgrade that a run imports no scipy.linalg and that
a kernel with `np.dot` still gives its answer.
"""

from __future__ import annotations

import contextlib
import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
from typing import Any

PROBE = "numba.np.arraymath"  # the module whose import-time body probes for a BLAS


def defer() -> bool:
    """Have numba's BLAS probe run without importing scipy.linalg when numba imports its module
    (see the module docstring); True if it will, False if it ran already or cannot be deferred."""
    if PROBE in sys.modules:  # numba imported it already: nothing to save
        return False
    if importlib.util.find_spec("scipy") is None:  # numba's probe is cheap then, and says "none"
        return False
    if not any(isinstance(finder, _ProbeFinder) for finder in sys.meta_path):
        sys.meta_path.insert(0, _ProbeFinder())
    return True


class _ProbeFinder(importlib.abc.MetaPathFinder):
    """Finds numba's probing module as the other finders do, with a loader that runs its body
    with the no-op probe; then leaves `sys.meta_path`."""

    def find_spec(self, name, path, target=None):
        if name != PROBE:
            return None
        with contextlib.suppress(ValueError):
            sys.meta_path.remove(self)
        spec = importlib.machinery.PathFinder.find_spec(name, path, target)
        if spec is not None and isinstance(spec.loader, importlib.abc.Loader):
            spec.loader = _ProbeLoader(spec.loader)
        return spec


class _ProbeLoader(importlib.abc.Loader):
    """The module's own loader, its body executed with `ensure_blas` replaced by the no-op."""

    def __init__(self, loader: importlib.abc.Loader):
        self.loader = loader

    def create_module(self, spec):
        return self.loader.create_module(spec)

    def exec_module(self, module) -> None:
        linalg: Any = importlib.import_module("numba.np.linalg")
        real = getattr(linalg, "ensure_blas", None)
        if real is None:  # another numba: leave its probe alone
            self.loader.exec_module(module)
            return
        linalg.ensure_blas = _assume_blas
        try:
            self.loader.exec_module(module)  # its body runs the probe, with the no-op
        finally:
            linalg.ensure_blas = real
        if getattr(module, "ensure_blas", None) is _assume_blas:  # its own name for it, too
            module.ensure_blas = real


def _assume_blas() -> None:
    """The probe's stand-in for `ensure_blas`: scipy is installed (checked by `defer`)."""
