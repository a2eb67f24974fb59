"""LuGre dynamic friction as a block of the plant (Canudas de Wit, Olsson, Åström & Lischinsky,
IEEE TAC 40(3), 1995; docs/model.md §1): one state, the mean bristle deflection z [m].

    z' = v − σ0 |v| z / g(v),    F = σ0 z + σ1 z' + σ2 v,    g(v) = fc + (fs − fc) exp(−(v/vs)²)

Steady state at constant v ≠ 0: z = sgn(v) g(v)/σ0, F = sgn(v) g(v) + σ2 v. The laws are those of
frictionlab.model.lugre, called here so that a run of the paper's plant is the same arithmetic as
before the plant had a choice of friction models, bit for bit.
"""

from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field, model_validator

from frictionlab.model import lugre
from frictionlab.model.component import Friction
from frictionlab.model.lugre import SIGMA0, SIGMA1, SIGMA2, bristle_rate
from frictionlab.model.registry import FRICTIONS


def stiction_above_coulomb(fc: float, fs: float) -> None:
    """fs ≥ fc: the Stribeck curve falls from fs at rest to fc (a ValueError naming fs)."""
    if fs < fc:
        raise ValueError(f"fs: must be >= fc = {fc} (got {fs})")


@FRICTIONS.register
class LuGre(Friction):
    """LuGre parameters of the contact (Canudas de Wit et al. 1995)."""

    summary = "LuGre (Canudas de Wit et al. 1995): one bristle state z"

    kind: Literal["lugre"] = "lugre"
    sigma0: float = Field(5.0, gt=0, description="bristle stiffness σ0 [N/m]")
    sigma1: float = Field(4.47213595499958, gt=0, description="bristle damping σ1 [N s/m]")
    sigma2: float = Field(0.01, ge=0, description="viscous coefficient σ2 [N s/m]")
    fc: float = Field(1.0, gt=0, description="Coulomb level fc [N]")
    fs: float = Field(1.5, gt=0, description="stiction level fs [N]")
    vs: float = Field(0.1, gt=0, description="Stribeck velocity vs [m/s]")

    @model_validator(mode="after")
    def _stiction_above_coulomb(self):
        stiction_above_coulomb(self.fc, self.fs)
        return self

    def vector(self, mass: float) -> np.ndarray:
        return np.array(
            [mass, self.sigma0, self.sigma1, self.sigma2, self.fc, self.fs, self.vs],
            dtype=np.float64,
        )

    def initial_state(self, bristle: float) -> np.ndarray:
        return np.array([bristle], dtype=np.float64)

    def steady(self, v) -> np.ndarray:
        return lugre.steady_force(self.vector(1.0), v)

    def lugre_equivalent(self) -> dict[str, float | None]:
        return {"sigma0": self.sigma0, "sigma1": self.sigma1, "sigma2": self.sigma2}


@njit(cache=True, inline="always")
def rates(p, v, u, s):
    return (bristle_rate(p, v, s[0]),)


@njit(cache=True, inline="always")
def force(p, v, u, s, ds):
    return p[SIGMA0] * s[0] + p[SIGMA1] * ds[0] + p[SIGMA2] * v


@njit(cache=True, inline="always")
def update(p, u, x):
    return x


@njit(cache=True, inline="always")
def deflection(p, s):
    return s[0]
