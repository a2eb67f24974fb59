"""An amplifier's limit: x ← min(max(x, −u_max), u_max) [N]. A NaN passes as NaN, so that a force
that is not finite still stops the run (docs/simulation.md step 7)."""

from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field

from frictionlab.model.component import ActuatorStage
from frictionlab.model.registry import ACTUATORS


@ACTUATORS.register
class Saturation(ActuatorStage):
    summary = "|u| <= u_max"
    position = 30
    shorthand = "limit"

    kind: Literal["saturation"] = "saturation"
    limit: float = Field(10.0, gt=0, description="u_max, the largest force it gives [N]")

    def parameters(self, scenario) -> np.ndarray:
        return np.array([self.limit])


@njit(cache=True)
def init(p, s, x0):
    pass


@njit(cache=True)
def apply(p, s, t, x):
    if x > p[0]:
        return p[0]
    if x < -p[0]:
        return -p[0]
    return x


@njit
def init_lane(P, S, i, x0):
    pass


@njit
def apply_lane(P, S, i, t, x):
    """`apply` for lane i of a batch (frictionlab.model.component, "Lane forms")."""
    limit = P[0, i]
    if x > limit:
        return limit
    if x < -limit:
        return -limit
    return x
