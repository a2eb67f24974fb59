"""Dirty derivative: the backward difference through a first-order low-pass of time constant τ.

    v̂_k = v̂_{k−1} + Ts/(τ + Ts) · ((y_m,k − y_m,k−1)/Ts − v̂_{k−1}),   v̂_0 = 0

(the difference at k = 0 is taken as 0). This is s/(τ s + 1) discretised by backward Euler,
s → (1 − z⁻¹)/Ts, which is stable for every τ ≥ 0 (Åström & Hägglund, *Advanced PID Control*, ISA
2006, on filtering the derivative term); τ = 0 is the plain finite difference. A discrete filter: the
output at t_k uses y_m,k.

Behaviour: a ramp of slope a is tracked with error a·ρ^k, ρ = τ/(τ + Ts), i.e. zero at steady state;
a sine of angular frequency ω comes out with phase lag ≈ atan(ω τ) + ω Ts/2 and gain ≈ 1/√(1 + ω²τ²).
White measurement noise of std σ gives an output of RMS σ·√(2 / ((τ + Ts)(2τ + Ts))) (≈ σ/τ for
τ ≫ Ts), against √2 σ/Ts for the finite difference.
"""

from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field

from frictionlab.model.component import Estimator
from frictionlab.model.registry import ESTIMATORS

PREVIOUS, VHAT = 0, 1


@ESTIMATORS.register
class DirtyDerivative(Estimator):
    summary = "backward difference through a first-order low-pass (backward Euler)"

    kind: Literal["dirty-derivative"] = "dirty-derivative"
    tau: float = Field(0.01, ge=0, description="low-pass time constant τ [s]; 0: finite difference")

    def parameters(self, scenario) -> np.ndarray:
        return np.array([self.tau])

    def initial_state(self, scenario) -> np.ndarray:
        return np.zeros(2)  # y_m,k−1 and v̂_k−1


@njit(cache=True)
def init(p, s, ym0):
    s[PREVIOUS] = ym0
    s[VHAT] = 0.0


@njit(cache=True)
def update(p, s, ym, v, ts, out):
    tau = p[0]
    vhat = s[VHAT]
    vhat = vhat + ts / (tau + ts) * ((ym - s[PREVIOUS]) / ts - vhat)
    s[PREVIOUS] = ym
    s[VHAT] = vhat
    return vhat


@njit
def init_lane(P, S, i, ym0):
    """`init` for lane i of a batch (frictionlab.model.component, "Lane forms")."""
    S[PREVIOUS, i] = ym0
    S[VHAT, i] = 0.0


@njit
def update_lane(P, S, i, ym, v, ts):
    tau = P[0, i]
    vhat = S[VHAT, i]
    vhat = vhat + ts / (tau + ts) * ((ym - S[PREVIOUS, i]) / ts - vhat)
    S[PREVIOUS, i] = ym
    S[VHAT, i] = vhat
    return vhat
