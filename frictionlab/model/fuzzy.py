"""Fuzzy basis functions (Wang & Mendel 1992; paper eqs. 13–15).

    μ_j(v) = exp(−(v − v̄_j)² / (2 σ_j²)),    ζ_j(v) = μ_j(v) / Σ_i μ_i(v)

The ζ_j form a partition of unity. They are evaluated as written (docs/model.md §2): where every
μ_j underflows to 0 (|v − v̄_j| > ~38.6 σ_j for all j, e.g. |v̂| > ~20 m/s for the paper's sets),
Σ μ_i = 0 and ζ is 0/0 = NaN, so that the loop stops there as non-finite, as an implementation of
the formula does. (A log-sum-exp shift would stay finite and carry a noisy run on for up to seconds
past that point: another result than the formula's.)
"""

import math

import numpy as np
from numba import njit

NB = 0  # the number of sets in `basis_lane`: fixed when a batched kernel is generated


@njit(cache=True, error_model="numpy")  # numpy's: 0/0 is NaN, not an exception
def basis(v, centers, widths, out):
    """Write ζ(v) into `out`; centres v̄_j and widths σ_j in m/s."""
    n = centers.size
    total = 0.0
    for j in range(n):
        out[j] = math.exp(-((v - centers[j]) ** 2) / (2.0 * widths[j] ** 2))
        total += out[j]
    for j in range(n):
        out[j] /= total


@njit
def basis_lane(v, P, centers, S, out, i):
    """`basis` for lane i of a batch (frictionlab.model.component, "Lane forms"): the NB centres
    in rows centers, centers + 1, … of P, the NB widths in the rows after them, ζ(v) into rows
    out, out + 1, … of S."""
    total = 0.0
    for j in range(NB):
        S[out + j, i] = math.exp(
            -((v - P[centers + j, i]) ** 2) / (2.0 * P[centers + NB + j, i] ** 2)
        )
        total += S[out + j, i]
    for j in range(NB):
        S[out + j, i] /= total


def evaluate(v, centers, widths) -> np.ndarray:
    """ζ at each velocity in `v`: an array of shape (len(v), n_basis)."""
    v = np.atleast_1d(np.asarray(v, dtype=float))
    centers = np.asarray(centers, dtype=float)
    widths = np.broadcast_to(np.asarray(widths, dtype=float), centers.shape).copy()
    out = np.empty((v.size, centers.size))
    for i, vi in enumerate(v):
        basis(vi, centers, widths, out[i])
    return out
