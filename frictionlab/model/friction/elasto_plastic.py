"""The elasto-plastic model of Dupont, Hayward, Armstrong & Altpeter, "Single state elastoplastic
friction models", IEEE TAC 47(5), 2002: LuGre with a purely elastic range, so that a force below
break-away gives a spring and no drift under vibration. One state, the deflection z [m].

    z' = v (1 − α(z, v) z / z_ss(v)) = v − α(z, v) σ0 |v| z / g(v),   z_ss(v) = sgn(v) g(v)/σ0
    F  = σ0 z + σ1 z' + σ2 v
    α(z, v) = 0                                             sgn(z) ≠ sgn(v)      (unloading: elastic)
            = 0                                             |z| ≤ z_ba           (elastic)
            = ½ sin(π (|z| − (z_max + z_ba)/2) / (z_max − z_ba)) + ½     z_ba < |z| < z_max
            = 1                                             |z| ≥ z_max          (LuGre)

with z_max = |z_ss(v)| = g(v)/σ0 (the paper allows z_max ≤ |z_ss|; this is its simplest choice)
and the break-away deflection 0 < z_ba < fc/σ0 ≤ z_max (default half of fc/σ0). Steady state:
LuGre's, sgn(v) g(v) + σ2 v (α = 1 there).
"""

import math
from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field, model_validator

from frictionlab.model.component import Friction
from frictionlab.model.friction.curve import stribeck_curve
from frictionlab.model.friction.lugre import stiction_above_coulomb
from frictionlab.model.lugre import SIGMA0, SIGMA1, SIGMA2, stribeck
from frictionlab.model.registry import FRICTIONS

BREAKAWAY = 7  # z_ba [m], after the common head


@FRICTIONS.register
class ElastoPlastic(Friction):
    """Elasto-plastic friction (Dupont et al. 2002): LuGre with an elastic range |z| ≤ z_ba."""

    summary = "elasto-plastic (Dupont et al. 2002): LuGre with an elastic range, no drift"

    kind: Literal["elasto-plastic"] = "elasto-plastic"
    sigma0: float = Field(5.0, gt=0, description="bristle stiffness σ0 [N/m]")
    sigma1: float = Field(4.47213595499958, gt=0, description="bristle damping σ1 [N s/m]")
    sigma2: float = Field(0.01, ge=0, description="viscous coefficient σ2 [N s/m]")
    fc: float = Field(1.0, gt=0, description="Coulomb level fc [N]")
    fs: float = Field(1.5, gt=0, description="stiction level fs [N]")
    vs: float = Field(0.1, gt=0, description="Stribeck velocity vs [m/s]")
    breakaway: float | None = Field(
        None, gt=0, description="break-away deflection z_ba < fc/σ0 [m]; null: fc/(2 σ0)"
    )

    @model_validator(mode="after")
    def _ranges(self):
        stiction_above_coulomb(self.fc, self.fs)
        if self.breakaway is not None and self.breakaway >= self.fc / self.sigma0:
            raise ValueError(
                f"breakaway: must be < fc/sigma0 = {self.fc / self.sigma0:g} m, the smallest "
                f"steady deflection (got {self.breakaway:g})"
            )
        return self

    @property
    def z_ba(self) -> float:
        return 0.5 * self.fc / self.sigma0 if self.breakaway is None else self.breakaway

    def vector(self, mass: float) -> np.ndarray:
        head = [mass, self.sigma0, self.sigma1, self.sigma2, self.fc, self.fs, self.vs]
        return np.array([*head, self.z_ba], dtype=np.float64)

    def initial_state(self, bristle: float) -> np.ndarray:
        return np.array([bristle], dtype=np.float64)

    def steady(self, v) -> np.ndarray:
        return stribeck_curve(self.vector(1.0), v)

    def lugre_equivalent(self) -> dict[str, float | None]:
        return {"sigma0": self.sigma0, "sigma1": self.sigma1, "sigma2": self.sigma2}


@njit(cache=True, inline="always")
def plasticity(p, z, v, g):
    """α(z, v) ∈ [0, 1], with g = g(v)."""
    if z * v <= 0.0:
        return 0.0
    a, zba, zmax = abs(z), p[BREAKAWAY], g / p[SIGMA0]
    if a <= zba:
        return 0.0
    if a >= zmax:
        return 1.0
    return 0.5 * math.sin(math.pi * (a - 0.5 * (zmax + zba)) / (zmax - zba)) + 0.5


@njit(cache=True, inline="always")
def rates(p, v, u, s):
    z = s[0]
    g = stribeck(p, v)
    return (v - plasticity(p, z, v, g) * p[SIGMA0] * abs(v) * z / g,)


@njit(cache=True, inline="always")
def force(p, v, u, s, ds):
    return p[SIGMA0] * s[0] + p[SIGMA1] * ds[0] + p[SIGMA2] * v


@njit(cache=True, inline="always")
def update(p, u, x):
    return x


@njit(cache=True, inline="always")
def deflection(p, s):
    return s[0]
