"""The 1995 validation experiments (configs/lugre-1995/, frictionlab.studies.lugre1995): each
phenomenon's verdict on LuGre by its stated criterion, a criterion that fails where the physics is
absent, the critical pull velocity, and the step the stiff stick-slip needs (convergence in h)."""

import math

import numpy as np
import pytest

from frictionlab.loop.simulate import simulate
from frictionlab.store.scenarios import load_scenario
from frictionlab.studies import lugre1995 as L
from tests.conftest import CONFIGS


def run(key, *extra):
    return simulate(load_scenario(CONFIGS / f"{L.PRESETS[key]}.yaml", list(extra)))


def test_presliding_is_a_spring_of_stiffness_sigma0():
    verdict = L.presliding_verdict(run("presliding"))
    assert verdict.holds, verdict.measured
    n = verdict.numbers
    assert n["stiffness"] == pytest.approx(1e5, rel=L.STIFFNESS_TOL)
    assert n["reach"] < 10 * 1.5 / 1e5
    # the spring is hysteretic: the secant at 0.95 fs is far softer than σ0, and a part of the
    # displacement stays after the force is taken away
    assert n["secant"] < 0.5e5 and 0.1 < n["residue"] < 1.0


def test_frictional_lag_widens_with_frequency_and_a_static_curve_has_none():
    loops = [L.lag_loop(run("frictional_lag", *L.lag_overrides(w)), w) for w in L.OMEGAS]
    verdict = L.lag_verdict(loops)
    assert verdict.holds, verdict.measured
    static = L.model_override(
        "stribeck",
        load_scenario(CONFIGS / f"{L.PRESETS['frictional_lag']}.yaml").plant.friction.model_dump(),
    )
    flat = [L.lag_loop(run("frictional_lag", static, *L.lag_overrides(w)), w) for w in (1.0, 25.0)]
    assert not L.lag_verdict(flat).holds
    assert max(abs(lp.area) for lp in flat) < 1e-6 * min(lp.area for lp in loops)


class _Record:
    def __init__(self, t, v, f):
        self.signals = {"time": t, "velocity": v, "friction": f}


def test_lag_loop_measures_an_ellipse_exactly():
    """v = v0 + A sin θ, F = F0 + b cos θ: a clockwise ellipse in (v, F) for b > 0, its area
    ∮F dv = π A b, F above on the way up by 2b at the mean velocity; a memoryless F(v) has no
    area and no width; a loop run the other way (b < 0) fails the verdict."""
    omega, a = 25.0, 1e-3
    t = np.linspace(0.0, 2 * (2 * math.pi / omega), 40001)
    theta = omega * t
    v = 1.5e-3 + a * np.sin(theta)
    for b in (0.01, 0.02):
        loop = L.lag_loop(_Record(t, v, 1.2 + b * np.cos(theta)), omega)
        assert loop.area == pytest.approx(math.pi * a * b, rel=1e-6)
        assert loop.width == pytest.approx(2 * b, rel=1e-6)
    memoryless = L.lag_loop(_Record(t, v, 1.0 + 0.5 * np.exp(-((v / 1e-3) ** 2))), omega)
    assert abs(memoryless.area) < 1e-12 * memoryless.box and abs(memoryless.width) < 1e-9
    wide = [L.lag_loop(_Record(t, v, 1.2 + b * np.cos(theta)), omega) for b in (0.01, 0.02)]
    backwards = [L.lag_loop(_Record(t, v, 1.2 - b * np.cos(theta)), omega) for b in (0.01, 0.02)]
    assert L.lag_verdict(wide).holds and not L.lag_verdict(backwards).holds
    assert not L.lag_verdict([memoryless, memoryless]).holds


def test_breakaway_force_falls_with_the_force_rate():
    forces = [L.breakaway_force(run("breakaway", *L.ramp_overrides(r))) for r in L.RATES]
    verdict = L.breakaway_verdict(L.RATES, forces)
    assert verdict.holds, verdict.measured
    assert forces[0] < 1.5 and forces[-1] > 1.0  # between fs and fc
    assert not L.breakaway_verdict([1.0, 2.0], [1.2, 1.3]).holds


def test_stick_slip_and_its_critical_pull_velocity():
    """Stick-slip at 0.1 m/s with a period of about 6.4 s; a critical pull velocity between 0.1
    and 0.3 m/s with sticking below it and steady sliding above."""
    m = L.stick_slip(run("stick_slip"))
    assert m.sticks >= 3 and 6.0 < m.period < 7.0 and 1.4 < m.break_force < 1.5

    def at(v):
        return run("stick_slip", *L.pull_overrides(v, 40.0))

    low, high = L.critical_velocity(at, 0.1, 0.3, rel=0.05)
    assert 0.1 < low < high < 0.3 and high / low <= 1.05
    assert L.sticks(at(0.5 * low)) and not L.sticks(at(1.5 * high))


def test_stick_slip_needs_a_small_step():
    """The stiff stick-slip (the bristle relaxes at ~4e4 1/s at the peak speed): RK4 is converged
    from 40 µs (halving the step changes the position and the peak speed by < 1e-6), while
    Euler at 0.1 ms, beyond 2/λ, does not follow it at all."""
    short = ("simulation.duration=12",)  # the first slip, from about 7.3 s
    peaks, positions = [], []
    for h in (4e-5, 2e-5, 1e-5):
        r = run("stick_slip", *short, *L.step_overrides("rk4", h, 1e-4))
        peaks.append(float(np.max(r.signals["velocity"])))
        positions.append(r.metrics["final_position"])
    assert max(L.changes(positions)) < 1e-6, positions
    assert max(L.changes(peaks)) < 1e-6, peaks
    euler = run("stick_slip", *short, *L.step_overrides("euler", 1e-4, 1e-4))
    if not euler.diverged:
        assert abs(np.max(euler.signals["velocity"]) / peaks[-1] - 1) > 0.1


def test_model_override_takes_the_keys_each_model_has():
    friction = {
        "kind": "lugre",
        "sigma0": 1e5,
        "sigma1": 316.0,
        "sigma2": 0.4,
        "fc": 1.0,
        "fs": 1.5,
        "vs": 1e-3,
    }
    dahl = L.model_override("dahl", friction)
    assert dahl.startswith("plant.friction=") and '"sigma1"' not in dahl and '"vs"' not in dahl
    assert '"alpha": 0.5' in L.model_override("dahl", friction, alpha=0.5)
    assert math.isnan(
        L.breakaway_force(run("breakaway", "simulation.duration=0.05"))
    )  # not yet sliding
