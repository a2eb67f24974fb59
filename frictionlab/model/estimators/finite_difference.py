"""Backward finite difference: v̂_k = (y_m,k − y_m,k−1) / Ts, v̂_0 = 0.

Exact on a ramp; on a smooth signal it is the derivative half a sample late (error Ts/2 · y''),
and it passes noise with gain √2 σ / Ts.
"""

from typing import Literal

import numpy as np
from numba import njit

from frictionlab.model.component import Estimator
from frictionlab.model.registry import ESTIMATORS


@ESTIMATORS.register
class FiniteDifference(Estimator):
    summary = "backward difference (y_m,k - y_m,k-1) / Ts"

    kind: Literal["finite-difference"] = "finite-difference"

    def initial_state(self, scenario) -> np.ndarray:
        return np.zeros(1)  # the previous measurement


@njit(cache=True)
def init(p, s, ym0):
    s[0] = ym0


@njit(cache=True)
def update(p, s, ym, v, ts, out):
    vhat = (ym - s[0]) / ts
    s[0] = ym
    return vhat


@njit
def init_lane(P, S, i, ym0):
    """`init` for lane i of a batch (frictionlab.model.component, "Lane forms")."""
    S[0, i] = ym0


@njit
def update_lane(P, S, i, ym, v, ts):
    vhat = (ym - S[0, i]) / ts
    S[0, i] = ym
    return vhat
