"""Each integrator's order, from the slope of log error against log step (every registered one)."""

import importlib
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import frictionlab.model.integrators  # noqa: F401  (fills the registry)
from frictionlab.model.registry import INTEGRATORS

# The paper's plant with a force that keeps it sliding forward (|v| smooth), from its initial state.
P = np.array([10.0, 5.0, 2 * math.sqrt(5), 0.01, 1.0, 1.5, 0.1])
U, X0, T = 3.0, (0.0, 0.2, 1.0), 2.0


def reference_solution():
    def rhs(t, x):
        _y, v, z = x
        g = P[4] + (P[5] - P[4]) * math.exp(-((v / P[6]) ** 2))
        dz = v - P[1] * abs(v) * z / g
        return [v, (U - P[1] * z - P[2] * dz - P[3] * v) / P[0], dz]

    sol = solve_ivp(rhs, (0, T), X0, method="DOP853", rtol=1e-13, atol=1e-14)
    return sol.y[:, -1]


@pytest.mark.parametrize("key", sorted(INTEGRATORS))
def test_convergence_order(key):
    cls = INTEGRATORS.get(key)
    advance = importlib.import_module(cls.module_name()).advance
    exact = reference_solution()
    steps = [0.2, 0.1, 0.05, 0.025]
    errors = []
    for h in steps:
        x = X0
        for _ in range(round(T / h)):
            x = advance(P, x, U, h, 1)
        errors.append(np.max(np.abs(np.array(x) - exact)))
    slope = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert slope == pytest.approx(cls.order, abs=0.25), (key, errors)


@pytest.mark.parametrize("key", sorted(INTEGRATORS))
def test_substeps_are_equal_steps(key):
    advance = importlib.import_module(INTEGRATORS.get(key).module_name()).advance
    x = X0
    for _ in range(4):
        x = advance(P, x, U, 0.01, 1)
    assert advance(P, X0, U, 0.04, 4) == x


@pytest.mark.parametrize("key", sorted(INTEGRATORS))
def test_advance_from_the_loops_rates_is_advance(key):
    """The loop hands the step the rates it computed for F_k (advance_from): the same steps, bit
    for bit, for one and several substeps, and other rates give another step (they are used)."""
    from frictionlab.model.plant import derivatives

    module = importlib.import_module(INTEGRATORS.get(key).module_name())
    rates, _f = derivatives(P, U, X0)
    for n in (1, 3):
        assert module.advance_from(P, X0, U, 0.01, n, rates) == module.advance(P, X0, U, 0.01, n)
    wrong = tuple(2.0 * r for r in rates)
    assert module.advance_from(P, X0, U, 0.01, 1, wrong) != module.advance(P, X0, U, 0.01, 1)
