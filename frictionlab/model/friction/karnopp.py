"""Karnopp's stick band: the Stribeck curve outside |v| < DV, and inside it a friction force that
cancels the applied force up to fs (no state; D. Karnopp, "Computer simulation of stick-slip
friction in mechanical dynamic systems", ASME J. Dyn. Syst. Meas. Control 107(1), 1985).

    |v| <  DV:  F = sat(u, fs) = max(−fs, min(fs, u))       (stick: v' = (u − F)/M = 0 while |u| ≤ fs)
    |v| >= DV:  F = sgn(v) g(v) + σ2 v                       (slip: the Stribeck curve)

u is what acts on the mass besides friction: the held force of the sample (u_a + d), so the
stick decision is the same at every stage of a sample. Inside the band the velocity is frozen,
not zero: the mass creeps at its entry speed (< DV) while stuck; `reset` (not in Karnopp's paper,
a common fix) sets v = 0 after a step that lands in the band with |u| ≤ fs. The band must be wider
than one step's change of velocity, DV > h |u − F|/M, or the velocity jumps over it and F chatters
between ±fs. The mode switch falls at the end of a step: the integrators are first order across a
switch. Steady state (|v| ≥ DV): sgn(v) g(v) + σ2 v. Undefined under a velocity drive, which
prescribes v and has no applied force to balance.
"""

from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field, model_validator

from frictionlab.model.component import Friction
from frictionlab.model.friction.curve import sgn, stribeck_curve
from frictionlab.model.friction.lugre import stiction_above_coulomb
from frictionlab.model.lugre import FS, SIGMA2, stribeck
from frictionlab.model.registry import FRICTIONS
from frictionlab.model.vectors import join, states

BAND, RESET = 7, 8  # DV [m/s]; 1.0 to reset v in the band, after the common head


@FRICTIONS.register
class Karnopp(Friction):
    """The Stribeck curve with Karnopp's zero-velocity band (no state)."""

    summary = "Karnopp's stick band around the Stribeck curve (1985): no state"
    needs_force = True

    kind: Literal["karnopp"] = "karnopp"
    sigma2: float = Field(0.01, ge=0, description="viscous coefficient σ2 [N s/m]")
    fc: float = Field(1.0, gt=0, description="Coulomb level fc [N]")
    fs: float = Field(1.5, gt=0, description="stiction level fs [N]")
    vs: float = Field(0.1, gt=0, description="Stribeck velocity vs [m/s]")
    band: float | None = Field(
        None, gt=0, description="half-width DV of the stick band |v| < DV [m/s]; null: vs/10"
    )
    reset: bool = Field(False, description="v := 0 after a step into the band with |u| <= fs")

    @model_validator(mode="after")
    def _stiction_above_coulomb(self):
        stiction_above_coulomb(self.fc, self.fs)
        return self

    @property
    def half_width(self) -> float:
        return self.vs / 10.0 if self.band is None else self.band

    def vector(self, mass: float) -> np.ndarray:
        head = [mass, 0.0, 0.0, self.sigma2, self.fc, self.fs, self.vs]
        return np.array([*head, self.half_width, float(self.reset)], dtype=np.float64)

    def initial_state(self, bristle: float) -> np.ndarray:
        return np.zeros(0)

    def steady(self, v) -> np.ndarray:
        return stribeck_curve(self.vector(1.0), v)

    def lugre_equivalent(self) -> dict[str, float | None]:
        return {"sigma0": None, "sigma1": None, "sigma2": self.sigma2}

    def check(self, scenario) -> str | None:
        if scenario.controller.plant_input != "force":
            return (
                "plant.friction.kind: karnopp's stick force balances the applied force, which "
                f"a {scenario.controller.kind_key} drive does not have; choose another model"
            )
        return None


@njit(cache=True, inline="always")
def rates(p, v, u, s):
    return ()


@njit(cache=True, inline="always")
def force(p, v, u, s, ds):
    if abs(v) < p[BAND]:
        return max(-p[FS], min(p[FS], u))
    return sgn(v) * stribeck(p, v) + p[SIGMA2] * v


@njit(cache=True, inline="always")
def update(p, u, x):
    if p[RESET] > 0.0 and abs(x[1]) < p[BAND] and abs(u) <= p[FS]:
        return join(x[0], 0.0, states(x))
    return x


@njit(cache=True, inline="always")
def deflection(p, s):
    return np.nan  # no bristle: the record's `bristle` is NaN
