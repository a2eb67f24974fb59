"""The open-loop drives (docs/model.md §11) and every friction model in the compiled loop: the
drives' laws, the velocity drive's kinematics, each model's steady state through the loop, the
record's `bristle`, and the scenario rules the drives and models bring."""

import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import frictionlab.model.friction  # noqa: F401  (fills the registry)
from frictionlab.base.errors import UserError
from frictionlab.loop.simulate import simulate
from frictionlab.model.controllers.profile import Profile, evaluate
from frictionlab.model.registry import FRICTIONS
from frictionlab.scenario.loading import validate
from tests.conftest import scenario

SET_1995 = {
    "sigma0": 1e5,
    "sigma1": math.sqrt(1e5),
    "sigma2": 0.4,
    "fc": 1.0,
    "fs": 1.5,
    "vs": 1e-3,
}


def drive(controller: dict, friction: dict | None = None, **simulation) -> dict:
    """A unit mass on the 1995 contact at rest, under an open-loop drive."""
    friction = friction or {"kind": "lugre", **SET_1995}
    return {
        "plant": {"mass": 1.0, "friction": friction, "initial": {"velocity": 0.0, "bristle": 0.0}},
        "controller": controller,
        "estimator": {"kind": "true"},
        "simulation": {"duration": 1.0, "sample_time": 1e-4, "substeps": 1, **simulation},
        "output": {"every": 1},
        "metrics": {"steady_after": 0.0},
    }


def section(kind: str) -> dict:
    """The model `kind` with the keys it takes of the 1995 set."""
    fields = FRICTIONS.get(kind).model_fields
    return {"kind": kind, **{k: v for k, v in SET_1995.items() if k in fields}}


def test_profile_is_a_table_plus_a_chirp():
    """w(t) = P(t) + A sin(2π (f0 t + (f1 − f0) t²/(2T)) + φ): P linear between the points,
    held outside, a repeated time a step; the chirp continues at f1 after T."""
    profile = Profile(
        points=[(0.5, 1.0), (1.0, 3.0), (1.0, -2.0), (2.0, 0.0)],
        amplitude=0.5,
        frequency=1.0,
        frequency_end=3.0,
        sweep=2.0,
        phase=0.3,
    )
    p = profile.vector(10.0)

    def expected(t):
        if t < 0.5:
            base = 1.0
        elif t < 1.0:
            base = 1.0 + 4.0 * (t - 0.5)
        elif t < 2.0:
            base = -2.0 + 2.0 * (t - 1.0)
        else:
            base = 0.0
        cycles = t + (3.0 - 1.0) * t * t / 4.0 if t <= 2.0 else 2.0 + 2.0 + 3.0 * (t - 2.0)
        return base + 0.5 * math.sin(2 * math.pi * cycles + 0.3)

    for t in (0.0, 0.25, 0.5, 0.75, 0.999, 1.0, 1.5, 2.0, 2.5, 7.0):
        assert evaluate(p, 0, t) == pytest.approx(expected(t), rel=1e-12, abs=1e-12), t
    with pytest.raises(ValueError, match="must not decrease"):
        Profile(points=[(1.0, 0.0), (0.5, 1.0)])


def test_force_drive_applies_its_law_held_over_the_sample():
    """A ramp u = 2 t: the record's u_k is the law at t_k, and the mass's motion under u_k held
    over each sample is that of an independent integration of the LuGre plant (scipy's DOP853 at
    tight tolerances, sample by sample)."""
    run = simulate(
        validate(
            drive({"kind": "force-drive", "points": [[0, 0], [1, 2]]}, duration=0.05, substeps=10),
            "t",
        )
    )
    t, u, y = run.signals["time"], run.signals["control"], run.signals["position"]
    np.testing.assert_array_equal(u, 2.0 * t)
    s0, s1, s2, fc, fs, vs = (SET_1995[k] for k in ("sigma0", "sigma1", "sigma2", "fc", "fs", "vs"))

    def rhs(_t, x, force):
        g = fc + (fs - fc) * math.exp(-((x[1] / vs) ** 2))
        dz = x[1] - s0 * abs(x[1]) * x[2] / g
        return [x[1], force - (s0 * x[2] + s1 * dz + s2 * x[1]), dz]

    x, reference = np.zeros(3), []
    for k in range(t.size):
        reference.append(x[0])
        x = solve_ivp(rhs, (0, 1e-4), x, args=(u[k],), method="DOP853", rtol=1e-12, atol=1e-16).y[
            :, -1
        ]
    np.testing.assert_allclose(y, reference, rtol=1e-7, atol=1e-15)
    assert 0 < y[-1] < 2 * u[-1] / s0  # presliding: about the spring's u/σ0


def test_velocity_drive_moves_the_contact_kinematically():
    """v_k = w(t_k) held over each sample: y advances by Ts v_k exactly, the mass plays no part,
    and the recorded control is the friction force, which settles on the Stribeck curve."""
    v0 = 2e-3
    data = drive({"kind": "velocity-drive", "points": [[0, v0]]}, duration=0.2)
    run = simulate(validate(data, "t"))
    s = run.signals
    np.testing.assert_array_equal(s["velocity"], np.full(s["time"].size, v0))
    np.testing.assert_allclose(np.diff(s["position"]), 1e-4 * v0, rtol=1e-12)
    np.testing.assert_array_equal(s["control"], s["friction"])
    steady = FRICTIONS.get("lugre")(**SET_1995).steady(v0)
    assert s["friction"][-1] == pytest.approx(float(steady), rel=1e-9)
    heavy = simulate(validate({**data, "plant": {**data["plant"], "mass": 1e6}}, "t"))
    np.testing.assert_array_equal(heavy.signals["friction"], s["friction"])  # no mass in it


def test_spring_pull_is_its_law():
    run = simulate(
        validate(
            drive({"kind": "spring-pull", "stiffness": 2.0, "velocity": 0.1, "start": 0.3}), "t"
        )
    )
    s = run.signals
    np.testing.assert_allclose(
        s["control"], 2.0 * (0.3 + 0.1 * s["time"] - s["position_measured"]), rtol=1e-12
    )


@pytest.mark.parametrize("kind", sorted(set(FRICTIONS) - {"karnopp"}))
def test_every_model_settles_on_its_steady_force_in_the_loop(kind):
    """Each friction model, compiled into the loop with RK4, moved at a constant velocity: its
    friction force settles on its analytic steady force, and the record's bristle is its
    deflection (z; F_d/σ0 for Dahl; Σ F_i/K for GMS; NaN for the static model)."""
    v = 3e-3
    data = drive({"kind": "velocity-drive", "points": [[0, v]]}, section(kind), duration=0.3)
    run = simulate(validate(data, "t"))
    s = run.signals
    model = run.scenario.plant.friction
    assert s["friction"][-1] == pytest.approx(float(model.steady(v)), rel=1e-9)
    z = s["bristle"][-1]
    if kind == "stribeck":
        assert math.isnan(z)
    elif kind == "dahl":
        assert z * SET_1995["sigma0"] == pytest.approx(
            s["friction"][-1] - SET_1995["sigma2"] * v, rel=1e-12
        )
    else:  # z_ss = g(v)/σ0 (GMS: Σ a_i g / K with Σ a_i = 1)
        g = s["friction"][-1] - SET_1995["sigma2"] * v
        assert z == pytest.approx(g / model.lugre_equivalent()["sigma0"], rel=1e-6)


def test_karnopp_in_the_loop_sticks_below_fs_and_slides_above():
    """A force step from 1.4 N (below fs: no motion at all, F = u) to 2 N (above: slides)."""
    data = drive(
        {"kind": "force-drive", "points": [[0, 1.4], [0.5, 1.4], [0.5, 2.0]]}, section("karnopp")
    )
    s = simulate(validate(data, "t")).signals
    before = s["time"] < 0.5
    assert np.all(s["position"][before] == 0.0)
    np.testing.assert_array_equal(s["friction"][before], 1.4)
    assert s["velocity"][-1] > 0.1


def test_lugre_given_explicitly_is_the_default_bit_for_bit():
    implicit = simulate(scenario("full-state", "simulation.duration=5"))
    explicit = simulate(
        scenario("full-state", "simulation.duration=5", "plant.friction.kind=lugre")
    )
    for name, values in implicit.signals.items():
        np.testing.assert_array_equal(values, explicit.signals[name])


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (
            ["controller={kind: velocity-drive}", "actuator.saturation=5"],
            "actuator: a velocity drive moves the contact kinematically",
        ),
        (
            ["controller={kind: velocity-drive}", "plant.friction={kind: karnopp}"],
            "plant.friction.kind: karnopp's stick force balances the applied force",
        ),
        (
            ["plant.friction={kind: stribeck}"],
            "controller.nominal.sigma0: the plant's friction model 'stribeck' has no LuGre "
            "sigma0, sigma1 for the compensator to assume",
        ),
        (
            ["plant.friction={kind: dahl}"],
            "controller.nominal.sigma1: the plant's friction model 'dahl' has no LuGre sigma1",
        ),
        (
            ["plant.friction={kind: elasto-plastic, breakaway: 0.3}"],
            "plant.friction.breakaway: must be < fc/sigma0 = 0.2 m",
        ),
        (
            ["plant.friction={kind: gms, elements: 2, stiffness: [1, 2], weights: [0.5, 0.6]}"],
            "plant.friction.weights: must sum to 1",
        ),
        (["plant.friction={kind: lugre, alpha: 1}"], "plant.friction.alpha: unknown key"),
    ],
)
def test_scenario_rules_of_drives_and_models(overrides, message):
    with pytest.raises(UserError) as err:
        scenario("full-state", *overrides)
    assert message in str(err.value)
    assert "\n" not in str(err.value)


def test_a_static_plant_runs_with_an_explicit_nominal():
    sc = scenario(
        "full-state",
        "simulation.duration=5",
        "plant.friction={kind: stribeck}",
        "controller.nominal=" + json.dumps({"sigma0": 5.0, "sigma1": 2 * math.sqrt(5)}),
    )
    run = simulate(sc)
    assert run.status == "ok" and np.all(np.isnan(run.signals["bristle"]))
