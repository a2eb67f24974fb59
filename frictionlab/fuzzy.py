"""Fuzzy basis functions (Wang & Mendel 1992; paper eqs. 13–15).

    μ_j(v) = exp(−(v − v̄_j)² / (2 σ_j²)),    ζ_j(v) = μ_j(v) / Σ_i μ_i(v)

The ζ_j form a partition of unity. They are evaluated with the largest exponent factored out
(a log-sum-exp shift), which is the same quotient but stays finite where every μ_j underflows:
far outside the centres ζ tends to the nearest centre's indicator, as the formula does in exact
arithmetic.
"""

import math

import numpy as np
from numba import njit


@njit(cache=True)
def basis(v, centers, widths, out):
    """Write ζ(v) into `out`; centres v̄_j and widths σ_j in m/s."""
    n = centers.size
    top = -np.inf
    for j in range(n):
        d = (v - centers[j]) / widths[j]
        out[j] = -0.5 * d * d
        top = max(top, out[j])
    total = 0.0
    for j in range(n):
        out[j] = math.exp(out[j] - top)
        total += out[j]
    for j in range(n):
        out[j] /= total


def evaluate(v, centers, widths) -> np.ndarray:
    """ζ at each velocity in `v`: an array of shape (len(v), n_basis)."""
    v = np.atleast_1d(np.asarray(v, dtype=float))
    centers = np.asarray(centers, dtype=float)
    widths = np.broadcast_to(np.asarray(widths, dtype=float), centers.shape).copy()
    out = np.empty((v.size, centers.size))
    for i, vi in enumerate(v):
        basis(vi, centers, widths, out[i])
    return out
