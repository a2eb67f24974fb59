"""The plant: a mass M on a friction contact, driven by a force u (paper eq. 12).

    M y'' + F = u,    F and the friction model's states s from `plant.friction` (§1, §10)

State x = (y [m], v [m/s], s…), a tuple of the length the friction model has
(frictionlab.model.vectors); parameter vector p = [M, σ0, σ1, σ2, fc, fs, vs, extras…]
(frictionlab.model.component.Friction). The right-hand sides below call the friction model's
functions as module globals: here they are LuGre's, the paper's plant, and the loop's generated
module compiles the same source against the scenario's model (frictionlab.loop.kernel), so the
source may name only the friction's functions and frictionlab.model.vectors'. Source: Mitsunaga &
Matsuo 2008, Sec. 3; docs/model.md §1.
"""

import numpy as np
from numba import njit

from frictionlab.model.friction.lugre import force as friction_force
from frictionlab.model.friction.lugre import rates as friction_rates
from frictionlab.model.vectors import join, states

MASS = 0


@njit(cache=True, inline="always")
def derivatives(p, u, x):
    """(x', F): x' = (v, (u − F)/M, s') for the force u [N] held, F [N] the friction force."""
    v = x[1]
    s = states(x)
    ds = friction_rates(p, v, u, s)
    f = friction_force(p, v, u, s, ds)
    return join(v, (u - f) / p[0], ds), f  # p[0] = M (the source runs where MASS is not defined)


@njit(cache=True, inline="always")
def kinematic(p, u, x):
    """(x', F) under a velocity drive (docs/model.md §11): the contact slides at v = x[1], held
    over the sample (v' = 0; the mass plays no part), the states follow it; F [N] is the force
    the drive applies."""
    v = x[1]
    s = states(x)
    ds = friction_rates(p, v, u, s)
    f = friction_force(p, v, u, s, ds)
    return join(v, 0.0, ds), f


def parameter_vector(plant) -> np.ndarray:
    """The plant section of a scenario as the kernel's float64 vector."""
    return plant.friction.vector(plant.mass)


def initial_state(plant) -> np.ndarray:
    """x(0) = [y(0), v(0), s(0)…] from `plant.initial` (s from the initial deflection)."""
    init = plant.initial
    s = plant.friction.initial_state(init.bristle)
    return np.concatenate([[init.position, init.velocity], s]).astype(np.float64)
