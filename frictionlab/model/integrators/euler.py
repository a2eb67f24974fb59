"""Explicit (forward) Euler: x ← x + h f(x, u). Order 1."""

from typing import Literal

from numba import njit

from frictionlab.model.component import Integrator
from frictionlab.model.friction.lugre import update as friction_update
from frictionlab.model.plant import derivatives
from frictionlab.model.registry import INTEGRATORS
from frictionlab.model.vectors import axpy


@INTEGRATORS.register
class Euler(Integrator):
    summary = "explicit Euler, order 1"

    kind: Literal["euler"] = "euler"
    order = 1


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
        x = friction_update(p, u, axpy(x, dt, k1))
    return x
