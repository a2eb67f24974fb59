"""Dahl's solid friction: one state, the friction force F_d [N] as a function of the displacement
(P. R. Dahl, "A solid friction model", Aerospace Corp. TOR-0158(3107-18)-1, 1968; "Solid friction
damping of mechanical vibrations", AIAA J. 14(12), 1976), in the form of Olsson, Åström, Canudas
de Wit, Gäfvert & Lischinsky, "Friction models and friction compensation", Eur. J. Control 4(3),
1998, with a viscous term added:

    dF_d/dx = σ0 |1 − sgn(v) F_d/fc|^α sgn(1 − sgn(v) F_d/fc),   F_d' = v dF_d/dx
    F = F_d + σ2 v

σ0 [N/m] is the stiffness at F_d = 0 (the presliding spring), α ≥ 0 the shape. Steady state at
constant v ≠ 0: F_d = sgn(v) fc, F = sgn(v) fc + σ2 v: no Stribeck drop, no stiction; F depends on
the path, not on the velocity (no frictional lag). With α = 1 it is LuGre with fs = fc and
σ1 = σ2 = 0 (Canudas de Wit et al. 1995, Sec. II), with F_d = σ0 z. The record's `bristle` is
F_d/σ0, that z.
"""

from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field

from frictionlab.model.component import Friction
from frictionlab.model.friction.curve import sgn
from frictionlab.model.lugre import FC, SIGMA0, SIGMA2
from frictionlab.model.registry import FRICTIONS

ALPHA = 7  # the exponent α, after the common head


@FRICTIONS.register
class Dahl(Friction):
    """Dahl's model: the friction force as a state of the displacement."""

    summary = "Dahl (1968, 1976): one state, the friction force; no Stribeck, no stiction"

    kind: Literal["dahl"] = "dahl"
    sigma0: float = Field(5.0, gt=0, description="stiffness σ0 = dF/dx at F = 0 [N/m]")
    sigma2: float = Field(0.01, ge=0, description="viscous coefficient σ2 [N s/m]")
    fc: float = Field(1.0, gt=0, description="Coulomb level fc [N]")
    alpha: float = Field(1.0, ge=0, le=10, description="shape exponent α [-]")

    def vector(self, mass: float) -> np.ndarray:
        # fs = fc and vs = 1 keep the common g(v) defined (= fc); σ1 unused
        head = [mass, self.sigma0, 0.0, self.sigma2, self.fc, self.fc, 1.0]
        return np.array([*head, self.alpha], dtype=np.float64)

    def initial_state(self, bristle: float) -> np.ndarray:
        return np.array([self.sigma0 * bristle], dtype=np.float64)

    def steady(self, v) -> np.ndarray:
        v = np.asarray(v, dtype=float)
        return np.sign(v) * self.fc + self.sigma2 * v

    def lugre_equivalent(self) -> dict[str, float | None]:
        return {"sigma0": self.sigma0, "sigma1": None, "sigma2": self.sigma2}


@njit(cache=True, inline="always")
def rates(p, v, u, s):
    r = 1.0 - sgn(v) * s[0] / p[FC]
    if p[ALPHA] == 1.0:  # the LuGre limit, without a power
        return (p[SIGMA0] * v * r,)
    return (p[SIGMA0] * v * sgn(r) * abs(r) ** p[ALPHA],)


@njit(cache=True, inline="always")
def force(p, v, u, s, ds):
    return s[0] + p[SIGMA2] * v


@njit(cache=True, inline="always")
def update(p, u, x):
    return x


@njit(cache=True, inline="always")
def deflection(p, s):
    return s[0] / p[SIGMA0]
