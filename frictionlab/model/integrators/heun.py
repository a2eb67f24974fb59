"""Heun's method (explicit trapezoid, RK2): average of the slopes at both ends of an Euler step. Order 2."""

from typing import Literal

from numba import njit

from frictionlab.model.component import Integrator
from frictionlab.model.friction.lugre import update as friction_update
from frictionlab.model.plant import derivatives
from frictionlab.model.registry import INTEGRATORS
from frictionlab.model.vectors import add, axpy


@INTEGRATORS.register
class Heun(Integrator):
    summary = "Heun (explicit trapezoid, RK2), order 2"

    kind: Literal["heun"] = "heun"
    order = 2


@njit(cache=True, inline="always")
def advance(p, x, u, h, n):
    r, _f = derivatives(p, u, x)
    return advance_from(p, x, u, h, n, r)


@njit(cache=True, inline="always")
def advance_from(p, x, u, h, n, r):
    """`advance` from the rates r = derivatives(p, u, x)[0] at x, which the loop has computed
    for the sample's friction force: the first step's k1, not evaluated twice (same bits)."""
    dt = h / n
    k1 = r
    for i in range(n):
        if i > 0:
            k1, _f = derivatives(p, u, x)
        k2, _f = derivatives(p, u, axpy(x, dt, k1))
        x = friction_update(p, u, axpy(x, 0.5 * dt, add(k1, k2)))
    return x
