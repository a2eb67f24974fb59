"""The adaptive differential filter of Mitsunaga & Matsuo 2008 (eqs. 9–11, f(y) = y, ξ = 1).

    e_T  = ŷ_T − y_m
    ŷ_T' = −k e_T + θ̂_T − ε̂_T sgn(e_T)
    θ̂_T' = −γ e_T                         (eq. 10 prints θ̂_T = −γ e_T: an erratum)
    ε̂_T' = |e_T|
    v̂ = θ̂_T

Discretised by forward Euler at Ts. Once the filter slides (e_T ≡ 0) θ̂_T stops adapting and the
switching term carries the mismatch; under noise ε̂_T only grows (paper-notes §3). θ̂_T, ε̂_T and
e_T are recorded so that this shows.
"""

from typing import Literal

import numpy as np
from numba import njit
from pydantic import BaseModel, ConfigDict, Field

from frictionlab.component import Estimator, Signal
from frictionlab.registry import ESTIMATORS

Y_HAT, THETA, EPS = 0, 1, 2


class AdaptiveInitial(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    theta: float = Field(0.0, description="θ̂_T(0), the initial velocity estimate [m/s]")
    epsilon: float = Field(0.0, ge=0, description="ε̂_T(0), the initial switching gain [m/s]")
    y_hat: float | None = Field(None, description="ŷ_T(0) [m]; null: the first measurement")


@ESTIMATORS.register("adaptive")
class AdaptiveFilter(Estimator):
    summary = "Mitsunaga & Matsuo's adaptive differential filter (paper eqs. 9-11)"

    kind: Literal["adaptive"] = "adaptive"
    k: float = Field(1.0, gt=0, description="observer gain k [1/s]")
    gamma: float = Field(0.5, gt=0, description="adaptation gain γ [1/s²]")
    initial: AdaptiveInitial = AdaptiveInitial()

    def parameters(self, scenario) -> np.ndarray:
        use_first = self.initial.y_hat is None
        return np.array([self.k, self.gamma, 1.0 if use_first else 0.0])

    def initial_state(self, scenario) -> np.ndarray:
        y_hat = 0.0 if self.initial.y_hat is None else self.initial.y_hat
        return np.array([y_hat, self.initial.theta, self.initial.epsilon])

    def internals(self):
        return (
            Signal("theta", "m/s", "θ̂_T, the adapted derivative (the velocity estimate)"),
            Signal("epsilon", "m/s", "ε̂_T, the adapted switching gain"),
            Signal("filter_error", "m", "e_T = ŷ_T − y_m, the observer error"),
        )


@njit(cache=True)
def init(p, s, ym0):
    if p[2] != 0.0:
        s[Y_HAT] = ym0


@njit(cache=True)
def update(p, s, ym, v, ts, out):
    k, gamma = p[0], p[1]
    e = s[Y_HAT] - ym
    theta, eps = s[THETA], s[EPS]
    out[0], out[1], out[2] = theta, eps, e
    s[Y_HAT] += ts * (-k * e + theta - eps * np.sign(e))
    s[THETA] = theta - ts * gamma * e
    s[EPS] = eps + ts * abs(e)
    return theta
