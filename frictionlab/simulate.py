"""One run of the sampled-data loop (shared/spec/simulation.md): scenario in, `Run` out.

Python prepares plain arrays, the compiled kernel runs the samples (in chunks when a caller wants to
see progress, e.g. a live viewer), and the metrics are formed from accumulators that saw every
sample, not the thinned record.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

from frictionlab import kernel
from frictionlab.component import Signal
from frictionlab.metrics import from_accumulators
from frictionlab.plant import parameter_vector
from frictionlab.registry import INTEGRATORS
from frictionlab.results import Run
from frictionlab.scenario import Scenario

CORE_SIGNALS = (
    Signal("time", "s", "sample time t_k"),
    Signal("position", "m", "y, the true position"),
    Signal("position_measured", "m", "y_m, the measured position (with noise)"),
    Signal("position_ref", "m", "y_d, the reference position"),
    Signal("velocity", "m/s", "v, the true velocity"),
    Signal("velocity_ref", "m/s", "y_d', the reference velocity"),
    Signal("velocity_estimate", "m/s", "v_hat, the estimator's velocity"),
    Signal("control", "N", "u, the force held over [t_k, t_k + Ts)"),
    Signal("friction", "N", "F, the LuGre friction force"),
    Signal("bristle", "m", "z, the bristle deflection"),
)
assert tuple(s.name for s in CORE_SIGNALS) == kernel.CORE_COLUMNS

Notify = Callable[[str], None]
OnChunk = Callable[[Run, int, int], None]


def noise_sequence(scenario: Scenario) -> np.ndarray:
    """n_k ~ N(0, std²), i.i.d., from numpy's PCG64(seed), one draw per sample (none if std = 0)."""
    n = scenario.simulation.samples
    if scenario.noise.std == 0:
        return np.zeros(n)
    rng = np.random.Generator(np.random.PCG64(scenario.noise.seed))
    return rng.normal(0.0, scenario.noise.std, n)


def kernel_key(scenario: Scenario) -> tuple[str, str, str, str]:
    """The block modules (reference, estimator, controller, integrator) that select a kernel."""
    return (
        scenario.reference.module_name(),
        scenario.estimator.module_name(),
        scenario.controller.module_name(),
        INTEGRATORS.get(scenario.simulation.integrator).module_name(),
    )


def load_kernel(scenario: Scenario, notify: Notify | None = None):
    """The compiled `simulate` for the scenario's blocks; `notify` hears of a first-time compile."""
    module = kernel.kernel_module(*kernel_key(scenario))
    if notify is not None and not kernel.is_cached(module):
        notify("compiling the simulation kernel (first run only)…")
    return module.simulate


def simulate(
    scenario: Scenario,
    *,
    notify: Notify | None = None,
    on_chunk: OnChunk | None = None,
    chunk_seconds: float | None = None,
) -> Run:
    """Simulate `scenario` and return its `Run` (status, metrics, thinned signals).

    `on_chunk(run, first_row, stop_row)` is called after each chunk of `chunk_seconds` of
    simulated time (all at once when None) with the rows of `run.signals` filled so far.
    """
    sim, est, ctl = scenario.simulation, scenario.estimator, scenario.controller
    loop = load_kernel(scenario, notify)
    n, ts, every = sim.samples, sim.sample_time, scenario.output.every

    est_signals = tuple(
        Signal(f"estimator/{s.name}", s.units, s.description, s.width) for s in est.internals()
    )
    signals = CORE_SIGNALS + est_signals + tuple(ctl.signals())
    n_est = sum(s.width for s in est_signals)
    n_ctl = sum(s.width for s in ctl.signals())
    # column-major: each signal is contiguous (written to HDF5 and Rerun without a copy)
    rec = np.full((-(-n // every), len(CORE_SIGNALS) + n_est + n_ctl), np.nan, order="F")
    init = scenario.plant.initial
    x = np.array([init.position, init.velocity, init.bristle])
    est_s = np.array(est.initial_state(scenario), dtype=np.float64)
    ctl_s = np.array(ctl.initial_state(scenario), dtype=np.float64)
    args = (
        ts,
        sim.substeps,
        every,
        sim.divergence_limit,
        scenario.metrics.steady_after,
        parameter_vector(scenario.plant),
        scenario.reference.parameters(scenario),
        np.asarray(est.parameters(scenario), dtype=np.float64),
        np.asarray(ctl.parameters(scenario), dtype=np.float64),
        noise_sequence(scenario),
        x,
        est_s,
        ctl_s,
        np.zeros(n_est),
        np.zeros(n_ctl),
        rec,
        np.zeros(len(kernel.ACCUMULATORS)),
    )

    step = n if chunk_seconds is None else max(every, round(chunk_seconds / ts) // every * every)
    run = Run.start(scenario, signals, rec)
    loop(0, 0, *args)  # loads the compiled code now, so that wall_time is the loop's alone
    start, done, status = time.perf_counter(), 0, 0
    while done < n and status == 0:
        first_row = -(-done // every)
        status, done = loop(done, min(done + step, n), *args)
        run.rows = -(-done // every)
        if on_chunk is not None:
            on_chunk(run, first_row, run.rows)
    # simulation.md: diverged_at = t_k + Ts for the last sample k = done − 1, t_k = k·Ts
    run.finish(
        kernel.STATUS[int(status)],
        done,
        ((done - 1) * ts + ts) if status else math.nan,
        from_accumulators(args[-1], done, ts, x),
        time.perf_counter() - start,
    )
    run.diverged_reason = kernel.REASONS[int(status)]
    return run
