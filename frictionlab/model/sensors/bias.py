"""A constant offset of the reading: x ← x + b [m] (a zero mark off the true origin)."""

from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field

from frictionlab.model.component import SensorStage
from frictionlab.model.registry import SENSORS


@SENSORS.register
class Bias(SensorStage):
    summary = "a constant offset b added to the reading [m]"
    position = 10
    shorthand = "value"

    kind: Literal["bias"] = "bias"
    value: float = Field(0.0, description="b, the offset added to the position read [m]")

    def parameters(self, scenario) -> np.ndarray:
        return np.array([self.value])


@njit(cache=True)
def init(p, s, x0):
    pass


@njit(cache=True)
def apply(p, s, t, x):
    return x + p[0]


@njit
def init_lane(P, S, i, x0):
    pass


@njit
def apply_lane(P, S, i, t, x):
    """`apply` for lane i of a batch (frictionlab.model.component, "Lane forms")."""
    return x + P[0, i]
