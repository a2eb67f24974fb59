"""A sinusoidal load: d = A sin(2π f t + φ) + offset [N] (a cogging or eccentric force; the
offset, a constant load such as gravity on an inclined axis). Sampled at t_k and held."""

import math
from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field

from frictionlab.model.component import Load
from frictionlab.model.registry import LOADS


@LOADS.register
class SineLoad(Load):
    summary = "d = amplitude sin(2 pi frequency t + phase) + offset"
    position = 20

    kind: Literal["sine"] = "sine"
    amplitude: float = Field(1.0, description="A [N]")
    frequency: float = Field(1.0, gt=0, description="f [Hz]")
    phase: float = Field(0.0, description="φ [rad]")
    offset: float = Field(0.0, description="a constant part [N]")

    def parameters(self, scenario) -> np.ndarray:
        return np.array([self.amplitude, 2.0 * math.pi * self.frequency, self.phase, self.offset])


@njit(cache=True)
def init(p, s, x0):
    pass


@njit(cache=True)
def apply(p, s, t, x):
    return x + (p[0] * math.sin(p[1] * t + p[2]) + p[3])


@njit
def init_lane(P, S, i, x0):
    pass


@njit
def apply_lane(P, S, i, t, x):
    """`apply` for lane i of a batch (frictionlab.model.component, "Lane forms")."""
    return x + (P[0, i] * math.sin(P[1, i] * t + P[2, i]) + P[3, i])
