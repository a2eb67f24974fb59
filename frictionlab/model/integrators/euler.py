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
    dt = h / n
    for _ in range(n):
        k1, _f = derivatives(p, u, x)
        x = friction_update(p, u, axpy(x, dt, k1))
    return x
