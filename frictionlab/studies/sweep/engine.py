"""The one engine that runs a plan's rows: batches to an executor, outcomes back, recorded.

`compare` and `sweep` both run through `execute`. The parent compiles each distinct kernel once
(workers then load it from the disk cache), cuts the rows still to run into batches (`Batches`:
about three runs of the paper's example, as a batch's pipe costs ~1 ms and the sweep file's
rewrite ~4 ms, a run 40–70 ms), keeps a few batches per worker in flight, and as each comes back
records its outcomes (the sweep file is rewritten then, so a kill loses only the batches in
flight), emits a `point_finished` event per run and calls `on_outcome`.

The rows that may share a batch of the batched kernel (frictionlab.loop.lanes: their signals not
kept, their blocks with lane forms, the values the lanes share equal) are cut into batches of up
to SLABS × `lanes` rows of one batch key, each run by one worker through the batched kernel
(frictionlab.loop.batched), `lanes` rows in lock-step, the lanes that live on packed into fewer
slabs as others stop: the same outcomes, bit for bit, for a fraction of the CPU. The
parallelism is the batches' — one per worker process — never threads inside a batch's loop
(a time loop's samples depend on each other: threads would wait on one another at every
sample). A kernel whose blocks have no lane form runs its rows one by one, and `notify` hears
so once.
"""

from __future__ import annotations

import logging
import math
import os
import time
from collections.abc import Callable, Hashable, Iterable
from concurrent.futures.process import BrokenProcessPool

from frictionlab.base.errors import UserError
from frictionlab.base.events import emit
from frictionlab.loop import batched, kernel
from frictionlab.loop.batched import LANES, SLABS
from frictionlab.loop.simulate import kernel_key
from frictionlab.store.files import remove_stale_parts
from frictionlab.studies.sweep.executors import START_METHOD, Dask, Inline, Pool
from frictionlab.studies.sweep.plan import Plan, PlannedRow
from frictionlab.studies.sweep.store import SweepFile
from frictionlab.studies.sweep.worker import Job, warm, warm_lanes

log = logging.getLogger(__name__)

BATCH_SAMPLES = 1_000_000  # samples of loop per batch (≈ 0.25 s): IPC and the file write stay ~2 %
MAX_BATCH = 64
AHEAD = 2  # batches in flight per worker
WRITE_SHARE = 0.02  # the most of the work that rewriting the sweep file may cost
# lane-samples per batch of the batched kernel at most (≈ 20 s of CPU at ~100 ns each): what a
# kill loses per batch in flight, and how often the sweep file and the progress hear of outcomes
LANE_BATCH_SAMPLES = 200_000_000
WORKERS_PER_CPU = 4  # the bound of --workers (local processes)

OnOutcome = Callable[[PlannedRow, dict], None]


class Batches:
    """The rows still to run, cut as they are asked for (guided self-scheduling):

    - about BATCH_SAMPLES samples of loop per batch (three runs of the paper's example);
    - at least as many rows as keep the sweep file's rewrite under WRITE_SHARE of the work the
      batch carries (the file grows with the runs: 10,000 runs take ~20 ms to rewrite), from the
      last write's time and the runs' mean wall time;
    - at most a (2 × workers)-th of the rows left, so the batches shrink towards the end and
      the workers finish together."""

    def __init__(self, plan: Plan, rows: list[PlannedRow], workers: int, lanes: int = 0):
        sim = plan.base.simulation
        per_row = max(1, sim.samples * sim.steps_per_sample)  # samples of loop per row
        self.base = max(1, min(MAX_BATCH, BATCH_SAMPLES // per_row))
        self.workers, self.taken, self.lanes = max(1, workers), 0, lanes
        # the rows of a batch of lanes: SLABS slabs, fewer where that is more work than
        # LANE_BATCH_SAMPLES, never less than one slab
        self.lane_rows = max(lanes, min(SLABS * lanes, LANE_BATCH_SAMPLES // per_row))
        self.write_seconds, self.run_seconds = 0.0, 0.0
        # the rows of each batch key, in plan order, for batches of the batched kernel; the rest
        self.groups: dict[Hashable, list[PlannedRow]] = {}
        self.rows: list[PlannedRow] = []
        for row in rows:
            key = plan.batch_key(row) if lanes > 1 else None
            if key is None:
                self.rows.append(row)
            else:
                self.groups.setdefault(key, []).append(row)
        for key in [k for k, group in self.groups.items() if len(group) == 1]:
            self.rows.extend(self.groups.pop(key))  # alone: the scalar kernel
        self.rows.sort(key=lambda r: r.index)

    def size(self) -> int:
        size = self.base
        if self.write_seconds > 0 and self.run_seconds > 0:
            rows = self.write_seconds * self.workers / (WRITE_SHARE * self.run_seconds)
            size = max(size, math.ceil(rows))
        left = len(self.rows) - self.taken
        return max(1, min(size, MAX_BATCH, left // (2 * self.workers)))

    def next(self) -> tuple[list[PlannedRow], int] | None:
        """The next batch and the lanes its kernel runs in lock-step (0: one row at a time); None
        when every row is given out. A key's rows go in batches of up to SLABS × `lanes` (the
        batched kernel packs the live lanes of its slabs together as lanes stop:
        batched.run_batch) and LANE_BATCH_SAMPLES, split evenly among the workers at its end."""
        for key, group in self.groups.items():
            size = min(self.lane_rows, math.ceil(len(group) / self.workers))
            batch, self.groups[key] = group[:size], group[size:]
            if not self.groups[key]:
                del self.groups[key]
            return batch, self.lanes if len(batch) > 1 else 0
        if self.taken >= len(self.rows):
            return None
        batch = self.rows[self.taken : self.taken + self.size()]
        self.taken += len(batch)
        return batch, 0


def cpus() -> int:
    """The CPUs this process may run on (its affinity, e.g. a container's or a job's share)."""
    try:
        return len(os.sched_getaffinity(0)) or 1
    except (AttributeError, OSError):  # no sched_getaffinity off Linux
        return os.cpu_count() or 1


def load() -> float | None:
    """The 1-minute load average (runnable processes), or None where there is none."""
    try:
        return os.getloadavg()[0]
    except (AttributeError, OSError):
        return None


def default_workers(todo: int, n_cpus: int | None = None, busy: float | None = None) -> int:
    """The local workers when --workers is not given: one per CPU left idle by the load, at
    least one, no more than the runs. On a busy machine more workers than idle cores only take
    turns on the same cores, and pay for their processes (two ran slower than one at a load of
    2 on 2 CPUs): idle = CPUs − the 1-minute load average, rounded."""
    n_cpus = cpus() if n_cpus is None else n_cpus
    idle = n_cpus if busy is None else round(n_cpus - busy)
    return max(1, min(max(todo, 1), n_cpus, idle))


def workers_note(workers: int, n_cpus: int | None = None, busy: float | None = None) -> str:
    """What the default chose, for the command to say: `2 workers (2 CPUs, load 0.3)`."""
    n_cpus = cpus() if n_cpus is None else n_cpus
    seen = "" if busy is None else f", load {busy:.1f}"
    word = "worker" if workers == 1 else "workers"
    return f"{workers} {word} ({n_cpus} CPUs{seen}; --workers N to choose)"


def max_workers() -> int:
    """The most local worker processes: WORKERS_PER_CPU per CPU. A worker is a process of its
    own (~100 MB once its kernels are loaded); more of them than cores only share the cores."""
    return WORKERS_PER_CPU * cpus()


def make_executor(
    kind: str, workers: int | None, todo: int, plan: Plan, scheduler: str | None = None
):
    """The executor for `kind` ("local" or "dask"): `workers` = 1 (or a single row) runs
    here; more, a pool of at most `max_workers()` and no more than the rows (default:
    `default_workers`, the CPUs the load leaves idle; the executor's `chosen` says so)."""
    if workers is not None and workers < 1:
        raise UserError(f"--workers must be >= 1 (got {workers})")
    if workers is not None and workers > max_workers():
        raise UserError(
            f"--workers {workers:,}: at most {max_workers()} here ({WORKERS_PER_CPU} per CPU of "
            f"{cpus()}): more processes than that only share the same cores"
        )
    if kind == "dask":
        if scheduler is None:
            raise UserError("--executor dask needs --scheduler tcp://HOST:PORT")
        return Dask(scheduler)
    if kind != "local":
        raise UserError(f"--executor {kind}: expected local or dask")
    if scheduler is not None:
        raise UserError("--scheduler is for --executor dask")
    chosen = ""
    if workers is None:
        busy = load()
        n = default_workers(todo, busy=busy)
        if todo > 1:  # a single run has nothing to share out
            chosen = workers_note(n, busy=busy)
    else:
        n = min(max(todo, 1), workers)
    runner: Inline | Pool = (
        Inline() if n == 1 or todo <= 1 else Pool(n, [sc.to_dict() for sc in plan.kernels.values()])
    )
    runner.chosen = chosen
    return runner


def execute(
    plan: Plan,
    executor,
    *,
    store: SweepFile | None = None,
    skip: Iterable[int] = (),
    force_files: bool = False,
    on_outcome: OnOutcome | None = None,
    notify=None,
    lanes: int = LANES,
) -> dict[int, dict]:
    """Run the rows of `plan` not in `skip` on `executor`; return row → outcome (status,
    diverged_at, samples, wall_time, metrics). A kernel not compiled yet is compiled here first
    (`notify` hears of a compile); workers load it from the disk cache. `store` is written
    after each batch that comes back (and once before the first, so that a sweep file exists
    from the start). `lanes`: the most rows of a batch of the batched kernel (see the module
    docstring); 0 or 1 runs every row alone."""
    skip = set(skip)
    todo = [r for r in plan.rows if r.index not in skip]
    batches = Batches(plan, todo, executor.workers, lanes)
    inner = getattr(executor, "inner", executor)  # a Lasting executor: the one it keeps
    forked = isinstance(inner, Pool) and START_METHOD == "fork"
    if isinstance(inner, Inline) or forked or not _all_cached(plan):
        # a compile happens here, once, not in each worker; forked workers find the kernels
        # loaded in their memory
        warm(plan.kernels.values(), notify)
        for group in batches.groups.values():
            warm_lanes(plan.scenario(group[0]), notify)
    if lanes > 1 and todo and notify is not None:
        _say_unbatched(plan, notify)
    if store is not None:
        store.kernel = batched.provenance(lanes) if batches.groups else "scalar"
        store.write()
    ahead = AHEAD * executor.workers if executor.workers > 1 else 1
    results: dict[int, dict] = {}
    try:
        _run(plan, executor, batches, ahead, results, store, force_files, on_outcome)
    except BaseException:
        if isinstance(inner, Pool):  # its workers are gone: so must their temporary files be
            _remove_parts(todo)
        raise
    return results


def _run(plan, executor, batches, ahead, results, store, force_files, on_outcome) -> None:
    """Submit the batches, record what comes back (see `run`)."""
    with executor:
        in_flight: set = set()

        def submit() -> None:
            cut = batches.next()
            if cut is not None:
                batch, as_lanes = cut
                jobs = [_job(plan, r, force_files) for r in batch]
                in_flight.add(executor.submit(jobs, as_lanes))

        for _ in range(ahead):
            submit()
        while in_flight:
            done, in_flight = executor.wait(in_flight)
            arrived = [o for future in done for o in _result(future)]
            for o in arrived:
                results[o["row"]] = o
            if store is not None and arrived:
                start = time.perf_counter()
                store.add(arrived)
                store.write()
                batches.write_seconds = time.perf_counter() - start
                batches.run_seconds = _mean_wall_time(results)
            for o in arrived:
                row = plan.rows[o["row"]]
                _event(plan, row, o)
                if on_outcome is not None:
                    on_outcome(row, o)
            for _ in done:  # after the record: in this process, a batch runs as it is submitted
                submit()


def _remove_parts(rows: list[PlannedRow]) -> None:
    """The temporary files the stopped workers of a local pool left in the kept results' folders
    (a worker ended mid-write leaves its `.part`; its process is gone now)."""
    for folder in {r.results.parent for r in rows if r.results is not None}:
        if folder.is_dir():
            remove_stale_parts(folder)


def _mean_wall_time(results: dict[int, dict]) -> float:
    times = [o["wall_time"] for o in list(results.values())[-100:]]
    return sum(times) / len(times) if times else 0.0


def _say_unbatched(plan: Plan, notify) -> None:
    """Once per kernel whose rows run one by one for want of lane forms: why."""
    for why in sorted(set(plan.unbatched.values())):
        notify(f"points run one by one, not in batches of the batched kernel: {why}")


def _all_cached(plan: Plan) -> bool:
    """Whether every kernel of the plan is compiled on disk already (the workers then load it
    while this process goes on)."""
    return all(
        kernel.is_cached(kernel.kernel_module(kernel_key(sc))) for sc in plan.kernels.values()
    )


def _job(plan: Plan, row: PlannedRow, force: bool) -> Job:
    return (row.index, plan.row_data(row), str(row.results) if row.results else None, force)


def _result(future) -> list[dict]:
    try:
        return future.result()
    except BrokenProcessPool:
        raise UserError(
            "a worker process died (out of memory, or killed); the points finished so far are kept"
        ) from None


def _event(plan: Plan, row: PlannedRow, o: dict) -> None:
    emit(
        log,
        "point_finished",
        index=row.index,
        values=plan.labels(row.point),
        seed=row.seed,
        path=str(row.results) if row.results is not None else None,
        status=o["status"],
        diverged_at=o["diverged_at"],
        samples=o["samples"],
        metrics=o["metrics"],
        wall_time=o["wall_time"],
    )
