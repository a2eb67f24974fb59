"""The adaptive differential filter's sample step with its linear part integrated exactly
(`estimator.discretisation: exact` of the `adaptive` block; docs/model.md §3).

In error coordinates z = (e_T, θ̂_T), e_T = ŷ_T − y_m, the filter (eqs. 9–10) is

    z' = A z + e1 (w − y_m'),   A = [[−k, 1], [−γ, 0]],   e1 = (1, 0)ᵀ,   w = −ε̂_T sgn(e_T),

whose linear part has the characteristic polynomial s² + k s + γ: stable for every k, γ > 0.
Over the step from t_{j−1} to t_j the measurement is taken linear (first-order hold: y_m' is its
step mean v̄_j = (y_m,j − y_m,j−1)/Ts, exact for a ramp) and the relay w is held, so that

    z_j = Φ z_{j−1} + g (w_j − v̄_j),   Φ = e^{A Ts},   g = ∫₀^Ts e^{A τ} e1 dτ = (Φ12, Φ22 − 1)

(g from Φ' = Φ A). Φ has the eigenvalues e^{λ Ts} of the continuous filter, inside the unit
circle for every k, γ > 0 and every Ts: no step limit, unlike forward Euler (docs/model.md §3).

- The relay is implicit: w_j ∈ −ε̂ Sgn(e_T,j), the set-valued sign at the end of the step (V. Acary
  and B. Brogliato, "Implicit Euler numerical scheme and chattering-free implementation of sliding
  mode systems", Systems & Control Letters 59, 2010, pp. 284–293). With e_pred the step without
  relay: |e_pred| ≤ g1 ε̂ gives w = −e_pred/g1 and e_T,j = 0 exactly (the discrete equivalent
  control, |w| ≤ ε̂: the filter slides without chattering); else w = −ε̂ sgn(e_pred). It needs
  g1 = Φ12 > 0 (true unless an underdamped filter turns by more than half a period in one step);
  otherwise the relay is held at −ε̂ sgn(e_T,j−1).
- ε̂_T' = |e_T| with θ̂_T' = −γ e_T makes ε̂_T − ε̂_T(0) = TV(θ̂_T)/γ; the step keeps that identity,
  ε̂ += |θ̂_T,j − θ̂_T,j−1|/γ (the exact integral of |e_T| whenever e_T keeps its sign over the step).
  A leakage λ is integrated exactly as well: ε̂_j = e^{−λTs} ε̂_{j−1} + (1 − e^{−λTs})/(λTs) · |Δθ̂|/γ.
- In the dead zone (|e_T,j−1| < deadzone) θ̂_T and ε̂_T are frozen and e_T' = −k e_T + θ̂_T + w − v̄
  is integrated exactly: e_j = a e_{j−1} + b (θ̂_T + w − v̄), a = e^{−k Ts}, b = (1 − a)/k.

Causality: the step to t_j needs y_m,j, so the output at t_j is read after it (v̂_j uses y_m,j, one
sample fresher than the Euler filter's; a documented exception to docs/simulation.md step 3, as for
finite-difference and kalman). Φ, g are made for `simulation.sample_time`; called with another Ts
the update returns NaN.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# the state of the exact filter: the Euler filter's three, the previous measurement, started
Y_HAT, THETA, EPS, Y_PREV, STARTED = 0, 1, 2, 3, 4
# parameters after the Euler filter's (k, γ, use_first, leakage, deadzone, discretisation)
TS, P11, P12, P21, P22, G1, G2, A, B, CL, DL = range(6, 17)
SERIES = 1.0  # |d² Ts²| below this: C and S from their power series (see `transition`)


def transition(k: float, gamma: float, ts: float) -> tuple[float, ...]:
    """(Φ11, Φ12, Φ21, Φ22, g1, g2) of Φ = e^{A ts}, A = [[−k, 1], [−γ, 0]], g = (Φ12, Φ22 − 1).

    With s = −k/2 and N = A − s I, N² = d² I where d² = k²/4 − γ, so e^{A t} = e^{s t}(C I + S N),
    C = cosh(d t), S = sinh(d t)/d: entire functions of q = d² t² (C = Σ qⁿ/(2n)!,
    S = t Σ qⁿ/(2n+1)!), one formula for real, repeated and complex eigenvalues. |q| < 1: the
    series (14 terms: q¹⁴/28! < 1e-29), which covers k² = 4γ without a 0/0; q ≥ 1 (overdamped): the
    two real eigenvalues λ_f = −k/2 − d and λ_s = γ/λ_f (no cancellation, no overflow of cosh);
    q ≤ −1: cos and sin of ω = √(−d²). d² is formed as (k/2 − √γ)(k/2 + √γ), and Φ22 − 1 through
    expm1 in the series branch, so that small steps keep their relative accuracy."""
    h = 0.5 * k
    root = math.sqrt(gamma)
    d2 = (h - root) * (h + root)
    q = d2 * ts * ts
    if abs(q) < SERIES:
        c_minus_1, s_series, term_c, term_s = 0.0, 1.0, 1.0, 1.0
        for n in range(1, 15):
            term_c *= q / ((2 * n - 1) * (2 * n))
            term_s *= q / ((2 * n) * (2 * n + 1))
            c_minus_1 += term_c
            s_series += term_s
        decay = math.exp(-h * ts)
        ec_minus_1 = math.expm1(-h * ts) * (1.0 + c_minus_1) + c_minus_1
        es = decay * s_series * ts
    elif q > 0.0:
        d = math.sqrt(d2)
        fast = -h - d
        slow = gamma / fast  # = −k/2 + d, without the cancellation
        xs, xf = math.exp(slow * ts), math.exp(fast * ts)
        ec_minus_1 = 0.5 * (math.expm1(slow * ts) + math.expm1(fast * ts))
        es = (xs - xf) / (2.0 * d)
    else:
        w = math.sqrt(-d2)
        decay = math.exp(-h * ts)
        ec_minus_1 = decay * math.cos(w * ts) - 1.0
        es = decay * math.sin(w * ts) / w
    p11 = 1.0 + ec_minus_1 - h * es
    p12 = es
    p21 = -gamma * es
    p22 = 1.0 + ec_minus_1 + h * es
    return p11, p12, p21, p22, p12, ec_minus_1 + h * es


def parameters(k: float, gamma: float, leakage: float, ts: float) -> list[float]:
    """The exact step's parameters from TS on: ts, Φ, g, the dead zone's a, b and the leakage's
    e^{−λTs}, (1 − e^{−λTs})/(λTs) (1, 1 without leakage)."""
    a = math.exp(-k * ts)
    b = -math.expm1(-k * ts) / k
    x = leakage * ts
    cl, dl = (math.exp(-x), -math.expm1(-x) / x) if x > 0.0 else (1.0, 1.0)
    return [ts, *transition(k, gamma, ts), a, b, cl, dl]


@njit(cache=True)
def relay(e_pred, g, eps, e_old):
    """The implicit relay's w for a step whose relay enters e through g (see the module)."""
    if g > 0.0:
        if abs(e_pred) <= g * eps:
            return -e_pred / g
        return -eps if e_pred > 0.0 else eps
    return -eps * np.sign(e_old)


@njit(cache=True)
def update(p, s, ym, ts, out):
    """One sample of the exact filter: advance from t_{j−1} to t_j on y_m,j, then read."""
    if ts != p[TS]:  # Φ, g belong to another sample time: fail loudly rather than be quietly wrong
        return np.nan
    if s[STARTED] != 0.0:
        gamma, deadzone = p[1], p[4]
        e, theta, eps = s[Y_HAT] - s[Y_PREV], s[THETA], s[EPS]
        vbar = (ym - s[Y_PREV]) / ts
        if not abs(e) < deadzone:  # as the Euler filter: deadzone = 0 always adapts
            e_pred = p[P11] * e + p[P12] * theta - p[G1] * vbar
            t_pred = p[P21] * e + p[P22] * theta - p[G2] * vbar
            w = relay(e_pred, p[G1], eps, e)
            e_new = e_pred + p[G1] * w
            theta_new = t_pred + p[G2] * w
            s[EPS] = p[CL] * eps + p[DL] * abs(theta_new - theta) / gamma
            s[THETA] = theta_new
        else:
            e_pred = p[A] * e + p[B] * (theta - vbar)
            e_new = e_pred + p[B] * relay(e_pred, p[B], eps, e)
        s[Y_HAT] = ym + e_new
    s[STARTED] = 1.0
    s[Y_PREV] = ym
    out[0], out[1], out[2] = s[THETA], s[EPS], s[Y_HAT] - ym
    return s[THETA]
