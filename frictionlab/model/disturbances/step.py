"""A step of load: d = F for t ≥ t_0, 0 before [N]. Sampled at t_k and held: it acts from the first
sample at or after t_0."""

from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field

from frictionlab.model.component import Load
from frictionlab.model.registry import LOADS


@LOADS.register
class StepLoad(Load):
    summary = "a step of force F at t0"
    position = 10

    kind: Literal["step"] = "step"
    force: float = Field(1.0, description="F, the load after t0 [N] (pushing toward +y)")
    at: float = Field(0.0, ge=0, description="t0, when it starts [s]")

    def parameters(self, scenario) -> np.ndarray:
        return np.array([self.force, self.at])


@njit(cache=True)
def init(p, s, x0):
    pass


@njit(cache=True)
def apply(p, s, t, x):
    return x + p[0] if t >= p[1] else x


@njit
def init_lane(P, S, i, x0):
    pass


@njit
def apply_lane(P, S, i, t, x):
    """`apply` for lane i of a batch (frictionlab.model.component, "Lane forms")."""
    return x + P[0, i] if t >= P[1, i] else x
