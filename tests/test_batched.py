"""The batched kernel (frictionlab.loop.batched): every lane is its point run alone, bit for bit.

Three levels: each block's lane forms against its scalar functions, on random lanes and inputs
(no kernel compiled: every block of the registry that has lane forms, plugins included); batches
of the paper's loop against the scalar loop, point by point (final states, the metrics' sums,
status, samples), diverging points and lanes of other durations among them; and a sweep's rows
with and without batches. The exp the lanes call is the C library's, checked at import
(frictionlab.loop.libm_exp)."""

import importlib
import math

import h5py
import numpy as np
import pytest
from conftest import scenario

from frictionlab.loop import batched, lanes, libm_exp
from frictionlab.loop.inlining import bound
from frictionlab.loop.simulate import Loop, record_matrix
from frictionlab.model.registry import CONTROLLERS, ESTIMATORS
from frictionlab.studies.lugre1995 import model_override
from frictionlab.studies.sweep import run_sweep
from frictionlab.studies.sweep.grid import parse_grid
from frictionlab.studies.sweep.plan import build

LANES = 5


def bits(x) -> bytes:
    return np.ascontiguousarray(np.asarray(x, dtype=np.float64)).tobytes()


def lane_functions(block, sc) -> dict:
    """The block's lane forms as the batched kernel binds them (the exp, the sizes)."""
    module = importlib.import_module(block.module_name())
    names = {"math": libm_exp.math, **block.lane_sizes(sc)}
    return {name: bound(getattr(module, name), names) for name in block.lane_functions}


def inputs(rng, n: int) -> np.ndarray:
    """Measurements as a loop sees them, and the cases a branch turns on: a repeat (e = 0 for a
    filter that caught up), a jump, zero, a large value, an infinity and a NaN at the end. The
    NaN is the one this CPU's arithmetic makes (of ∞ − ∞), as every NaN of a run is: two NaNs of
    other signs or payloads meeting in one operation give the bits of whichever operand comes
    first, which the IEEE standard leaves to the machine."""
    x = np.cumsum(rng.normal(0.0, 0.01, n))
    x[n // 4] = x[n // 4 - 1]
    x[n // 3] += 5.0
    x[n // 2] = 0.0
    infinity = np.array([math.inf])
    with np.errstate(invalid="ignore"):
        x[-3], x[-2], x[-1] = 1e200, math.inf, (infinity - infinity)[0]
    return x


ESTIMATOR_CASES = [
    ("adaptive", ["estimator.k=100", "estimator.gamma=1000"]),
    ("adaptive", ["estimator.leakage=0.5", "estimator.deadzone=0.004"]),
    ("adaptive", ["estimator.initial.y_hat=0.3"]),
]


def estimator_cases():
    cases = list(ESTIMATOR_CASES)
    for kind, cls in ESTIMATORS.items():
        if kind != "adaptive" and cls.lane_functions and lanes.lane_problem(cls) is None:
            cases.append((kind, []))
    return cases


@pytest.mark.parametrize("kind, overrides", estimator_cases())
def test_an_estimators_lane_forms_are_its_scalar_functions(kind, overrides):
    """Lanes of other parameters (k scaled per lane), the same inputs as the scalar functions on
    one copy of the state per lane: the same estimate and state after every sample."""
    rng = np.random.default_rng(1)
    scs = [scenario("paper-noisy", f"estimator.kind={kind}", *overrides) for _ in range(LANES)]
    if kind == "adaptive":
        scs = [
            scenario("paper-noisy", *overrides, f"estimator.k={10.0 * (i + 1)}")
            for i in range(LANES)
        ]
    block, module = scs[0].estimator, importlib.import_module(scs[0].estimator.module_name())
    f = lane_functions(block, scs[0])
    P = np.stack([np.asarray(sc.estimator.parameters(sc), float) for sc in scs], 1).copy()
    states = [np.array(sc.estimator.initial_state(sc), float) for sc in scs]
    S = np.stack(states, 1).copy()
    out = np.zeros(max(1, len(block.internals())))
    ym, v = inputs(rng, 200), rng.normal(0.0, 0.3, 200)
    for k in range(ym.size):
        for i in range(LANES):
            if k == 0:
                module.init(P[:, i].copy(), states[i], ym[0])
                f["init_lane"](P, S, i, ym[0])
            want = module.update(P[:, i].copy(), states[i], ym[k], v[k], 1e-3, out)
            got = f["update_lane"](P, S, i, ym[k], v[k], 1e-3)
            assert bits(got) == bits(want), (kind, k, i, got, want)
            assert bits(S[:, i]) == bits(states[i]), (kind, k, i)


CONTROLLER_CASES = [
    ("adaptive-lugre", []),
    ("adaptive-lugre", ["controller.fuzzy.centers=[-1.0, 0.0, 1.0]", "controller.k0=3"]),
    ("pd", ["controller.kp=30", "controller.kd=8"]),
]


@pytest.mark.parametrize("kind, overrides", CONTROLLER_CASES)
def test_a_controllers_lane_forms_are_its_scalar_functions(kind, overrides):
    """u and F̂ (the scalar function's out[0]) and the state after every sample, lanes of other
    gains (kp scaled per lane), the fuzzy sets' number fixed as a batched kernel fixes it."""
    rng = np.random.default_rng(2)
    scs = [
        scenario("paper-noisy", f"controller.kind={kind}", *overrides, f"controller.kp={i + 1.0}")
        for i in range(LANES)
    ]
    block, module = scs[0].controller, importlib.import_module(scs[0].controller.module_name())
    f = lane_functions(block, scs[0])
    P = np.stack([np.asarray(sc.controller.parameters(sc), float) for sc in scs], 1).copy()
    states = [np.array(sc.controller.initial_state(sc), float) for sc in scs]
    S = np.stack(states, 1).copy()
    out = np.zeros(scs[0].layout().controller_width)
    ym, vhat = inputs(rng, 200), rng.normal(0.0, 0.5, 200)
    for k in range(ym.size):
        t = k * 1e-3
        yd, yd1, yd2 = 3.0 * math.sin(0.06 * t), 0.18 * math.cos(0.06 * t), -0.01 * t
        for i in range(LANES):
            want = module.update(
                P[:, i].copy(), states[i], t, yd, yd1, yd2, ym[k], vhat[k], 1e-3, out
            )
            u, f_hat = f["update_lane"](P, S, i, t, yd, yd1, yd2, ym[k], vhat[k], 1e-3)
            assert (bits(u), bits(f_hat)) == (bits(want), bits(out[0])), (kind, k, i)
            assert bits(S[:, i]) == bits(states[i]), (kind, k, i)


STAGE_CASES = [
    ("sensor", "bias", "sensor.bias.value=0.001"),
    ("sensor", "quantization", "sensor.quantization.resolution=1e-4"),
    ("actuator", "saturation", "actuator.saturation.limit=5"),
    ("actuator", "deadband", "actuator.deadband.width=0.2"),
    ("actuator", "rate_limit", "actuator.rate_limit.rate=1000"),
    ("disturbance", "step", "disturbance.step.force=0.5"),
    ("disturbance", "sine", "disturbance.sine.amplitude=0.5"),
]


@pytest.mark.parametrize("family, stage, override", STAGE_CASES)
def test_a_stages_lane_forms_are_its_scalar_functions(family, stage, override):
    rng = np.random.default_rng(3)
    sc = scenario("paper-noisy", override)
    block = next(iter(sc.chains()[family]))
    module = importlib.import_module(block.module_name())
    f = lane_functions(block, sc)
    p = np.asarray(block.parameters(sc), float)
    P = np.repeat(p[:, None], LANES, 1) * (1.0 + 0.1 * np.arange(LANES))
    states = [np.array(block.initial_state(sc), float) for _ in range(LANES)]
    S = np.stack(states, 1).copy()
    x = inputs(rng, 200) * 100.0
    for k in range(x.size):
        for i in range(LANES):
            if k == 0:
                module.init(P[:, i].copy(), states[i], x[0])
                f["init_lane"](P, S, i, x[0])
            want = module.apply(P[:, i].copy(), states[i], k * 0.05, x[k])
            got = f["apply_lane"](P, S, i, k * 0.05, x[k])
            assert bits(got) == bits(want), (stage, k, i)
            assert bits(S[:, i]) == bits(states[i]), (stage, k, i)


def test_a_block_without_lane_forms_runs_alone_and_says_why():
    assert lanes.unbatched(scenario("paper-noisy")) is None
    assert lanes.unbatched(scenario("paper-noisy", "estimator.kind=kalman")) == (
        "kalman has no lane form (frictionlab.model.estimators.kalman.init_lane)"
    )
    assert lanes.batch_key(scenario("paper-noisy", "estimator.kind=kalman")) is None
    exact = scenario("paper-noisy", "estimator.discretisation=exact")
    assert lanes.unbatched(exact) == "adaptive with discretisation: exact has no lane form"
    assert lanes.batch_key(exact) is None  # its points run the scalar kernel, never Euler lanes
    delayed = scenario("paper-noisy", "sensor.delay=2")
    assert "delay has no lane form" in lanes.unbatched(delayed)
    for kind, cls in CONTROLLERS.items():  # every controller says one thing or the other
        problem = lanes.lane_problem(cls)
        assert problem is None or problem.startswith(f"{kind} has no lane form")


def test_what_a_batch_shares():
    """Points of other estimator and controller parameters and other durations share a batch;
    another plant, reference, noise seed or sample time does not."""
    key = lanes.batch_key(scenario("paper-noisy"))
    same = ["estimator.gamma=1000", "controller.kp=3", "simulation.duration=10"]
    assert all(lanes.batch_key(scenario("paper-noisy", s)) == key for s in same)
    other = [
        "plant.mass=11",
        "reference.amplitude=2",
        "noise.seed=2",
        "simulation.sample_time=0.002",
    ]
    assert all(lanes.batch_key(scenario("paper-noisy", s)) != key for s in other)


# ---------------------------------------------------------------- the paper's loop, batched


def scalar_run(sc) -> Loop:
    loop = Loop(sc)
    loop.run(loop.n, record_matrix(-(-loop.n // loop.every), loop.layout.width))
    return loop


def assert_run_alone(sc, lane) -> int:
    """Assert that a batch's `lane` is the scalar loop's run of `sc`, bit for bit: its samples,
    status, sums, final plant, estimator and controller state, and metrics; the scalar status."""
    loop = scalar_run(sc)
    assert lane.samples == loop.done and lane.status == ("ok", "diverged")[loop.status > 0]
    assert bits(lane.accumulators) == bits(loop.acc)
    assert bits(lane.x) == bits(loop.x)
    assert bits(lane.estimator_state) == bits(loop.state[1])
    assert bits(lane.controller_state) == bits(loop.state[2])
    assert bits(list(lane.metrics.values())) == bits(list(loop_metrics(loop).values()))
    return loop.status


def map_points(n: int, seed: int) -> list[tuple[float, float]]:
    """n points of the paper's (k, γ) map, log-uniform: most diverge, some do not."""
    rng = np.random.default_rng(seed)
    k, gamma = np.exp(rng.uniform(0.0, math.log(1000), n)), np.exp(rng.uniform(0, math.log(1e4), n))
    return [(float(a), float(b)) for a, b in zip(k, gamma)] + [(100.0, 1000.0), (1.0, 0.5)]


def map_scenarios(durations: tuple, steady_after: float) -> list:
    """The noisy example at map_points(10, seed=5), the i-th point lasting durations[i % 3]."""
    return [
        scenario(
            "paper-noisy",
            f"estimator.k={k!r}",
            f"estimator.gamma={g!r}",
            f"simulation.duration={durations[i % len(durations)]}",
            f"metrics.steady_after={steady_after}",
        )
        for i, (k, g) in enumerate(map_points(10, seed=5))
    ]


def test_each_lane_is_its_point_run_alone():
    """A batch of map points (diverging ones among them: status 1 and 2), of three durations,
    steady_after inside the run: each lane's final plant, estimator and controller state, its
    sums, status, samples, metrics and divergence time are those of the scalar loop."""
    scs = map_scenarios((6, 9, 12), steady_after=4)
    runs = batched.run_batch(scs)
    statuses = set()
    for sc, lane in zip(scs, runs):
        statuses.add(assert_run_alone(sc, lane))
    assert {0, 1, 2} <= statuses or {0, 2} <= statuses  # lanes that end and lanes that diverge


def test_lanes_packed_into_fewer_slabs_are_their_points_run_alone(monkeypatch):
    """Ten map points in slabs of 3 lanes, packed every 500 samples: as lanes stop (diverged, or
    at the end of a shorter run), the live ones move into fewer slabs. Each lane is still its
    point run alone, bit for bit; the packing did happen (fewer slabs ran than at the start)."""
    monkeypatch.setattr(batched, "CALL_SAMPLES", 500)
    packed = []
    repack = batched._repack
    monkeypatch.setattr(
        batched, "_repack", lambda slabs, width: packed.append(len(slabs)) or repack(slabs, width)
    )
    scs = map_scenarios((2, 3, 6), steady_after=1.2)
    runs = batched.run_batch(scs, lanes=3)
    for sc, lane in zip(scs, runs):
        assert_run_alone(sc, lane)
    assert packed[0] == 4 and min(packed) < 4


def test_packing_keeps_the_slabs_when_it_would_free_none():
    """Slabs of 4 lanes with 3, 2 and 4 live lanes need three slabs still: kept as they are; with
    1, 2 and 1 live, one slab holds them, in slab order."""

    def slab(first, width=4):
        return (np.arange(first, first + width, dtype=float), np.ones((2, width)) * first)

    kept = [(slab(0), 3), (slab(4), 2), (slab(8), 4)]
    assert batched._repack(kept, 4) is kept
    ((arrays, m),) = batched._repack([(slab(0), 1), (slab(4), 2), (slab(8), 1)], 4)
    assert m == 4
    assert arrays[0].tolist() == [0.0, 4.0, 5.0, 8.0]
    assert arrays[1].tolist() == [[0.0, 4.0, 4.0, 8.0]] * 2
    assert arrays[1].flags.c_contiguous


RIG = [
    "sensor.bias.value=0.002",
    "sensor.quantization.resolution=1e-4",
    "actuator.saturation.limit=6",
    "actuator.deadband.width=0.05",
    "actuator.rate_limit.rate=2000",
    "disturbance.step.force=0.5",
    "disturbance.step.at=3",
    "disturbance.sine.amplitude=0.3",
    "disturbance.sine.frequency=0.5",
]


def test_each_lane_with_rig_stages_is_its_point_run_alone():
    """Every stage with a lane form in each chain (sensor bias and quantiser, actuator
    saturation, dead band and rate limit, step and sine loads), the stages' parameters other in
    each lane (the saturation's limit and the quantiser's step scaled, the load's force), with map
    points: each lane's final state, sums, status, samples and metrics are the scalar loop's.
    The stages act: the same points without them end elsewhere."""
    points = map_points(6, seed=7)
    scs = [
        scenario(
            "paper-noisy",
            *RIG,
            f"actuator.saturation.limit={4.0 + i!r}",
            f"sensor.quantization.resolution={1e-4 * (1 + i % 3)!r}",
            f"disturbance.step.force={0.1 * i!r}",
            f"estimator.k={k!r}",
            f"estimator.gamma={g!r}",
            f"simulation.duration={(6, 9)[i % 2]}",
            "metrics.steady_after=4",
        )
        for i, (k, g) in enumerate(points)
    ]
    chains = scs[0].chains()
    assert [len(chains[f]) for f in ("sensor", "actuator", "disturbance")] == [2, 3, 2]
    runs = batched.run_batch(scs)
    statuses = set()
    for sc, lane in zip(scs, runs):
        statuses.add(assert_run_alone(sc, lane))
    assert 0 in statuses and statuses - {0}  # lanes that end and lanes that diverge
    bare = batched.run_batch(
        [
            scenario(
                "paper-noisy",
                f"estimator.k={k!r}",
                f"estimator.gamma={g!r}",
                f"simulation.duration={(6, 9)[i % 2]}",
                "metrics.steady_after=4",
            )
            for i, (k, g) in enumerate(points)
        ]
    )
    assert all(bits(a.x) != bits(b.x) for a, b in zip(runs, bare) if a.status == "ok")


# the models whose state or step differ most from LuGre's: two states and a stick function, N
# elements, a stick logic in the step (each compiles a kernel: the others are alike)
FRICTION_MODELS = ("elasto-plastic", "gms", "karnopp")


@pytest.mark.parametrize("kind", FRICTION_MODELS)
def test_each_lane_on_another_friction_model_is_its_point_run_alone(kind):
    """The plant's friction model is the batch's (its state tuple of the model's length: GMS with
    its elements, Karnopp's stick logic in the integrator's update): each lane's final state,
    sums and controller states are the scalar loop's on that plant; the paper's LuGre plant is
    another batch."""
    paper = scenario("paper-noisy").plant.friction.model_dump()
    plant = (model_override(kind, paper), "plant.initial.bristle=0")
    nominal = 'controller.nominal={"sigma0": 5.0, "sigma1": 4.47213595499958}'
    points = [(30.0, 300.0), (100.0, 1000.0), (5.0, 50.0)]
    scs = [
        scenario(
            "paper-noisy",
            *plant,
            nominal,
            f"estimator.k={k!r}",
            f"estimator.gamma={g!r}",
            "simulation.duration=4",
            "metrics.steady_after=2",
        )
        for k, g in points
    ]
    assert lanes.batch_key(scs[0]) is not None
    assert len({lanes.batch_key(sc) for sc in scs}) == 1
    runs = batched.run_batch(scs)
    assert runs[0].x.size == scs[0].plant.friction.initial_state(0.0).size + 2
    for sc, lane in zip(scs, runs):
        assert_run_alone(sc, lane)
    lugre = scenario("paper-noisy", "plant.initial.bristle=0", nominal, "simulation.duration=4")
    assert lanes.batch_key(lugre) != lanes.batch_key(scs[0])


def test_a_velocity_drive_runs_alone():
    drive = scenario("lugre-1995/frictional-lag")
    assert lanes.unbatched(drive) is not None
    assert lanes.batch_key(drive) is None


def loop_metrics(loop: Loop) -> dict:
    from frictionlab.loop.metrics import from_accumulators

    return from_accumulators(loop.acc, loop.done, loop.ts, loop.x)


def test_a_sweeps_rows_are_those_of_its_points_run_one_by_one(tmp_path):
    """The same small map with seeds, in batches and point by point: every column of every row
    the same bits but the wall time; the file says how its points ran."""
    sc = scenario("paper-noisy", "simulation.duration=8", "metrics.steady_after=3")
    grids = ["estimator.k=log:1:1000:4", "estimator.gamma=log:1:10000:4"]
    a = run_sweep(sc, grids, seeds=2, out=tmp_path / "lanes.h5", workers=1)
    b = run_sweep(sc, grids, seeds=2, out=tmp_path / "alone.h5", workers=1, lanes=0)
    c = run_sweep(sc, grids, seeds=2, out=tmp_path / "fives.h5", workers=1, lanes=5)
    with h5py.File(a.path) as fa, h5py.File(b.path) as fb, h5py.File(c.path) as fc:
        rows_a, rows_b, rows_c = fa["rows"][()], fb["rows"][()], fc["rows"][()]
        slabs = "lanes in lock-step, up to 8 slabs per batch; exp: "
        assert fa.attrs["kernel"].startswith(f"{batched.LANES} {slabs}")
        assert fc.attrs["kernel"].startswith(f"5 {slabs}")
        assert fb.attrs["kernel"] == "scalar"
    assert len(rows_a) == 32 and (rows_a["status"] == b"diverged").sum() > 0
    for name in rows_a.dtype.names:
        if name != "wall_time":
            assert bits_of(rows_a[name]) == bits_of(rows_b[name]) == bits_of(rows_c[name]), name


def bits_of(column) -> bytes:
    return np.ascontiguousarray(column).tobytes()


def test_kept_signals_run_alone():
    sc = scenario("paper-noisy", "simulation.duration=1")
    plan = build(sc, [parse_grid("estimator.k=1,10")], keep="kept")
    assert all(plan.batch_key(row) is None for row in plan.rows)
    plan = build(sc, [parse_grid("estimator.k=1,10")])
    assert plan.batch_key(plan.rows[0]) == plan.batch_key(plan.rows[1]) is not None


# ------------------------------------------------------------------------- the lanes' exp


def test_the_exp_self_test_decides_what_the_lanes_call():
    """FAITHFUL is the self-test's verdict, and `math` follows it: the port where it matched the
    library on every test argument, the library's own exp where not."""
    assert (libm_exp.SELF_TEST == 0) == libm_exp.FAITHFUL
    assert (
        libm_exp.mismatches(libm_exp.test_inputs(libm_exp.SELF_TEST_INPUTS)) == libm_exp.SELF_TEST
    )
    if libm_exp.FAITHFUL:
        assert libm_exp.math.exp is libm_exp.exp and libm_exp.math.sin is math.sin
    else:
        assert libm_exp.math is math


@pytest.mark.skipif(not libm_exp.FAITHFUL, reason="the port is not this C library's exp here")
def test_the_port_is_the_libraries_exp_where_it_is_used():
    """Another million arguments than the self-test's (another seed), the edges of every branch
    among them: the bits of the library's exp (Python's math.exp is it too)."""
    xs = libm_exp.test_inputs(1_000_000, seed=11)
    assert libm_exp.mismatches(xs) == 0
    out = np.empty(4)
    libm_exp._port(np.array([0.0, 1.0, -745.0, 709.7]), out)
    assert list(out) == [1.0, math.exp(1.0), math.exp(-745.0), math.exp(709.7)]
    assert out[2] == 5e-324  # the smallest subnormal, rounded as the library rounds it
