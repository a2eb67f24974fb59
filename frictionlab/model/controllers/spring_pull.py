"""A mass pulled through a spring whose far end moves at constant velocity (docs/model.md §11):

    u = k_s (x_0 + v_p t − y_m)

k_s [N/m] the spring's stiffness, v_p [m/s] the pull velocity, x_0 [m] the far end at t = 0 (the
spring's free length taken out). The spring force is sampled at t_k from the measured position
and held over the sample (so with no sensor chain and no noise it acts on y itself): a
zero-order hold, which lags the spring by half a sample on average, so the sample time must be
small against the motion's time scales. The stick-slip experiment of Canudas de Wit et al. (1995) is this drive with k_s = 2 N/m,
v_p = 0.1 m/s on a 1 kg mass (configs/lugre-1995/stick-slip.yaml).
"""

from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field

from frictionlab.model.component import Controller
from frictionlab.model.controllers.force_drive import drive_signals
from frictionlab.model.registry import CONTROLLERS

K, V, X0 = 0, 1, 2


@CONTROLLERS.register
class SpringPull(Controller):
    summary = "open loop: a spring pulled at constant velocity, u = k_s (x0 + v_p t - y_m)"

    kind: Literal["spring-pull"] = "spring-pull"
    stiffness: float = Field(2.0, gt=0, description="k_s, the spring's stiffness [N/m]")
    velocity: float = Field(0.1, description="v_p, the pull velocity [m/s]")
    start: float = Field(0.0, description="x_0, the far end's position at t = 0 [m]")

    def parameters(self, scenario) -> np.ndarray:
        return np.array([self.stiffness, self.velocity, self.start], dtype=np.float64)

    def signals(self):
        return drive_signals("a spring pull")


@njit(cache=True)
def update(p, s, t, yd, yd1, yd2, ym, vhat, ts, out):
    out[0] = 0.0
    out[1] = 0.0
    return p[K] * (p[X0] + p[V] * t - ym)
