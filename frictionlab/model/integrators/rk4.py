"""The classic fourth-order Runge–Kutta method (Kutta 1901). Order 4."""

from typing import Literal

from numba import njit

from frictionlab.model.component import Integrator
from frictionlab.model.friction.lugre import update as friction_update
from frictionlab.model.plant import derivatives
from frictionlab.model.registry import INTEGRATORS
from frictionlab.model.vectors import add, axpy, scale


@INTEGRATORS.register
class RK4(Integrator):
    summary = "classic Runge-Kutta, order 4"

    kind: Literal["rk4"] = "rk4"
    order = 4


@njit(cache=True, inline="always")
def advance(p, x, u, h, n):
    r, _f = derivatives(p, u, x)
    return advance_from(p, x, u, h, n, r)


@njit(cache=True, inline="always")
def advance_from(p, x, u, h, n, r):
    """`advance` from the rates r = derivatives(p, u, x)[0] at x, which the loop has computed
    for the sample's friction force: the first step's k1, not evaluated twice (same bits)."""
    dt = h / n
    half = 0.5 * dt
    k1 = r
    for i in range(n):
        if i > 0:
            k1, _f = derivatives(p, u, x)
        k2, _f = derivatives(p, u, axpy(x, half, k1))
        k3, _f = derivatives(p, u, axpy(x, half, k2))
        k4, _f = derivatives(p, u, axpy(x, dt, k3))
        # x + dt/6 (k1 + 2 k2 + 2 k3 + k4), summed in that order
        x = friction_update(
            p, u, axpy(x, dt / 6.0, add(add(add(k1, scale(2.0, k2)), scale(2.0, k3)), k4))
        )
    return x
