"""What runs in a worker: a batch of points in, their outcomes out; and a worker's life.

A point arrives as plain scenario data (a dict), is validated as any scenario is, simulated, and
its results file saved when one is asked for. Each process compiles or loads every kernel once,
before its first point (`warm`), so that a point costs what a run costs. A batch sent as lanes
runs its points that share a batch key (frictionlab.loop.lanes: metrics only, the same kernel and
shared values) together, through the batched kernel (frictionlab.loop.batched): the same
outcomes, bit for bit, for less CPU; the others of it, and every point of a batch that is not,
run one by one.

A local worker must not outlive the process that started it (`init_local`): on Linux the kernel
kills it when its parent dies (prctl PR_SET_PDEATHSIG), a watchdog thread that sees the parent
gone exits it otherwise (other systems, or a parent that died before prctl was called), and no
results file is started once the parent is gone. Its stdout and stderr go to /dev/null, so that
it never holds the pipes of a caller waiting on the parent's output; errors travel back with the
results. It ignores Ctrl-C, which the parent handles.
"""

from __future__ import annotations

import ctypes
import logging
import os
import signal
import sys
import threading
import time
from collections.abc import Iterable
from typing import Any

from frictionlab.base.events import quiet
from frictionlab.base.jsonlog import start
from frictionlab.loop import batched
from frictionlab.loop.kernel import Blocks
from frictionlab.loop.lanes import batch_key, lanes_key
from frictionlab.loop.simulate import kernel_key, simulate, stream
from frictionlab.scenario.loading import validate
from frictionlab.studies.experiment import run_to_file

Job = tuple[int, dict, str | None, bool]  # row, scenario data, results path, replace it
PR_SET_PDEATHSIG = 1
WATCH_SECONDS = 0.2

_warm: set[Blocks] = set()  # kernels loaded in this process
_warm_lanes: set = set()  # batched kernels (loop.lanes.Lanes) loaded in this process
_parent: int | None = None  # the parent's pid in a local worker (None: any other process)


def warm(scenarios: Iterable, notify=None) -> None:
    """Compile (or load) each distinct kernel of `scenarios` once in this process, by simulating
    one sample of it; `notify` hears of each compile, and how many kernels there are."""
    todo: dict[Blocks, Any] = {}
    for sc in scenarios:
        todo.setdefault(kernel_key(sc), sc)
    for i, (key, sc) in enumerate(todo.items(), 1):
        if key in _warm:
            continue
        sim = sc.simulation.model_copy(update={"duration": sc.simulation.sample_time})
        told = None if notify is None else _counting(notify, i, len(todo))
        with quiet(logging.getLogger("frictionlab.loop.simulate"), "run_finished"):  # not a result
            simulate(sc.model_copy(update={"simulation": sim}), notify=told)
        _warm.add(key)


def _counting(notify, i: int, n: int):
    """`notify` with "(kernel i of n)" after each message, where there is more than one."""
    if n == 1:
        return notify
    return lambda message: notify(f"{message} (kernel {i} of {n})")


def parent_alive() -> bool:
    """False in a local worker whose parent is gone (it has been re-parented)."""
    return _parent is None or os.getppid() == _parent


def run_batch(jobs: list[Job], lanes: int = 0) -> list[dict]:
    """Simulate each job's scenario (saving its results file when it has a path); return one
    outcome per job: row, status, diverged_at, samples, wall_time, metrics. With `lanes` (> 0),
    the jobs that share a batch key run as lanes of the batched kernel, `lanes` in lock-step
    (see the module docstring)."""
    if not parent_alive():
        os._exit(1)
    scenarios = [validate(data, f"row {row}") for row, data, _, _ in jobs]
    outcomes: dict[int, dict] = {}
    groups: dict[tuple, list[int]] = {}
    if lanes:
        for i, ((_, _, path, _), sc) in enumerate(zip(jobs, scenarios)):
            key = batch_key(sc) if path is None else None
            if key is not None:
                groups.setdefault(key, []).append(i)
    for members in groups.values():
        if len(members) > 1:
            warm_lanes(scenarios[members[0]])
            lanes_run = batched.run_batch([scenarios[i] for i in members], lanes)
            for i, lane in zip(members, lanes_run):
                outcomes[i] = _outcome(jobs[i][0], lane)
    for i, ((row, _, path, force), sc) in enumerate(zip(jobs, scenarios)):
        if i in outcomes:
            continue
        if not parent_alive():
            os._exit(1)
        warm([sc])
        if path is None:  # the metrics only: the record is not kept, a block at a time is held
            run = stream(sc, _drop)
        else:  # the record streamed to its results file, as `frictionlab run` writes it; a
            # parent gone by the end of any block gets no file (and PDEATHSIG kills at once)
            run = run_to_file(sc, path, force=force, on_chunk=_orphan_exits)
        outcomes[i] = _outcome(row, run)
    return [outcomes[i] for i in range(len(jobs))]


def _outcome(row: int, run) -> dict:
    """What the engine records of a run (a `Run`, or a lane's `batched.LaneRun`)."""
    return {
        "row": row,
        "status": run.status,
        "diverged_at": float(run.diverged_at),
        "samples": int(run.samples),
        "wall_time": float(run.wall_time),
        "metrics": {k: float(v) for k, v in run.metrics.items()},
    }


def warm_lanes(scenario, notify=None) -> None:
    """Compile (or load) the batched kernel of `scenario`'s points once in this process, by a
    batch of two lanes of one sample; `notify` hears of a compile."""
    key = lanes_key(scenario)
    if key in _warm_lanes:
        return
    if notify is not None and not batched.is_cached(key):
        notify(
            f"compiling the batched kernel (first run only) for estimator "
            f"{scenario.estimator.kind_key}, controller {scenario.controller.kind_key}…"
        )
    sim = scenario.simulation.model_copy(update={"duration": scenario.simulation.sample_time})
    one = scenario.model_copy(update={"simulation": sim})
    batched.run_batch([one, one])
    _warm_lanes.add(key)


def _drop(run, signals, first: int, stop: int) -> None:
    """A block of a run whose signals are not kept."""


def _orphan_exits(run, first: int, stop: int) -> None:
    """After each block of a kept run: a worker whose parent is gone writes nothing more."""
    if not parent_alive():
        os._exit(1)


def _die_with_parent(parent: int) -> None:
    global _parent
    _parent = parent
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # no prctl here: the watchdog alone
            pass
    if not parent_alive():  # died before prctl: nobody would tell us
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(WATCH_SECONDS)
            if not parent_alive():
                os._exit(1)

    threading.Thread(target=watch, name="parent-watchdog", daemon=True).start()


def _quiet() -> None:
    """stdout and stderr to /dev/null (at the file descriptors: numba's and C's output too), as
    new file objects: a forked worker must not share the parent's, whose locks another thread
    (a progress bar's) may have held at the fork."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    for fd in (1, 2):
        os.dup2(devnull, fd)
    os.close(devnull)
    sys.stdout = open(os.devnull, "w", encoding="utf-8")  # noqa: SIM115  (the process's own)
    sys.stderr = open(os.devnull, "w", encoding="utf-8")  # noqa: SIM115


def init_local(parent: int, kernels: list[dict], log: str | None = None) -> None:
    """The initializer of a local worker process (see the module docstring), which then loads
    every kernel of the sweep; with `log`, its events are appended to the parent's JSON-lines
    log (frictionlab.base.jsonlog)."""
    _die_with_parent(parent)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _quiet()
    if log is not None:
        start(log)
    warm(validate(data, "kernel") for data in kernels)
