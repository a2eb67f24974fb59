"""One run of the sampled-data loop (docs/simulation.md): scenario in, `Run` out.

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
from frictionlab.metrics import ACCUMULATORS, from_accumulators
from frictionlab.plant import parameter_vector
from frictionlab.registry import INTEGRATORS
from frictionlab.run import Run
from frictionlab.scenario import Scenario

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
        notify(
            "compiling the simulation kernel (first run only) for estimator "
            f"{scenario.estimator.kind_key}, controller {scenario.controller.kind_key}, reference "
            f"{scenario.reference.kind_key}, integrator {scenario.simulation.integrator}…"
        )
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

    layout = scenario.layout()
    # column-major: each signal is contiguous (written to HDF5 and Rerun without a copy)
    rec = np.full((-(-n // every), layout.width), np.nan, order="F")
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
        np.zeros(layout.estimator_width),
        np.zeros(layout.controller_width),
        rec,
        np.zeros(len(ACCUMULATORS)),
    )

    step = n if chunk_seconds is None else max(every, round(chunk_seconds / ts) // every * every)
    run = Run.start(scenario, layout, rec)
    loop(0, 0, *args)  # loads the compiled code now, so that wall_time is the loop's alone
    start, done, status = time.perf_counter(), 0, 0
    while done < n and status == 0:
        first_row = -(-done // every)
        status, done = loop(done, min(done + step, n), *args)
        run.rows = -(-done // every)
        if on_chunk is not None:
            on_chunk(run, first_row, run.rows)
    # docs/simulation.md step 7: diverged_at = t_k + Ts for the last sample k = done − 1, t_k = k·Ts
    run.finish(
        kernel.STATUS[int(status)],
        done,
        ((done - 1) * ts + ts) if status else math.nan,
        from_accumulators(args[-1], done, ts, x),
        time.perf_counter() - start,
    )
    run.diverged_reason = kernel.REASONS[int(status)]
    return run
