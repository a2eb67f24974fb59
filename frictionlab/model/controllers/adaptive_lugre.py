"""Adaptive LuGre friction compensation with a fuzzy expansion of α (Canudas de Wit & Ge, CDC 1997,
the paper's [3], as used by Mitsunaga & Matsuo 2008, eqs. 16–18, 21–33; docs/model.md §4).

    e = y_d − y_m,  ê = y_d' − v̂,  ρ = σ0/σ1,  c = (Kp − ρ Kd + M ρ²)/σ0
    z̃  = (M/σ1) ê + ((Kd − M ρ)/σ1) e + e_f        e_f' = −ρ e_f + c ρ e
    ẑ'  = v̂ − k̂ᵀζ(v̂) |v̂| ẑ + k0 z̃ + k1 e
    F̂  = σ0 ẑ + σ1 ẑ' + σ2 v̂                       u = M y_d'' + Kd ê + Kp e + F̂
    k̂'  = −(γ_k / k1) ζ(v̂) |v̂| z̃ ẑ

M, σ0, σ1, σ2 are the controller's nominal values. States advance by forward Euler at Ts, after u.
"""

from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field, field_validator, model_validator

from frictionlab.model.component import Controller, Section, Signal
from frictionlab.model.controllers.nominal import (
    DAMPING,
    GAINS_HELP,
    Nominal,
    check_gains,
    pd_gains,
)
from frictionlab.model.fuzzy import basis, basis_lane
from frictionlab.model.registry import CONTROLLERS

# parameter vector layout
M, S0, S1, S2, KP, KD, K0, K1, GAIN, RHO, C, N = range(12)
BASIS = 12  # centres then widths follow
# state vector layout: ẑ, e_f, k̂ (n), then ζ scratch (n)
ZHAT, EF, WEIGHTS = 0, 1, 2
NB = 0  # the number of fuzzy sets in `update_lane`: fixed when a batched kernel is generated
# The most fuzzy sets: the loop evaluates every one at each step, and the record keeps k̂ (one
# column each): 1,000 of them make a 300 s run of the paper's example ~20 s and 2.4 GB of record.
MAX_CENTRES = 1000


class Fuzzy(Section):
    """Gaussian fuzzy sets on the velocity axis (paper eqs. 13–15)."""

    centers: list[float] = Field(
        [-1.0, -0.5, 0.0, 0.5, 1.0],
        min_length=1,
        max_length=MAX_CENTRES,
        description="v̄_j [m/s]",
    )
    widths: float | list[float] = Field(0.5, description="σ_j, one for all or one per centre [m/s]")

    @field_validator("widths")
    @classmethod
    def _positive(cls, w):
        if any(x <= 0 for x in np.atleast_1d(w)):
            raise ValueError(f"must be > 0 (got {w})")
        return w

    @model_validator(mode="after")
    def _one_per_centre(self):
        if isinstance(self.widths, list) and len(self.widths) != len(self.centers):
            raise ValueError(
                f"widths: need one per centre ({len(self.centers)}), got {len(self.widths)}"
            )
        return self

    def width_array(self) -> np.ndarray:
        return np.broadcast_to(np.asarray(self.widths, dtype=float), (len(self.centers),)).copy()


class LuGreInitial(Section):
    bristle: float = Field(0.0, description="ẑ(0) [m]")
    filter: float = Field(0.0, description="e_f(0) [m]")
    weights: float | list[float] = Field(
        0.0, description="k̂(0), one for all or one per centre [1/m]"
    )


@CONTROLLERS.register
class AdaptiveLuGre(Controller):
    summary = "Canudas de Wit adaptive LuGre compensator with fuzzy alpha (paper eqs. 16-33)"

    kind: Literal["adaptive-lugre"] = "adaptive-lugre"
    kp: float = Field(1.0, gt=0, description="position gain Kp [N/m]")
    kd: float = Field(1.0, gt=0, description="velocity gain Kd [N s/m]")
    bandwidth: float | None = Field(None, gt=0, description=GAINS_HELP["bandwidth"])
    damping: float = Field(DAMPING, gt=0, description=GAINS_HELP["damping"])
    k0: float = Field(1.0, gt=0, description="observer gain on z̃, k0 [1/s]")
    k1: float = Field(0.1, gt=0, description="observer gain on e, k1 [1/s]")
    adaptation_gain: float = Field(50.0, gt=0, description="γ_k in Γ = γ_k I [1/(m⁴ s)]")
    fuzzy: Fuzzy = Fuzzy()
    nominal: Nominal = Nominal()
    initial: LuGreInitial = LuGreInitial()

    @model_validator(mode="after")
    def _gains(self):
        check_gains(self)
        return self

    @model_validator(mode="after")
    def _weights_per_centre(self):
        w = self.initial.weights
        if isinstance(w, list) and len(w) != len(self.fuzzy.centers):
            raise ValueError(
                f"initial.weights: need one per centre ({len(self.fuzzy.centers)}), got {len(w)}"
            )
        return self

    def check(self, scenario) -> str | None:
        missing = self.nominal.missing(scenario.plant)
        if missing:
            kind = scenario.plant.friction.kind_key
            return (
                f"controller.nominal.{missing[0]}: the plant's friction model {kind!r} has no "
                f"LuGre {', '.join(missing)} for the compensator to assume (docs/model.md §10); "
                f"give controller.nominal.{missing[0]}"
            )
        return None

    def gains(self, scenario) -> tuple[float, float]:
        """(Kp [N/m], Kd [N s/m]) in use: kp and kd, or those of the bandwidth (on the nominal
        mass, which every plant model has)."""
        mass = scenario.plant.mass if self.nominal.mass is None else self.nominal.mass
        return pd_gains(self, mass)

    def parameters(self, scenario) -> np.ndarray:
        m, s0, s1, s2 = self.nominal.resolve(scenario.plant)
        kp, kd = self.gains(scenario)
        rho = s0 / s1
        c = (kp - rho * kd + m * rho * rho) / s0
        head = [
            m,
            s0,
            s1,
            s2,
            kp,
            kd,
            self.k0,
            self.k1,
            self.adaptation_gain,
            rho,
            c,
            len(self.fuzzy.centers),
        ]
        return np.concatenate([head, self.fuzzy.centers, self.fuzzy.width_array()])

    def lane_sizes(self, scenario) -> dict[str, int]:
        return {"NB": len(self.fuzzy.centers)}

    def initial_state(self, scenario) -> np.ndarray:
        n = len(self.fuzzy.centers)
        weights = np.broadcast_to(np.asarray(self.initial.weights, dtype=float), (n,))
        return np.concatenate([[self.initial.bristle, self.initial.filter], weights, np.zeros(n)])

    def signals(self):
        return (
            Signal("friction_estimate", "N", "F̂ = σ0 ẑ + σ1 ẑ' + σ2 v̂"),
            Signal("bristle_estimate", "m", "ẑ, the observed bristle deflection"),
            Signal(
                "weights",
                "1/m",
                "k̂, the adapted fuzzy weights of α",
                width=len(self.fuzzy.centers),
                axis="basis",
                axis_values=tuple(self.fuzzy.centers),
                axis_units="m/s",
                axis_description="v̄_j, the centre of each fuzzy set",
            ),
        )


@njit(cache=True)
def update(p, s, t, yd, yd1, yd2, ym, vhat, ts, out):
    n = int(p[N])
    k_hat = s[WEIGHTS : WEIGHTS + n]
    zeta = s[WEIGHTS + n : WEIGHTS + 2 * n]
    basis(vhat, p[BASIS : BASIS + n], p[BASIS + n : BASIS + 2 * n], zeta)

    e = yd - ym
    e_dot = yd1 - vhat
    z_hat, e_f = s[ZHAT], s[EF]
    z_tilde = (p[M] / p[S1]) * e_dot + ((p[KD] - p[M] * p[RHO]) / p[S1]) * e + e_f
    speed = abs(vhat)
    alpha_hat = 0.0
    for j in range(n):
        alpha_hat += k_hat[j] * zeta[j]
    z_hat_dot = vhat - alpha_hat * speed * z_hat + p[K0] * z_tilde + p[K1] * e
    f_hat = p[S0] * z_hat + p[S1] * z_hat_dot + p[S2] * vhat
    u = p[M] * yd2 + p[KD] * e_dot + p[KP] * e + f_hat

    out[0], out[1] = f_hat, z_hat
    for j in range(n):
        out[2 + j] = k_hat[j]

    rate = -(p[GAIN] / p[K1]) * speed * z_tilde * z_hat
    s[ZHAT] = z_hat + ts * z_hat_dot
    s[EF] = e_f + ts * (-p[RHO] * e_f + p[C] * p[RHO] * e)
    for j in range(n):
        k_hat[j] += ts * rate * zeta[j]
    return u


@njit
def update_lane(P, S, i, t, yd, yd1, yd2, ym, vhat, ts):
    """`update` for lane i of a batch (frictionlab.model.component, "Lane forms"), its NB fuzzy
    sets fixed."""
    zeta = WEIGHTS + NB  # the rows of ζ in S, after k̂'s
    basis_lane(vhat, P, BASIS, S, zeta, i)

    e = yd - ym
    e_dot = yd1 - vhat
    z_hat, e_f = S[ZHAT, i], S[EF, i]
    z_tilde = (P[M, i] / P[S1, i]) * e_dot + ((P[KD, i] - P[M, i] * P[RHO, i]) / P[S1, i]) * e + e_f
    speed = abs(vhat)
    alpha_hat = 0.0
    for j in range(NB):
        alpha_hat += S[WEIGHTS + j, i] * S[zeta + j, i]
    z_hat_dot = vhat - alpha_hat * speed * z_hat + P[K0, i] * z_tilde + P[K1, i] * e
    f_hat = P[S0, i] * z_hat + P[S1, i] * z_hat_dot + P[S2, i] * vhat
    u = P[M, i] * yd2 + P[KD, i] * e_dot + P[KP, i] * e + f_hat

    rate = -(P[GAIN, i] / P[K1, i]) * speed * z_tilde * z_hat
    S[ZHAT, i] = z_hat + ts * z_hat_dot
    S[EF, i] = e_f + ts * (-P[RHO, i] * e_f + P[C, i] * P[RHO, i] * e)
    for j in range(NB):
        S[WEIGHTS + j, i] += ts * rate * S[zeta + j, i]
    return u, f_hat
