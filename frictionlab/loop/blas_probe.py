"""numba's BLAS probe, deferred: no scipy.linalg in a process whose kernels do no linear algebra.

numba sets up its CPU target at the first compile or cache load of any function, and that set-up
imports `numba.np.arraymath`, whose module body probes for a BLAS (numba 0.59–0.68:
`_HAVE_BLAS = _check_blas()` → `numba.np.linalg.ensure_blas()` → `import scipy.linalg.cython_blas`).
That import runs all of `scipy.linalg` (its LAPACK wrappers, scipy's array-API layer, numpy.f2py
and scipy's own OpenBLAS with its thread pool): 0.17–0.24 s of CPU in every process that runs a
kernel, of the ≈ 1 s a `frictionlab run` costs, for a check no kernel of frictionlab needs — the
loop does no linear algebra.

`defer()` runs that probe once with `ensure_blas` replaced by a no-op, so that it answers "a BLAS
is there" (numba's own answer whenever scipy is installed, and scipy is a dependency of
frictionlab), and puts the real function back at once. The probe's answer is read in one place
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

import importlib
import importlib.util
import sys
from typing import Any

PROBE = "numba.np.arraymath"  # the module whose import-time body probes for a BLAS


def defer() -> bool:
    """Run numba's BLAS probe now without importing scipy.linalg (see the module docstring);
    True if it was deferred so, False if it had run already or could not be."""
    if PROBE in sys.modules:  # numba's CPU target is set up already: nothing to save
        return False
    if importlib.util.find_spec("scipy") is None:  # numba's probe is cheap then, and says "none"
        return False
    linalg: Any = importlib.import_module("numba.np.linalg")
    real = getattr(linalg, "ensure_blas", None)
    if real is None:  # another numba: leave its probe alone
        return False
    linalg.ensure_blas = _assume_blas
    try:
        probe: Any = importlib.import_module(PROBE)  # its body runs the probe, with the no-op
    finally:
        linalg.ensure_blas = real
    if getattr(probe, "ensure_blas", None) is _assume_blas:  # its own name for it, too
        probe.ensure_blas = real
    return True


def _assume_blas() -> None:
    """The probe's stand-in for `ensure_blas`: scipy is installed (checked by `defer`)."""
