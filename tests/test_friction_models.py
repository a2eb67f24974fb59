"""The friction models of the plant (docs/model.md §10) against their analytic forms: steady states,
limits, presliding stiffness, the elastic range and memory that set them apart.

The models' compiled functions are called from Python here, through a small RK4 on their states
(`ride`: the contact moved kinematically, `push`: a mass under a force), so that each model's
mathematics is tested without compiling a loop per model; tests/test_drives.py runs them in the
compiled loop."""

import importlib
import math

import numpy as np
import pytest

import frictionlab.model.friction  # noqa: F401  (fills the registry)
from frictionlab.model import lugre
from frictionlab.model.registry import FRICTIONS

# the 1995 set (Canudas de Wit et al.) and the paper's plant (docs/model.md §5), σ0, σ1, σ2, fc, fs, vs
SET_1995 = dict(sigma0=1e5, sigma1=math.sqrt(1e5), sigma2=0.4, fc=1.0, fs=1.5, vs=1e-3)
PAPER = dict(sigma0=5.0, sigma1=2 * math.sqrt(5.0), sigma2=0.01, fc=1.0, fs=1.5, vs=0.1)
KEYS = {  # the keys each model takes of a LuGre set
    "lugre": ("sigma0", "sigma1", "sigma2", "fc", "fs", "vs"),
    "elasto-plastic": ("sigma0", "sigma1", "sigma2", "fc", "fs", "vs"),
    "gms": ("sigma0", "sigma1", "sigma2", "fc", "fs", "vs"),
    "dahl": ("sigma0", "sigma2", "fc"),
    "stribeck": ("sigma2", "fc", "fs", "vs"),
    "karnopp": ("sigma2", "fc", "fs", "vs"),
}


def model(kind, values=SET_1995, **extra):
    """The friction section `kind` with the keys it takes from `values`, and its functions."""
    section = FRICTIONS.get(kind)(**{k: values[k] for k in KEYS[kind]}, **extra)
    return section, importlib.import_module(section.module_name())


def step(fns, p, x, u, h, kinematic):
    """One RK4 step of the plant state x = (y, v, s…) (docs/simulation.md step 6), then update."""

    def rhs(x):
        v, s = x[1], x[2:]
        ds = fns.rates(p, v, u, s)
        f = fns.force(p, v, u, s, ds)
        return np.array([v, 0.0 if kinematic else (u - f) / p[0], *ds])

    x = np.asarray(x, dtype=float)
    k1 = rhs(tuple(x))
    k2 = rhs(tuple(x + h / 2 * k1))
    k3 = rhs(tuple(x + h / 2 * k2))
    k4 = rhs(tuple(x + h * k3))
    return tuple(fns.update(p, u, tuple(x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4))))


def friction(fns, p, x, u=0.0):
    s = tuple(x[2:])
    return fns.force(p, x[1], u, s, fns.rates(p, x[1], u, s))


def ride(section, fns, path, h, x0=None):
    """The contact moved along the velocity path v(t) (a list of velocities, one per step of h):
    the friction force after each step, and the final state."""
    p = section.vector(1.0)
    x = x0 if x0 is not None else (0.0, path[0], *section.initial_state(0.0))
    forces = []
    for v in path:
        x = step(fns, p, (x[0], v, *x[2:]), 0.0, h, kinematic=True)
        forces.append(friction(fns, p, x))
    return np.array(forces), x


@pytest.mark.parametrize("kind", sorted(set(FRICTIONS) - {"karnopp"}))
@pytest.mark.parametrize("ratio", [-30.0, -1.0, -0.2, 0.3, 1.0, 3.0, 50.0])
def test_constant_velocity_settles_on_the_steady_force(kind, ratio):
    """At a constant v the force tends to the model's analytic steady force: sgn(v) g(v) + σ2 v for
    the Stribeck models, sgn(v) fc + σ2 v for Dahl, the smoothed law itself for the static one."""
    section, fns = model(kind)
    v = ratio * SET_1995["vs"]
    g = lugre.stribeck(section.vector(1.0), v) if kind != "dahl" else SET_1995["fc"]
    # the slowest relaxation: the bristle's g/(σ0 |v|), a GMS element's break and then g/C
    tau = g / (SET_1995["sigma0"] * abs(v))
    if kind == "gms":
        tau = 4 * SET_1995["fs"] / SET_1995["sigma0"] / abs(v) + g / (
            SET_1995["sigma0"] * SET_1995["vs"]
        )
    h = tau / 50
    forces, _ = ride(section, fns, [v] * 1500, h)
    expected = float(section.steady(v))
    assert forces[-1] == pytest.approx(expected, rel=1e-7)
    if kind in ("lugre", "elasto-plastic", "gms", "stribeck"):  # the Stribeck curve itself
        curve = math.copysign(g, v) + SET_1995["sigma2"] * v
        assert expected == pytest.approx(curve, rel=1e-6 if kind == "stribeck" else 1e-15)


def test_karnopp_slides_on_the_curve_and_sticks_below_fs():
    """Karnopp's model: a mass pushed by u = 2 N (σ2 = 1 N s/m) slides at the v* of u = g(v*) + v*;
    at rest under 1.4 N < fs it does not move at all, and F = u; under 1.6 N > fs it slips."""
    section, fns = model("karnopp", {**PAPER, "sigma2": 1.0})
    p = section.vector(10.0)
    x = (0.0, 0.0)
    for _ in range(4000):
        x = step(fns, p, x, 2.0, 0.1, kinematic=False)
    assert x[1] == pytest.approx(1.0, rel=1e-9)  # g(1) = fc + 0.5 e^-100: 2 = 1 + 1
    assert friction(fns, p, x, 2.0) == pytest.approx(float(section.steady(x[1])), rel=1e-12)
    for u, moves in ((1.4, False), (1.6, True)):
        x = (0.0, 0.0)
        for _ in range(100):
            x = step(fns, p, x, u, 1e-3, kinematic=False)
        assert (x[0] != 0.0) == moves
        if not moves:
            assert friction(fns, p, x, u) == u


def test_dahl_is_lugre_without_stribeck_and_damping():
    """With α = 1, Dahl's F_d' = σ0 v (1 − sgn(v) F_d/fc) is LuGre's σ0 z' for fs = fc,
    σ1 = σ2 = 0, F_d = σ0 z (Canudas de Wit et al. 1995, Sec. II): the same rate at every (v, z)."""
    values = {**SET_1995, "fs": SET_1995["fc"], "sigma1": 1e-300, "sigma2": 0.0}
    dahl, dfns = model("dahl", values)
    lu, lfns = model("lugre", values)
    rng = np.random.default_rng(3)
    for v, z in zip(rng.normal(0, 1e-2, 200), rng.normal(0, 2e-5, 200), strict=True):
        (rate_d,) = dfns.rates(dahl.vector(1.0), v, 0.0, (values["sigma0"] * z,))
        (rate_l,) = lfns.rates(lu.vector(1.0), v, 0.0, (z,))
        assert rate_d == pytest.approx(values["sigma0"] * rate_l, rel=1e-12, abs=1e-300)


def test_dahl_virgin_curve_and_shape():
    """Dahl's virgin curve at α = 1 is fc (1 − exp(−σ0 x/fc)); with α = 0.5 the force rises
    faster at first (dF/dx = σ0 √(1 − F/fc) ≥ σ0 (1 − F/fc)) and still never passes fc."""
    v, h, n = 1e-4, 1e-3, 400  # 40 µm at 0.1 mm/s: four of fc/σ0 = 10 µm
    x = v * h * np.arange(1, n + 1)
    section, fns = model("dahl")
    forces, _ = ride(section, fns, [v] * n, h)
    virgin = SET_1995["fc"] * (1 - np.exp(-SET_1995["sigma0"] * x / SET_1995["fc"]))
    np.testing.assert_allclose(forces - SET_1995["sigma2"] * v, virgin, rtol=1e-9, atol=1e-12)
    section, fns = model("dahl", alpha=0.5)
    forces_half, _ = ride(section, fns, [v] * n, h)
    assert np.all(forces_half >= forces - 1e-12)
    assert forces_half.max() - SET_1995["sigma2"] * v <= SET_1995["fc"] * (1 + 1e-12)


def test_presliding_is_a_spring_of_the_model_stiffness():
    """A displacement x = X sin(ωt) far below the break-away deflection gives F = k x + c x' with
    k the model's presliding stiffness (σ0; Σ k_i for GMS) and c its damping (σ1 + σ2; σ2 for
    Dahl), fitted over the last period."""
    amplitude, omega = 1e-11, 100.0
    for kind in ("lugre", "elasto-plastic", "gms", "dahl"):
        section, fns = model(kind)
        h = 2 * math.pi / omega / 2000
        t = h * np.arange(1, 6001)
        velocity = amplitude * omega * np.cos(omega * (t - h / 2))  # the mid-step velocity
        forces, _ = ride(section, fns, list(velocity), h)
        tail = slice(4000, 6000)
        x = amplitude * np.sin(omega * t[tail])
        xdot = amplitude * omega * np.cos(omega * t[tail])
        (k, c), *_ = np.linalg.lstsq(np.column_stack([x, xdot]), forces[tail], rcond=None)
        stiffness = section.lugre_equivalent()["sigma0"]
        damping = SET_1995["sigma2"] + (0.0 if kind == "dahl" else SET_1995["sigma1"])
        assert k == pytest.approx(stiffness, rel=2e-3), kind
        assert c == pytest.approx(damping, rel=2e-2), kind


def test_elasto_plastic_is_elastic_below_breakaway_and_lugre_is_not():
    """Below z_ba the elasto-plastic z' is v exactly: loading to z < z_ba and back returns z to 0,
    no plastic residue; LuGre's loses a part of the same path to sliding."""
    zba = 0.5 * SET_1995["fc"] / SET_1995["sigma0"]  # the default: 5 µm
    v, h, n = 1e-4, 1e-4, 400  # 4 µm out, 4 µm back
    path = [v] * n + [-v] * n
    for kind, elastic in (("elasto-plastic", True), ("lugre", False)):
        section, fns = model(kind)
        assert kind == "lugre" or section.z_ba == pytest.approx(zba)
        _, x = ride(section, fns, path, h)
        z = x[2]
        if elastic:
            assert abs(z) < 1e-15  # reversible: the spring returns to rest
        else:
            assert z < -1e-8  # plastic: after the same path back, z is negative


def test_no_drift_under_a_vibrating_force_for_the_elastoplastic_model():
    """A mass at rest under u = 0.2 + 0.2 sin(10π t) N (its peak 0.4 N below σ0 z_ba = 0.5 N):
    LuGre creeps forward, micrometres per second (Dupont et al. 2002 motivate their model so),
    the elasto-plastic mass stays put."""
    h, period = 2e-4, 0.2
    per = round(period / h)
    drift = {}
    for kind in ("lugre", "elasto-plastic"):
        section, fns = model(kind)
        p = section.vector(1.0)
        x = (0.0, 0.0, 0.0)
        ends = []
        for k in range(10 * per):
            u = 0.2 + 0.2 * math.sin(10 * math.pi * (k + 0.5) * h)
            x = step(fns, p, x, u, h, kinematic=False)
            if (k + 1) % per == 0:
                ends.append(x[0])
        drift[kind] = (ends[-1] - ends[4]) / (5 * period)  # the mean velocity once periodic [m/s]
    assert drift["lugre"] > 1e-6
    assert abs(drift["elasto-plastic"]) < 1e-12


def test_gms_virgin_curve_and_wiping_out():
    """GMS without micro-damping: the virgin curve is Σ min(k_i x, a_i g) (each element a spring
    until it slips at a_i g), and after an inner loop 0 → 10 → 4 → 10 µm the force returns to
    the virgin curve's value at 10 µm and then follows it to 20 µm: the inner loop is wiped out
    (Al-Bender et al. 2005, nonlocal memory). LuGre's does not close."""
    speed, h = 1e-5, 1e-3  # 10 µm/s, 1e-8 m per step
    steps = lambda microns: round(microns * 1e-6 / (speed * h))  # noqa: E731
    path = [speed] * steps(10) + [-speed] * steps(6) + [speed] * steps(16)
    values = {**SET_1995, "sigma1": 0.0}
    out = {}
    for kind in ("gms", "lugre"):
        section, fns = model(kind, values) if kind == "gms" else model(kind)
        forces, _ = ride(section, fns, path, h)
        out[kind] = forces - SET_1995["sigma2"] * np.array(path)
    section, _ = model("gms", values)
    k, a = section.element_values()
    g = lugre.stribeck(section.vector(1.0), speed)
    virgin = lambda x: float(np.minimum(k * x, a * g).sum())  # noqa: E731
    at10, at20 = steps(10) - 1, len(path) - 1
    closed = steps(10) + steps(6) + steps(6) - 1  # back at 10 µm
    assert out["gms"][at10] == pytest.approx(virgin(10e-6), rel=1e-3)
    assert out["gms"][closed] == pytest.approx(out["gms"][at10], abs=1e-4)
    assert out["gms"][at20] == pytest.approx(virgin(20e-6), rel=1e-3)
    assert abs(out["lugre"][closed] - out["lugre"][at10]) > 0.05  # LuGre's loop stays open


def test_gms_default_elements_follow_lugre_presliding_curve():
    """The default elements: Σ a_i = 1, Σ k_i = σ0 (1 − e^−0.1)/0.1, and the virgin curve
    Σ min(k_i x, a_i fs) passes through fs (1 − exp(−σ0 x/fs)) at each break displacement."""
    section, _ = model("gms")
    k, a = section.element_values()
    zs = SET_1995["fs"] / SET_1995["sigma0"]
    assert a.sum() == pytest.approx(1.0, rel=1e-12)
    assert k.sum() == pytest.approx(SET_1995["sigma0"] * (1 - math.exp(-0.1)) / 0.1, rel=1e-12)
    breaks = a * SET_1995["fs"] / k
    for d in breaks[:-1]:
        curve = float(np.minimum(k * d, a * SET_1995["fs"]).sum())
        assert curve == pytest.approx(SET_1995["fs"] * (1 - math.exp(-d / zs)), rel=1e-12)


def test_static_model_has_no_state_and_is_its_law():
    section, fns = model("stribeck")
    p = section.vector(1.0)
    assert section.initial_state(1.0).size == 0
    for v in (-3e-3, -1e-6, 0.0, 2e-5, 5e-2):
        g = lugre.stribeck(p, v)
        expected = g * math.tanh(v / (SET_1995["vs"] / 100)) + SET_1995["sigma2"] * v
        assert fns.force(p, v, 0.0, (), fns.rates(p, v, 0.0, ())) == pytest.approx(
            expected, rel=1e-15
        )
    assert math.isnan(fns.deflection(p, ()))


def test_every_model_gives_a_lugre_equivalent_or_says_it_has_none():
    """The compensator's nominal σ0, σ1, σ2 default to the plant model's LuGre equivalent
    (docs/model.md §10); a static model has no σ0, σ1."""
    for kind in FRICTIONS:
        section, _ = model(kind)
        eq = section.lugre_equivalent()
        assert set(eq) == {"sigma0", "sigma1", "sigma2"}
        assert eq["sigma2"] == SET_1995["sigma2"]
        assert (eq["sigma0"] is None) == (kind in ("stribeck", "karnopp"))
    assert model("gms")[0].lugre_equivalent()["sigma0"] == pytest.approx(95162.58196404, rel=1e-12)
