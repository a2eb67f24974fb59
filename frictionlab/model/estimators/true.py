"""The oracle: v̂_k = v(t_k), the plant's own velocity. With it the compensator is the full-state
law of Canudas de Wit et al. (paper Sec. 4.1); a yardstick, not something a sensor can give."""

from typing import Literal

from numba import njit

from frictionlab.model.component import Estimator
from frictionlab.model.registry import ESTIMATORS


@ESTIMATORS.register
class TrueVelocity(Estimator):
    summary = "the plant's true velocity (oracle; the full-state law)"

    kind: Literal["true"] = "true"


@njit(cache=True)
def init(p, s, ym0):
    pass


@njit(cache=True)
def update(p, s, ym, v, ts, out):
    return v


@njit
def init_lane(P, S, i, ym0):
    pass


@njit
def update_lane(P, S, i, ym, v, ts):
    return v
