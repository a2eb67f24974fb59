"""The adaptive differential filter of Mitsunaga & Matsuo 2008 (eqs. 9–11, f(y) = y, ξ = 1).

    e_T  = ŷ_T − y_m
    ŷ_T' = −k e_T + θ̂_T − ε̂_T sgn(e_T)
    θ̂_T' = −γ e_T                         (eq. 10 prints θ̂_T = −γ e_T: an erratum)
    ε̂_T' = |e_T|
    v̂ = θ̂_T

Two robustness modifications that are not in the paper, both off by default (0 reproduces the
paper's filter bit for bit): σ-modification of the switching gain, ε̂_T' = |e_T| − leakage·ε̂_T
(the leakage of Ioannou & Sun, *Robust Adaptive Control*, 1996, ch. 8; it bounds ε̂_T under noise,
at max(ε̂_T(0), max|e_T|/leakage)), and a dead zone: θ̂_T and ε̂_T are frozen while |e_T| < deadzone
(Ioannou & Sun, ch. 8; ŷ_T still moves): with a dead zone of a few noise std, ε̂_T grows only on
the samples where |e_T| exceeds it.

Discretised by forward Euler at Ts (`discretisation: euler`, the default): v̂_k = θ̂_T,k, then the
state advances with y_m,k. Its linear part is stable only for γ Ts < k < 2/Ts + γ Ts/2 (Jury's test
on μ² + (kTs − 2)μ + 1 − kTs + γTs², docs/model.md §3; `euler_stable`), where the continuous filter
is stable for every k, γ > 0. `discretisation: exact` integrates the linear part exactly over a
first-order hold of y_m, with an implicit relay (frictionlab.model.estimators.adaptive_exact): stable
for every k, γ > 0 and Ts. Once the filter slides (e_T ≡ 0) θ̂_T stops adapting and the switching term
carries the mismatch; ε̂_T − ε̂_T(0) = TV(θ̂_T)/γ grows as long as θ̂_T moves (docs/model.md §3).
θ̂_T, ε̂_T and e_T are recorded so that this shows.
"""

import math
from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field

from frictionlab.model.component import Estimator, Section, Signal
from frictionlab.model.estimators import adaptive_exact
from frictionlab.model.registry import ESTIMATORS

Y_HAT, THETA, EPS = 0, 1, 2


class AdaptiveInitial(Section):
    theta: float = Field(0.0, description="θ̂_T(0), the initial velocity estimate [m/s]")
    epsilon: float = Field(0.0, ge=0, description="ε̂_T(0), the initial switching gain [m/s]")
    y_hat: float | None = Field(None, description="ŷ_T(0) [m]; null: the first measurement")


@ESTIMATORS.register
class AdaptiveFilter(Estimator):
    summary = "Mitsunaga & Matsuo's adaptive differential filter (paper eqs. 9-11)"

    kind: Literal["adaptive"] = "adaptive"
    k: float = Field(1.0, gt=0, description="observer gain k [1/s]")
    gamma: float = Field(0.5, gt=0, description="adaptation gain γ [1/s²]")
    leakage: float = Field(
        0.0,
        ge=0,
        description="leakage of ε̂_T, ε̂_T' = |e_T| − leakage·ε̂_T [1/s]; 0: the paper's law",
    )
    deadzone: float = Field(
        0.0,
        ge=0,
        description="no adaptation of θ̂_T, ε̂_T while |e_T| < deadzone [m]; 0: the paper's law",
    )
    discretisation: Literal["euler", "exact"] = Field(
        "euler",
        description="euler: forward Euler at Ts (the lab's reading); exact: the linear part "
        "integrated exactly over a first-order hold of y_m, implicit relay (docs/model.md §3)",
    )
    initial: AdaptiveInitial = AdaptiveInitial()

    def parameters(self, scenario) -> np.ndarray:
        use_first = self.initial.y_hat is None
        p = [self.k, self.gamma, 1.0 if use_first else 0.0, self.leakage, self.deadzone]
        if self.discretisation == "euler":
            return np.array([*p, 0.0])
        ts = scenario.simulation.sample_time
        return np.array([*p, 1.0, *adaptive_exact.parameters(self.k, self.gamma, self.leakage, ts)])

    def lanes_unsupported(self) -> str | None:
        if self.discretisation != "euler":  # the lane form is the Euler step only
            return "adaptive with discretisation: exact has no lane form"
        return None

    def initial_state(self, scenario) -> np.ndarray:
        y_hat = 0.0 if self.initial.y_hat is None else self.initial.y_hat
        state = [y_hat, self.initial.theta, self.initial.epsilon]
        return np.array(state if self.discretisation == "euler" else [*state, 0.0, 0.0])

    def internals(self):
        return (
            Signal("theta", "m/s", "θ̂_T, the adapted derivative (the velocity estimate)"),
            Signal("epsilon", "m/s", "ε̂_T, the adapted switching gain"),
            Signal("filter_error", "m", "e_T = ŷ_T − y_m, the observer error"),
        )


def euler_stable(k: float, gamma: float, ts: float) -> bool:
    """Whether the forward-Euler step of the linear part (ε̂_T ≡ 0) is asymptotically stable:
    γ Ts < k < 2/Ts + γ Ts/2. Its map is z ↦ (I + Ts A) z with A = [[−k, 1], [−γ, 0]] in
    z = (e_T, θ̂_T); the characteristic polynomial μ² + a1 μ + a0, a1 = kTs − 2,
    a0 = 1 − kTs + γTs², has both roots inside the unit circle iff |a0| < 1 and 1 ± a1 + a0 > 0
    (Jury): 1 + a1 + a0 = γTs² > 0 always, a0 < 1 ⇔ γTs < k (a complex pair has |μ|² = a0),
    1 − a1 + a0 > 0 ⇔ kTs < 2 + γTs²/2 (a real root through −1), and a0 > −1 follows."""
    return gamma * ts < k < 2.0 / ts + 0.5 * gamma * ts


def euler_radius(k: float, gamma: float, ts: float) -> float:
    """The spectral radius of I + Ts A (see `euler_stable`): below 1 inside the region, 1 on its
    boundary γ Ts = k (a complex pair on the unit circle)."""
    a1, a0 = k * ts - 2.0, 1.0 - k * ts + gamma * ts * ts
    disc = a1 * a1 - 4.0 * a0
    if disc < 0.0:
        return math.sqrt(a0)
    r = math.sqrt(disc)
    return max(abs(-a1 + r), abs(-a1 - r)) / 2.0


@njit(cache=True)
def init(p, s, ym0):
    if p[2] != 0.0:
        s[Y_HAT] = ym0
    if p[5] != 0.0:
        s[adaptive_exact.Y_PREV] = ym0


@njit(cache=True)
def update(p, s, ym, v, ts, out):
    if p[5] != 0.0:
        return adaptive_exact.update(p, s, ym, ts, out)
    k, gamma, leakage, deadzone = p[0], p[1], p[3], p[4]
    e = s[Y_HAT] - ym
    theta, eps = s[THETA], s[EPS]
    out[0], out[1], out[2] = theta, eps, e
    s[Y_HAT] += ts * (-k * e + theta - eps * np.sign(e))
    if not abs(e) < deadzone:  # written so that deadzone = 0 always adapts, even on NaN
        s[THETA] = theta - ts * gamma * e
        if leakage == 0.0:  # the paper's law exactly (0·ε̂ would turn an infinite ε̂ into NaN)
            s[EPS] = eps + ts * abs(e)
        else:
            s[EPS] = eps + ts * (abs(e) - leakage * eps)
    return theta


@njit
def init_lane(P, S, i, ym0):
    """`init` for lane i of a batch (frictionlab.model.component, "Lane forms")."""
    if P[2, i] != 0.0:
        S[Y_HAT, i] = ym0


@njit
def update_lane(P, S, i, ym, v, ts):
    """`update` for lane i of a batch: the same expressions, the adaptation chosen rather than
    branched to (so that a loop over lanes has no branch)."""
    k, gamma, leakage, deadzone = P[0, i], P[1, i], P[3, i], P[4, i]
    e = S[Y_HAT, i] - ym
    theta, eps = S[THETA, i], S[EPS, i]
    S[Y_HAT, i] += ts * (-k * e + theta - eps * np.sign(e))
    adapt = not abs(e) < deadzone
    grown = eps + ts * abs(e) if leakage == 0.0 else eps + ts * (abs(e) - leakage * eps)
    S[THETA, i] = theta - ts * gamma * e if adapt else theta
    S[EPS, i] = grown if adapt else eps
    return theta
