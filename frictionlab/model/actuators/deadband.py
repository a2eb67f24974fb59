"""A dead band of half-width w [N]: no force while |u| ≤ w, and u − w·sgn(u) beyond, continuous at
±w (the dead-zone model of Tao & Kokotović, "Adaptive control of plants with unknown dead-zones",
IEEE Trans. Automatic Control 39(1), 1994, with equal slopes 1 and breakpoints ±w): a drive that
needs w of command before it moves, then follows it.
"""

from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field

from frictionlab.model.component import ActuatorStage
from frictionlab.model.registry import ACTUATORS


@ACTUATORS.register
class Deadband(ActuatorStage):
    summary = "no force for |u| <= w, u - w sgn(u) beyond"
    position = 20
    shorthand = "width"

    kind: Literal["deadband"] = "deadband"
    width: float = Field(0.1, ge=0, description="w, the half-width of the dead band [N]")

    def parameters(self, scenario) -> np.ndarray:
        return np.array([self.width])


@njit(cache=True)
def init(p, s, x0):
    pass


@njit(cache=True)
def apply(p, s, t, x):
    w = p[0]
    if x > w:
        return x - w
    if x < -w:
        return x + w
    return 0.0


@njit
def init_lane(P, S, i, x0):
    pass


@njit
def apply_lane(P, S, i, t, x):
    """`apply` for lane i of a batch (frictionlab.model.component, "Lane forms")."""
    w = P[0, i]
    if x > w:
        return x - w
    if x < -w:
        return x + w
    return 0.0
