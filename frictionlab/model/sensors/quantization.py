"""A reading in whole steps of a resolution q [m], by one of two laws:

- `round`: x ← q·⌊x/q + 1/2⌋, the nearest level (an absolute encoder, an ADC): the error x_read − x
  lies in [−q/2, q/2); on a signal that crosses many levels it is uniform there, mean 0, rms q/√12.
- `floor`: x ← q·⌊x/q⌋, the count of an incremental encoder (whole lines passed since its zero,
  counted toward −∞): the error lies in (−q, 0], mean −q/2, rms q/√3; it never reads above the
  truth. (An encoder whose count is zeroed elsewhere adds a `bias` stage before this one.)

Where x/q rounds up to a whole number in float64 although x is a little below it, q·⌊x/q⌋ would
read a level above x: the floor law steps one level down then, so that it never reads above x.
A quantiser adds q²/12 to the measurement's variance as the Kalman filter's default r counts it
(Widrow & Kollár, *Quantization Noise*, Cambridge 2008, ch. 4: the additive-noise model holds when
the signal spans many steps per sample).
"""

import math
from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field

from frictionlab.model.component import SensorStage
from frictionlab.model.registry import SENSORS

ROUND, FLOOR = 0.0, 1.0


@SENSORS.register
class Quantization(SensorStage):
    summary = "whole steps of a resolution q: round (nearest) or floor (an incremental encoder)"
    position = 20
    shorthand = "resolution"

    kind: Literal["quantization"] = "quantization"
    resolution: float = Field(1.0e-5, gt=0, description="q, the step of the reading [m]")
    mode: Literal["round", "floor"] = Field(
        "round", description="round: the nearest level; floor: an incremental encoder's count"
    )

    def parameters(self, scenario) -> np.ndarray:
        return np.array([self.resolution, FLOOR if self.mode == "floor" else ROUND])

    def variance(self) -> float:
        return self.resolution**2 / 12.0


@njit(cache=True)
def init(p, s, x0):
    pass


@njit(cache=True)
def apply(p, s, t, x):
    q = p[0]
    if p[1] == FLOOR:
        n = math.floor(x / q)
        if n * q > x:  # x/q rounded up onto a whole number: the line is not passed yet
            n -= 1.0
        return n * q
    return math.floor(x / q + 0.5) * q


@njit
def init_lane(P, S, i, x0):
    pass


@njit
def apply_lane(P, S, i, t, x):
    """`apply` for lane i of a batch (frictionlab.model.component, "Lane forms")."""
    q = P[0, i]
    if P[1, i] == FLOOR:
        n = math.floor(x / q)
        if n * q > x:
            n -= 1.0
        return n * q
    return math.floor(x / q + 0.5) * q
