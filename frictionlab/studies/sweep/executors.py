"""Where a sweep's batches run: here, in a local pool of worker processes, or on a Dask cluster.

Each executor has `submit(batch, lanes) -> future` and `wait(futures) -> (done, pending)` (first
completed), and is a context manager that stops its workers on the way out. The batches are the
same and so is what runs them (`worker.run_batch`): only the transport differs.

- `Inline`: in this process, one batch at a time (`--workers 1`).
- `Pool`: `ProcessPoolExecutor` whose workers die with their parent and have every kernel of the
  sweep loaded before their first point (worker.init_local). On Linux they are forked from this
  process after it has compiled or loaded every kernel (the engine warms them first), so a worker
  starts in milliseconds with the compiled code in its memory and compiles nothing itself; a
  spawned worker (elsewhere: macOS's system libraries are not fork-safe) imports numba and
  frictionlab and loads the kernels from the disk cache, about 0.9 s of CPU each.
- `Lasting`: any of these kept across several plans (a tuner runs one plan per generation).
- `Dask`: an existing `distributed` scheduler (`--scheduler tcp://HOST:PORT`); the connection
  is checked, within CONNECT_SECONDS, before any work. Each Dask worker process loads a kernel
  once, before its first point of it (worker.warm, called by run_batch). A lost scheduler, or a
  cluster left without workers, ends the sweep in one line (`Dask`); the sweep file resumes.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import logging
import multiprocessing
import os
import queue
import sys
import threading
import time
from typing import Any

from frictionlab.base.errors import UserError
from frictionlab.base.formatting import clip
from frictionlab.base.jsonlog import active
from frictionlab.studies.sweep.worker import Job, init_local, run_batch

CONNECT_SECONDS = 5
CONNECT_MARGIN = 5  # seconds beyond CONNECT_SECONDS before a silent service is given up
POLL_SECONDS = 1.0  # how often a sweep waiting on Dask looks at the cluster
WORKERLESS_SECONDS = 60  # a cluster that had workers and has none this long ends the sweep
CLOSE_SECONDS = 5
START_METHOD = "fork" if sys.platform.startswith("linux") else "spawn"  # see the module docstring


class Inline:
    """Batches run in this process as they are submitted."""

    workers = 1
    chosen = ""  # what a default number of workers was chosen from (engine.make_executor)

    def __enter__(self) -> Inline:
        return self

    def __exit__(self, *exc) -> None:
        pass

    def submit(self, batch: list[Job], lanes: int = 0) -> cf.Future:
        future: cf.Future = cf.Future()
        future.set_result(run_batch(batch, lanes))
        return future

    def wait(self, futures) -> tuple[set, set]:
        return set(futures), set()

    def stop(self) -> None:
        pass


class Pool:
    """A local pool of `workers` spawned processes (see the module docstring)."""

    def __init__(self, workers: int, kernels: list[dict]):
        self.workers = workers
        self.chosen = ""
        self.pool = cf.ProcessPoolExecutor(
            max_workers=workers,
            mp_context=multiprocessing.get_context(START_METHOD),
            initializer=init_local,
            initargs=(os.getpid(), kernels, active()),  # the workers append to the same log
        )

    def __enter__(self) -> Pool:
        return self

    def __exit__(self, exc_type, *exc) -> None:
        if exc_type is None:
            self.pool.shutdown(wait=True)
        else:  # Ctrl-C or an error: the running points are not waited for
            self.stop()

    def submit(self, batch: list[Job], lanes: int = 0) -> cf.Future:
        return self.pool.submit(run_batch, batch, lanes)

    def wait(self, futures) -> tuple[set, set]:
        done, pending = cf.wait(futures, return_when=cf.FIRST_COMPLETED)
        return done, pending

    def stop(self) -> None:
        """End the workers now (they write their files atomically: a killed one leaves none)."""
        processes = list(getattr(self.pool, "_processes", {}).values())
        self.pool.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            process.terminate()
        for process in processes:
            process.join(timeout=5)


class Lasting:
    """An executor kept across several `engine.execute` calls (a tuner's generations): entering
    it starts the one inside once, leaving it normally does nothing, leaving it on an error (a
    Ctrl-C) stops it; `close()` stops it at the end."""

    def __init__(self, inner):
        self.inner, self.workers, self.entered = inner, inner.workers, False

    def __enter__(self) -> Lasting:
        if not self.entered:
            self.inner.__enter__()
            self.entered = True
        return self

    def __exit__(self, exc_type, *exc) -> None:
        if exc_type is not None and self.entered:
            self.entered = False
            self.inner.__exit__(exc_type, *exc)

    def submit(self, batch: list[Job], lanes: int = 0):
        return self.inner.submit(batch, lanes)

    def wait(self, futures) -> tuple[set, set]:
        return self.inner.wait(futures)

    def stop(self) -> None:
        self.inner.stop()

    def close(self) -> None:
        if self.entered:
            self.entered = False
            self.inner.__exit__(None, None, None)


class Dask:
    """Batches sent to the Dask scheduler at `address` (a `distributed.Client`).

    Failures of the cluster are one line each (a UserError) within a bound: a service at
    `address` that does not answer as a Dask scheduler, within CONNECT_SECONDS (+ a margin);
    a scheduler lost during the sweep, as soon as Dask cancels the batches in flight; every
    worker gone (having had some), after WORKERLESS_SECONDS without one. The sweep file then
    holds every run that came back, and resumes. distributed's own log lines and tracebacks are
    kept off stderr meanwhile (its loggers at CRITICAL until `stop`)."""

    chosen = ""  # the cluster's workers are the cluster's

    def __init__(self, address: str, timeout: float = CONNECT_SECONDS):
        try:
            import distributed  # deferred: the optional Dask extra, only for --executor dask
        except ImportError:
            raise UserError(
                "--executor dask needs the dask extra: pip install 'frictionlab[dask]'"
            ) from None
        if not address or "://" not in address:
            raise UserError(
                f"--scheduler {clip(address)!r}: expected a scheduler address, e.g. "
                "tcp://127.0.0.1:8786"
            )
        self.address, self.distributed = clip(address), distributed
        self.levels = _quiet_logs()
        try:
            self.client = _connect(distributed, address, timeout)
            self.workers = max(1, sum(w.get("nthreads", 1) for w in self._workers().values()))
        except BaseException:
            _restore_logs(self.levels)
            raise
        self.ready: queue.Queue = queue.Queue()
        self.had_workers = False
        self.workerless_since: float | None = None

    def _workers(self) -> dict[str, Any]:
        return self.client.scheduler_info(n_workers=-1).get("workers", {})

    def __enter__(self) -> Dask:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()

    def submit(self, batch: list[Job], lanes: int = 0):
        future = self.client.submit(run_batch, batch, lanes, pure=False)
        future.add_done_callback(self.ready.put)  # called in the client's thread
        return future

    def wait(self, futures) -> tuple[set, set]:
        while True:
            try:
                done = {self.ready.get(timeout=POLL_SECONDS)}
                break
            except queue.Empty:
                self._check()
        while not self.ready.empty():
            done.add(self.ready.get_nowait())
        if any(f.status == "cancelled" for f in done):  # the scheduler is gone, or forgot them
            raise UserError(
                f"--scheduler {self.address}: the Dask scheduler went away during the sweep; "
                "the runs finished until then are in the sweep file (the same command resumes)"
            )
        return done, set(futures) - done

    def _check(self) -> None:
        """Between batches: a client that lost its scheduler, or a cluster without a worker
        for WORKERLESS_SECONDS after it had some, ends the sweep (one line)."""
        if self.client.status != "running":
            raise UserError(
                f"--scheduler {self.address}: the connection to the Dask scheduler was lost "
                f"({self.client.status}); the runs finished until then are in the sweep file "
                "(the same command resumes)"
            )
        try:
            workers = len(self._workers())
        except Exception:
            return  # asked again at the next poll
        if workers:
            self.had_workers, self.workerless_since = True, None
            return
        if not self.had_workers:  # none yet (a SLURM job still queued): waited for
            return
        now = time.monotonic()
        self.workerless_since = self.workerless_since or now
        if now - self.workerless_since > WORKERLESS_SECONDS:
            raise UserError(
                f"--scheduler {self.address}: no Dask worker left for {WORKERLESS_SECONDS:g} s; "
                "the runs finished until then are in the sweep file (start workers, and the "
                "same command resumes)"
            )

    def stop(self) -> None:
        with contextlib.suppress(Exception):
            self.client.close(timeout=CLOSE_SECONDS)
        _restore_logs(self.levels)


LOGGERS = ("distributed", "tornado", "asyncio")  # what prints distributed's failures


def _quiet_logs() -> dict[str, int]:
    """distributed's (and its event loop's) loggers to CRITICAL, and those under them that
    dask's logging configuration gave a level of their own; their levels before."""
    names = [
        name
        for name in [*LOGGERS, *logging.Logger.manager.loggerDict]
        if name.split(".")[0] in LOGGERS
    ]
    levels = {}
    for name in dict.fromkeys(names):
        logger = logging.getLogger(name)
        levels[name] = logger.level
        logger.setLevel(logging.CRITICAL)
    return levels


def _restore_logs(levels: dict[str, int]) -> None:
    for name, level in levels.items():
        logging.getLogger(name).setLevel(level)


def _connect(distributed, address: str, timeout: float):
    """A `distributed.Client` of the scheduler at `address`, made within `timeout` (+ a margin:
    a service that accepts the connection and never answers would hold the client for ever).
    Whatever fails is one line: the service is not a Dask scheduler."""
    made: list = []
    failed: list[BaseException] = []

    def connect() -> None:
        try:
            made.append(distributed.Client(address, timeout=timeout, set_as_default=False))
        except BaseException as err:  # a MemoryError too: a frame length read from garbage
            failed.append(err)

    thread = threading.Thread(target=connect, name="frictionlab-dask-connect", daemon=True)
    thread.start()
    thread.join(timeout + CONNECT_MARGIN)
    where = f"--scheduler {clip(address)}: no Dask scheduler answers there within {timeout:g} s"
    if thread.is_alive():
        raise UserError(
            f"--scheduler {clip(address)}: no Dask scheduler answers there within "
            f"{timeout + CONNECT_MARGIN:g} s (it accepts connections but does not answer as one)"
        )
    if failed:
        err = failed[0]
        if isinstance(err, KeyboardInterrupt):
            raise err
        if isinstance(err, MemoryError):  # a message length read from another protocol's bytes
            raise UserError(f"{where} (it does not speak Dask's protocol)")
        text = str(err).splitlines()[0] if str(err) else ""
        raise UserError(f"{where} ({err.__class__.__name__}: {clip(text, 200)})")
    return made[0]
