"""LuGre friction and the plant against their analytic steady states and limits."""

import math

import numpy as np
import pytest

from frictionlab.model import lugre
from frictionlab.model.integrators.rk4 import advance
from frictionlab.model.plant import derivatives

# M, σ0, σ1, σ2, fc, fs, vs: the paper's example
PAPER = np.array([10.0, 5.0, 2 * math.sqrt(5), 0.01, 1.0, 1.5, 0.1])


@pytest.mark.parametrize("v", [-1.0, -0.15, -0.02, 0.02, 0.1, 0.3, 2.0])
def test_constant_velocity_settles_on_the_stribeck_curve(v):
    """At constant v, z' = v − σ0|v|z/g(v) is linear in z: z → sgn(v) g(v)/σ0 exponentially."""
    p = PAPER
    g = p[4] + (p[5] - p[4]) * math.exp(-((v / p[6]) ** 2))
    z_ss = math.copysign(g / p[1], v)
    rate = p[1] * abs(v) / g  # 1/time constant of the bristle
    t_end, n = 25.0 / rate, 40000
    z, h = 0.0, t_end / n
    for _ in range(n):  # RK4 on the bristle equation alone
        k1 = lugre.bristle_rate(p, v, z)
        k2 = lugre.bristle_rate(p, v, z + 0.5 * h * k1)
        k3 = lugre.bristle_rate(p, v, z + 0.5 * h * k2)
        k4 = lugre.bristle_rate(p, v, z + h * k3)
        z += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    exact = z_ss + (0.0 - z_ss) * math.exp(-rate * t_end)
    assert z == pytest.approx(exact, rel=1e-9)
    expected = math.copysign(g, v) + p[3] * v
    assert lugre.force(p, v, z) == pytest.approx(expected, rel=1e-5)
    assert lugre.steady_force(p, v) == pytest.approx(expected, rel=1e-12)


def test_stribeck_curve_values():
    p = PAPER
    assert lugre.stribeck(p, 0.0) == pytest.approx(1.5)  # fs at rest
    assert lugre.stribeck(p, 0.1) == pytest.approx(1.0 + 0.5 / math.e)
    assert lugre.stribeck(p, 5.0) == pytest.approx(1.0)  # fc far from rest


def test_driven_mass_reaches_the_force_balance():
    """Under a constant force the mass slides at the v* where u = g(v*) + σ2 v*."""
    p = PAPER.copy()
    p[3] = (
        1.0  # σ2 = 1 N s/m so that v* is moderate: 2 = g(v*) + v* → v* = 1 (g(1) = fc + 0.5e−100)
    )
    x = (0.0, 0.0, 0.0)
    for _ in range(4000):  # 400 s: forty of the M/σ2 = 10 s velocity time constants
        x = advance(p, x, 2.0, 0.1, 10)
    _y, v, z = x
    assert v == pytest.approx(1.0, rel=1e-9)
    assert z == pytest.approx(lugre.stribeck(p, 1.0) / p[1], rel=1e-9)
    assert lugre.force(p, v, z) == pytest.approx(2.0, rel=1e-9)
    (_dy, dv, dz), f = derivatives(p, 2.0, x)
    assert f == lugre.force(p, v, z)
    assert dv == pytest.approx(0.0, abs=1e-9) and dz == pytest.approx(0.0, abs=1e-9)


def test_presliding_is_a_spring():
    """A force below fc does not slide the mass: the bristles deflect with the displacement,
    F ≈ σ0 z, and the mass comes to rest at z = u/σ0."""
    p = PAPER
    u = 0.05  # N, far below fc = 1 N
    y, v, z = 0.0, 0.0, 0.0
    rising = True
    for _ in range(4000):
        y, v, z = advance(p, (y, v, z), u, 0.01, 1)
        rising = rising and v > 0
        if rising:
            # dz/dy = 1 − σ0 z / g(v) with g ≥ fc: the deflection is the displacement, to σ0 z/fc
            assert y * (1 - p[1] * z / p[4]) <= z <= y
    assert z == pytest.approx(u / p[1], rel=1e-3)  # at rest F = σ0 z balances u
    assert abs(v) < 1e-5
    assert lugre.force(p, v, z) == pytest.approx(p[1] * z, rel=1e-3)
    # a presliding displacement of the bristle's size, not sliding (hysteresis adds a few per cent)
    assert y == pytest.approx(z, rel=0.1)
