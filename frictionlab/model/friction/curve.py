"""What the friction models share: the sign function of their laws and their steady Stribeck
curve sgn(v) g(v) + σ2 v (frictionlab.model.lugre), both on the plant vector's common head
[M, σ0, σ1, σ2, fc, fs, vs] (frictionlab.model.component.Friction)."""

import numpy as np
from numba import njit

from frictionlab.model.lugre import steady_force


@njit(cache=True, inline="always")
def sgn(x):
    """sgn(x) ∈ {−1, 0, 1}, sgn(0) = 0 (docs/model.md's convention)."""
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


def stribeck_curve(vector: np.ndarray, v) -> np.ndarray:
    """sgn(v) g(v) + σ2 v [N]: the steady force of every model with a Stribeck curve."""
    return steady_force(vector, v)
