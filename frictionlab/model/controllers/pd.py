"""PD tracking with mass feed-forward and no friction compensation: u = M y_d'' + Kd ê + Kp e.

e = y_d − y_m, ê = y_d' − v̂. The baseline that shows what compensation buys; with the
adaptive-lugre gains it leaves the friction to be fought by the PD terms alone.
"""

from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field, model_validator

from frictionlab.model.component import Controller, Signal
from frictionlab.model.controllers.nominal import (
    DAMPING,
    GAINS_HELP,
    NominalMass,
    check_gains,
    pd_gains,
)
from frictionlab.model.registry import CONTROLLERS


@CONTROLLERS.register
class PD(Controller):
    summary = "PD with mass feed-forward, no friction compensation (the baseline)"

    kind: Literal["pd"] = "pd"
    kp: float = Field(1.0, gt=0, description="position gain Kp [N/m]")
    kd: float = Field(1.0, gt=0, description="velocity gain Kd [N s/m]")
    bandwidth: float | None = Field(None, gt=0, description=GAINS_HELP["bandwidth"])
    damping: float = Field(DAMPING, gt=0, description=GAINS_HELP["damping"])
    nominal: NominalMass = NominalMass()

    @model_validator(mode="after")
    def _gains(self):
        check_gains(self)
        return self

    def gains(self, scenario) -> tuple[float, float]:
        """(Kp [N/m], Kd [N s/m]) in use: kp and kd, or those of the bandwidth."""
        return pd_gains(self, self._mass(scenario))

    def _mass(self, scenario) -> float:
        return scenario.plant.mass if self.nominal.mass is None else self.nominal.mass

    def parameters(self, scenario) -> np.ndarray:
        return np.array([self._mass(scenario), *self.gains(scenario)])

    def signals(self):
        return (
            Signal("friction_estimate", "N", "F̂, the compensated friction (none: 0)"),
            Signal("bristle_estimate", "m", "ẑ, the estimated bristle deflection (none: 0)"),
            Signal("weights", "1/m", "k̂, the adapted fuzzy weights (none)", width=0, axis="basis"),
        )


@njit(cache=True)
def update(p, s, t, yd, yd1, yd2, ym, vhat, ts, out):
    out[0] = 0.0
    out[1] = 0.0
    return p[0] * yd2 + p[2] * (yd1 - vhat) + p[1] * (yd - ym)


@njit
def update_lane(P, S, i, t, yd, yd1, yd2, ym, vhat, ts):
    """`update` for lane i of a batch (frictionlab.model.component, "Lane forms")."""
    return P[0, i] * yd2 + P[2, i] * (yd1 - vhat) + P[1, i] * (yd - ym), 0.0
