"""A slew-rate limit r [N/s]: x_k ← x_{k−1} + min(max(x − x_{k−1}, −r·Ts), r·Ts), so that the force
changes by at most r·Ts per sample; x_{−1} = `initial` (0 N: the amplifier starts from rest).
The limit is per sample, as a drive's slew limit acts on its sampled command.

State: s[0] the force it gave last.
"""

from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field

from frictionlab.model.component import ActuatorStage
from frictionlab.model.registry import ACTUATORS


@ACTUATORS.register
class RateLimit(ActuatorStage):
    summary = "|u_k - u_k-1| <= r Ts"
    position = 40
    shorthand = "rate"

    kind: Literal["rate_limit"] = "rate_limit"
    rate: float = Field(
        1000.0, gt=0, description="r, the largest rate of change of the force [N/s]"
    )
    initial: float = Field(0.0, description="the force before the first sample [N]")

    def parameters(self, scenario) -> np.ndarray:
        return np.array([self.rate * scenario.simulation.sample_time, self.initial])


@njit(cache=True)
def init(p, s, x0):
    s[0] = p[1]


@njit(cache=True)
def apply(p, s, t, x):
    step = x - s[0]
    if step > p[0]:
        x = s[0] + p[0]
    elif step < -p[0]:
        x = s[0] - p[0]
    s[0] = x
    return x


@njit
def init_lane(P, S, i, x0):
    """`init` for lane i of a batch (frictionlab.model.component, "Lane forms")."""
    S[0, i] = P[1, i]


@njit
def apply_lane(P, S, i, t, x):
    """`apply` for lane i of a batch."""
    step = x - S[0, i]
    if step > P[0, i]:
        x = S[0, i] + P[0, i]
    elif step < -P[0, i]:
        x = S[0, i] - P[0, i]
    S[0, i] = x
    return x
