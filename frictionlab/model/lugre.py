"""LuGre dynamic friction (Canudas de Wit, Olsson, Åström, Lischinsky 1995).

    F  = σ0 z + σ1 z' + σ2 v                      [N]
    z' = v − α(v) |v| z                           [m/s]
    α(v) = σ0 / g(v),  g(v) = fc + (fs − fc) exp(−(v/vs)²)

z is the mean bristle deflection [m], v the sliding velocity [m/s]. At constant v the bristle
settles at z_ss = sgn(v) g(v) / σ0, so F → sgn(v) g(v) + σ2 v: the Stribeck curve. Near rest
(|v| small) z' ≈ v: the bristles deflect with the displacement and F ≈ σ0 z, a spring.

Parameters are passed as the plant vector p = [M, σ0, σ1, σ2, fc, fs, vs] (see `PLANT_PARAMETERS`).
Source: docs/model.md §1 (Mitsunaga & Matsuo 2008, Sec. 3).
"""

import math

import numpy as np
from numba import njit

SIGMA0, SIGMA1, SIGMA2, FC, FS, VS = 1, 2, 3, 4, 5, 6


@njit(cache=True, inline="always")
def stribeck(p, v):
    """g(v) = fc + (fs − fc) exp(−(v/vs)²) [N]: the steady friction level at velocity v."""
    r = v / p[VS]
    return p[FC] + (p[FS] - p[FC]) * math.exp(-r * r)


@njit(cache=True, inline="always")
def bristle_rate(p, v, z):
    """z' = v − σ0 |v| z / g(v) [m/s]."""
    return v - p[SIGMA0] * abs(v) * z / stribeck(p, v)


@njit(cache=True)
def force(p, v, z):
    """F = σ0 z + σ1 z' + σ2 v [N]."""
    return p[SIGMA0] * z + p[SIGMA1] * bristle_rate(p, v, z) + p[SIGMA2] * v


def steady_force(p, v):
    """The Stribeck curve sgn(v) g(v) + σ2 v [N] that F settles to at constant velocity v."""
    v = np.asarray(v, dtype=float)
    g = p[FC] + (p[FS] - p[FC]) * np.exp(-((v / p[VS]) ** 2))
    return np.sign(v) * g + p[SIGMA2] * v
