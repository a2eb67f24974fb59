"""One run of the sampled-data loop (docs/simulation.md): scenario in, `Run` out.

Python prepares plain arrays and the compiled kernel runs the samples, in calls of at most
CALL_SAMPLES samples (the measurement noise is drawn per call, so it never takes more than 8 MB,
and a Ctrl-C is acted on between calls); the metrics are formed from accumulators that saw every
sample, not the thinned record. `simulate` keeps the whole record in memory (a `Run` with every
signal); `stream` holds one block of it at a time and hands each block over (what the results
file of `frictionlab run` is written from), so its memory does not grow with the duration.
"""

from __future__ import annotations

import hashlib
import logging
import math
import sys
import time
from collections.abc import Callable

import numpy as np

from frictionlab.base import interrupt
from frictionlab.base.errors import UserError
from frictionlab.base.events import emit, enabled
from frictionlab.loop import cache_load, kernel
from frictionlab.loop.metrics import ACCUMULATORS, from_accumulators
from frictionlab.loop.run import Run
from frictionlab.model.plant import initial_state, parameter_vector
from frictionlab.model.registry import INTEGRATORS
from frictionlab.scenario.model import Scenario

Notify = Callable[[str], None]
OnChunk = Callable[[Run, int, int], None]
OnBlock = Callable[[Run, dict[str, np.ndarray], int, int], None]
log = logging.getLogger(__name__)

CALL_SAMPLES = 1 << 20  # samples per kernel call: 8 MB of noise, ~0.2 s between Ctrl-C checks
BLOCK_BYTES = 16 << 20  # the record `stream` holds at once
BLOCK_ROWS = 60_000  # rows of a block at most (a multiple of the viewer's CHUNK_ROWS)
MAX_MEMORY_RECORD = 4 * 2**30  # the record `simulate` may hold in memory: rows × columns × 8 B


class Noise:
    """n_k ~ N(0, σ²), i.i.d., from numpy's PCG64(seed), drawn in consecutive ranges of k
    (numpy's normal draws in consecutive calls are the bits of one call); zeros if σ = 0. σ is
    noise.std, or noise.density/√Ts (frictionlab.scenario.model.Noise)."""

    def __init__(self, scenario: Scenario):
        self.std = scenario.noise.std_at(scenario.simulation.sample_time)
        self.rng = np.random.Generator(np.random.PCG64(scenario.noise.seed)) if self.std else None
        self.zeros = np.zeros(0)

    def draw(self, count: int) -> np.ndarray:
        """The noise of the next `count` samples."""
        if self.rng is not None:
            return self.rng.normal(0.0, self.std, count)
        if self.zeros.size < count:
            self.zeros = np.zeros(count)
        return self.zeros[:count]


def noise_sequence(scenario: Scenario) -> np.ndarray:
    """The whole noise sequence of a run, n_0 … n_N−1 (for tests and analysis; runs draw it per
    kernel call)."""
    return Noise(scenario).draw(scenario.simulation.samples).copy()


def kernel_key(scenario: Scenario) -> kernel.Blocks:
    """The block modules (reference, estimator, controller, integrator, friction model, the
    chains' stages), the noise's target and what the controller drives that select a kernel."""
    chains = {name: chain.modules() for name, chain in scenario.chains().items()}
    return kernel.Blocks(
        scenario.reference.module_name(),
        scenario.estimator.module_name(),
        scenario.controller.module_name(),
        INTEGRATORS.get(scenario.simulation.integrator).module_name(),
        scenario.plant.friction.module_name(),
        len(initial_state(scenario.plant)),
        noise_on=scenario.noise.on,
        drive=scenario.controller.plant_input,
        **chains,
    )


def stage_vectors(scenario: Scenario) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...]]:
    """The parameter and the initial state vectors of every stage of the scenario's chains, in the
    kernel's order (frictionlab.loop.kernel.CHAINS)."""
    stages = [s for chain in scenario.chains().values() for s in chain]
    params = tuple(np.ascontiguousarray(s.parameters(scenario), dtype=np.float64) for s in stages)
    states = tuple(np.array(s.initial_state(scenario), dtype=np.float64) for s in stages)
    return params, states


def load_kernel(scenario: Scenario, notify: Notify | None = None):
    """The compiled `simulate` for the scenario's blocks; `notify` hears of a first-time compile."""
    module = kernel.kernel_module(kernel_key(scenario))
    if notify is not None and not kernel.is_cached(module):
        notify(
            "compiling the simulation kernel (first run only) for estimator "
            f"{scenario.estimator.kind_key}, controller {scenario.controller.kind_key}, reference "
            f"{scenario.reference.kind_key}, friction {scenario.plant.friction.kind_key}, "
            f"integrator {scenario.simulation.integrator}…"
        )
    return module.simulate


def record_matrix(rows: int, width: int) -> np.ndarray:
    """An empty record of `rows` rows, column-major (each signal contiguous: written to HDF5 and
    Rerun without a copy). At least two rows are allocated: a matrix of one row is C- as well as
    F-contiguous, and numba would compile a second kernel for it."""
    return np.full((max(rows, 2), width), np.nan, order="F")


def linear_algebra(scenario: Scenario, err: ImportError) -> str:
    """The line for a kernel that did not compile for want of scipy.linalg (numba runs np.dot,
    @ and np.linalg through it: frictionlab.loop.blas_probe), or `err` itself if it is another."""
    if "linear algebra" not in str(err):
        raise err
    return (
        f"the kernel of estimator {scenario.estimator.kind_key}, controller "
        f"{scenario.controller.kind_key}, reference {scenario.reference.kind_key}: a block uses "
        f"numpy's linear algebra (np.dot, @, np.linalg), which numba needs scipy.linalg for, and "
        f"it cannot be imported here ({err})"
    )


class Loop:
    """A scenario's compiled loop and its state between calls: samples `done`, `status`, the
    accumulators, and `seconds` spent in the kernel."""

    def __init__(self, scenario: Scenario, notify: Notify | None = None):
        sim, est, ctl = scenario.simulation, scenario.estimator, scenario.controller
        self.scenario = scenario
        asked = time.perf_counter()
        self.kernel = load_kernel(scenario, notify)
        # for the kernel_ready event: whether this process compiles or loads it now, and how long
        # generating or importing its module took
        self.first_use = enabled(log) and not getattr(self.kernel, "signatures", True)
        self.from_disk = self.first_use and kernel.is_cached(sys.modules[self.kernel.__module__])
        self.loading = time.perf_counter() - asked
        self.n, self.ts, self.every = sim.samples, sim.sample_time, scenario.output.every
        self.layout = scenario.layout()
        self.x = initial_state(scenario.plant)
        self.acc = np.zeros(len(ACCUMULATORS))
        stage_p, stage_s = stage_vectors(scenario)
        self.head = (
            self.ts,
            sim.steps_per_sample,
            self.every,
            sim.divergence_limit,
            scenario.metrics.steady_after,
            parameter_vector(scenario.plant),
            scenario.reference.parameters(scenario),
            np.asarray(est.parameters(scenario), dtype=np.float64),
            np.asarray(ctl.parameters(scenario), dtype=np.float64),
            stage_p,
        )
        self.state = (
            self.x,
            np.array(est.initial_state(scenario), dtype=np.float64),
            np.array(ctl.initial_state(scenario), dtype=np.float64),
            stage_s,
            np.zeros(self.layout.estimator_width),
            np.zeros(self.layout.controller_width),
        )
        self.noise = Noise(scenario)
        self.done, self.status, self.seconds, self.loaded = 0, 0, 0.0, False

    @property
    def running(self) -> bool:
        return self.done < self.n and self.status == 0

    @property
    def rows(self) -> int:
        """Rows of the record filled so far: ⌈done / every⌉."""
        return -(-self.done // self.every)

    def run(self, stop: int, rec: np.ndarray, row0: int = 0) -> None:
        """Samples done … stop−1 (fewer if the run diverges), their kept rows r into rec[r − row0]."""
        if not self.loaded:  # load the compiled code now, so that `seconds` is the loop's alone
            started = time.perf_counter()
            warm = (0, 0, row0, *self.head, self.noise.zeros, *self.state, rec, self.acc)
            try:
                cache_load.call(self.kernel, *warm)
            except ImportError as err:  # a block's np.dot or np.linalg, without scipy.linalg
                raise UserError(linear_algebra(self.scenario, err)) from None
            self.loaded = True
            if self.first_use:  # and compiling it, or loading it from numba's cache
                seconds = self.loading + time.perf_counter() - started
                compiled = not self.from_disk
                emit(
                    log,
                    "kernel_ready",
                    kernel=self.kernel.__module__,
                    compiled=compiled,
                    seconds=seconds,
                )
        while self.done < stop and self.status == 0:
            end = min(self.done + CALL_SAMPLES, stop)
            noise = self.noise.draw(end - self.done)
            start = time.perf_counter()
            status, self.done = self.kernel(
                self.done, end, row0, *self.head, noise, *self.state, rec, self.acc
            )
            self.seconds += time.perf_counter() - start
            self.status = int(status)
            interrupt.check()  # a Ctrl-C held by a writer stops the run here

    def finish(self, run: Run) -> None:
        """Status, metrics and wall time into `run` (docs/simulation.md step 7: diverged_at =
        t_k + Ts for the last sample k = done − 1, t_k = k·Ts)."""
        done, ts = self.done, self.ts
        run.rows = self.rows
        run.finish(
            kernel.STATUS[self.status],
            done,
            diverged_at(self.status, done, ts),
            from_accumulators(self.acc, done, ts, self.x),
            self.seconds,
        )
        run.diverged_reason = kernel.REASONS[self.status]
        if enabled(log):
            emit(
                log,
                "run_finished",
                scenario=self.scenario.name,
                scenario_sha256=hashlib.sha256(run.scenario_text.encode()).hexdigest(),
                status=run.status,
                diverged_at=run.diverged_at,
                diverged_reason=run.diverged_reason or None,
                samples=run.samples,
                metrics=run.metrics,
                wall_time=run.wall_time,
            )


def diverged_at(status: int, done: int, ts: float) -> float:
    """When a run that stopped with `status` after `done` samples diverged: t_k + Ts of its last
    sample k = done − 1 (docs/simulation.md step 7); NaN for a run that did not."""
    return ((done - 1) * ts + ts) if status else math.nan


def record_bytes(scenario: Scenario) -> int:
    """The size of a run's whole record: ⌈N / every⌉ rows × columns × 8 B."""
    rows = -(-scenario.simulation.samples // scenario.output.every)
    return rows * scenario.layout().width * 8


def simulate(
    scenario: Scenario,
    *,
    notify: Notify | None = None,
    on_chunk: OnChunk | None = None,
    chunk_seconds: float | None = None,
) -> Run:
    """Simulate `scenario` and return its `Run` (status, metrics, thinned signals), the whole
    record in memory (at most MAX_MEMORY_RECORD; `stream` and frictionlab.studies.experiment.run_to_file
    have no such limit).

    `on_chunk(run, first_row, stop_row)` is called after each chunk of `chunk_seconds` of
    simulated time (all at once when None) with the rows of `run.signals` filled so far.
    """
    size = record_bytes(scenario)
    if size > MAX_MEMORY_RECORD:
        every = -(-scenario.simulation.samples * scenario.layout().width * 8 // MAX_MEMORY_RECORD)
        raise UserError(
            f"output.every: the record of {size / 2**30:.1f} GiB would not be held in memory "
            f"(at most {MAX_MEMORY_RECORD / 2**30:.0f} GiB); keep fewer rows (output.every >= "
            f"{every}), or write it to a results file as it runs "
            "(frictionlab.studies.experiment.run_to_file, `frictionlab run`)"
        )
    loop = Loop(scenario, notify)
    n, every = loop.n, loop.every
    rec = record_matrix(-(-n // every), loop.layout.width)
    run = Run.start(scenario, loop.layout, rec)
    step = (
        n if chunk_seconds is None else max(every, round(chunk_seconds / loop.ts) // every * every)
    )
    while loop.running:
        first_row = loop.rows
        loop.run(min(loop.done + step, n), rec)
        run.rows = loop.rows
        if on_chunk is not None:
            on_chunk(run, first_row, run.rows)
    loop.finish(run)
    return run


def block_rows(scenario: Scenario, chunk_seconds: float | None = None) -> int:
    """Rows of one block of `stream`: BLOCK_BYTES of the record (at most BLOCK_ROWS), or the rows
    of `chunk_seconds` of simulated time."""
    most = max(1, min(BLOCK_ROWS, BLOCK_BYTES // (8 * scenario.layout().width)))
    if chunk_seconds is not None:
        samples = round(chunk_seconds / scenario.simulation.sample_time)
        return max(1, min(most, samples // scenario.output.every))
    return most


def stream(
    scenario: Scenario,
    on_block: OnBlock,
    *,
    notify: Notify | None = None,
    rows: int | None = None,
) -> Run:
    """Simulate `scenario` holding `rows` rows of its record at a time (default `block_rows`):
    `on_block(run, signals, first_row, stop_row)` gets each block, `signals` being its rows
    [first_row, stop_row) by name (views into one buffer, valid during the call). The returned
    `Run` has the status and metrics, and no signals: the blocks had them. The results are the
    bits of `simulate`."""
    loop = Loop(scenario, notify)
    rows = min(rows or block_rows(scenario), -(-loop.n // loop.every))  # no more than the run's
    buffer = record_matrix(rows, loop.layout.width)
    run = Run.start(scenario, loop.layout, buffer)
    columns = loop.layout.columns()
    samples = rows * loop.every  # a block starts at a multiple of every: its rows are whole
    while loop.running:
        first_row = loop.rows
        loop.run(min(loop.done + samples, loop.n), buffer, first_row)
        count = loop.rows - first_row
        run.rows = loop.rows
        on_block(run, {name: buffer[:count, c] for name, c in columns.items()}, first_row, run.rows)
    loop.finish(run)
    run.signals, run._record = {}, None
    return run
