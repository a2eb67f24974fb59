"""Static friction: Coulomb + viscous + Stribeck, smoothed at zero velocity (no state).

    F = g(v) tanh(v/ε) + σ2 v,    g(v) = fc + (fs − fc) exp(−(v/vs)²)

The Stribeck curve as the friction surveys write it (Armstrong-Hélouvry, Dupont & Canudas de Wit,
Automatica 30(7), 1994), with sgn(v) replaced by tanh(v/ε) so that F is a smooth function the
fixed-step integrators can follow (a regularisation widely used in simulation; ε is the lab's
choice, default vs/100). Steady state: exactly the law itself, g(v) tanh(v/ε) + σ2 v, which is the
Stribeck curve sgn(v) g(v) + σ2 v to within g(v)(1 − tanh(|v|/ε)) (< 5e-9 fs for |v| > 10 ε). No
presliding, no memory, no stiction at rest: at v = 0 it is a steep viscous law of slope ≈ fs/ε,
which an explicit step of h needs h ≲ 2.8 M ε/fs to follow (RK4).
"""

import math
from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field, model_validator

from frictionlab.model.component import Friction
from frictionlab.model.friction.lugre import stiction_above_coulomb
from frictionlab.model.lugre import SIGMA2, stribeck
from frictionlab.model.registry import FRICTIONS

EPSILON = 7  # the smoothing velocity ε [m/s], after the common head


@FRICTIONS.register
class Stribeck(Friction):
    """Coulomb + viscous + Stribeck friction, tanh-smoothed at v = 0 (no state)."""

    summary = "static Coulomb + viscous + Stribeck curve, tanh-smoothed: no state"

    kind: Literal["stribeck"] = "stribeck"
    sigma2: float = Field(0.01, ge=0, description="viscous coefficient σ2 [N s/m]")
    fc: float = Field(1.0, gt=0, description="Coulomb level fc [N]")
    fs: float = Field(1.5, gt=0, description="stiction level fs [N]")
    vs: float = Field(0.1, gt=0, description="Stribeck velocity vs [m/s]")
    epsilon: float | None = Field(
        None, gt=0, description="smoothing velocity ε of tanh(v/ε) [m/s]; null: vs/100"
    )

    @model_validator(mode="after")
    def _stiction_above_coulomb(self):
        stiction_above_coulomb(self.fc, self.fs)
        return self

    @property
    def smoothing(self) -> float:
        return self.vs / 100.0 if self.epsilon is None else self.epsilon

    def vector(self, mass: float) -> np.ndarray:
        head = [mass, 0.0, 0.0, self.sigma2, self.fc, self.fs, self.vs]
        return np.array([*head, self.smoothing], dtype=np.float64)

    def initial_state(self, bristle: float) -> np.ndarray:
        return np.zeros(0)

    def steady(self, v) -> np.ndarray:
        v = np.asarray(v, dtype=float)
        g = self.fc + (self.fs - self.fc) * np.exp(-((v / self.vs) ** 2))
        return g * np.tanh(v / self.smoothing) + self.sigma2 * v

    def lugre_equivalent(self) -> dict[str, float | None]:
        return {"sigma0": None, "sigma1": None, "sigma2": self.sigma2}


@njit(cache=True, inline="always")
def rates(p, v, u, s):
    return ()


@njit(cache=True, inline="always")
def force(p, v, u, s, ds):
    return stribeck(p, v) * math.tanh(v / p[EPSILON]) + p[SIGMA2] * v


@njit(cache=True, inline="always")
def update(p, u, x):
    return x


@njit(cache=True, inline="always")
def deflection(p, s):
    return np.nan  # no bristle: the record's `bristle` is NaN
