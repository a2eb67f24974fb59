"""A sweep from end to end: plan, sweep file (new or resumed), executor, engine. What `frictionlab
sweep` does, for a notebook as well:

    sc = frictionlab.load_scenario("configs/paper-noisy.yaml")
    result = frictionlab.run_sweep(sc, ["estimator.k=1,10,100", "estimator.gamma=log:10:1e4:4"],
                                   out="runs/kg.h5")
    result.table, result.to_xarray()
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

from frictionlab.loop.batched import LANES
from frictionlab.scenario.model import Scenario
from frictionlab.store.files import check_writable, stamped_path
from frictionlab.studies.sweep.engine import OnOutcome, execute, make_executor
from frictionlab.studies.sweep.grid import Axis, parse_grid
from frictionlab.studies.sweep.load import Sweep, load_sweep
from frictionlab.studies.sweep.plan import Plan, build
from frictionlab.studies.sweep.store import SweepFile


class SweepInterrupted(KeyboardInterrupt):
    """A Ctrl-C during a sweep, after the sweep file was written: how far it got."""

    def __init__(self, path: Path, done: int, planned: int):
        super().__init__(f"{done} of {planned} runs done in {path}")
        self.path, self.done, self.planned = path, done, planned


def default_path(name: str, folder: str | Path = "runs") -> Path:
    """runs/sweep-<name>-<YYYYMMDD-HHMMSS>.h5, never taken."""
    return stamped_path(f"sweep-{name}", folder)


def run_sweep(
    scenario: Scenario,
    grids: Sequence[str | Axis],
    *,
    zip_: bool = False,
    seeds: int = 1,
    out: str | Path | None = None,
    keep: str | Path | None = None,
    workers: int | None = None,
    executor: str = "local",
    scheduler: str | None = None,
    force: bool = False,
    perturb: float | None = None,
    notify=None,
    on_start: Callable[[Plan, int, int], None] | None = None,
    on_outcome: OnOutcome | None = None,
    command: str = "",
    lanes: int = LANES,
) -> Sweep:
    """Run `scenario` at every point of `grids` (`PATH=VALUES` strings or Axes; their product,
    or paired with `zip_`) and seed; record every run in the sweep file `out` (default
    `default_path`) as it finishes; return the file read back (`load_sweep`).

    An existing `out` of this same sweep is resumed (its finished runs are skipped), and one of a
    smaller grid of the same axes (values or seeds added) is extended: its runs are kept and only
    the new points run. One of another scenario or axes, or holding runs this grid leaves out, is
    refused unless `force`, which starts over. `keep`: a folder for one results
    file per run. `on_start(plan, done, diverged)` is called once the plan is checked (`done`: runs
    already in the file, `diverged`: how many of them diverged), `on_outcome(row, outcome)` as each
    run finishes. A Ctrl-C raises SweepInterrupted once the file holds every run finished before
    it. `perturb`: REL of --perturb (the axis `perturb`: each point as it is and with its
    real-valued grid values × (1 ± REL)). `lanes`: the most points of a batch of the batched
    kernel (frictionlab.studies.sweep.engine); 0 runs every point alone."""
    axes = [g if isinstance(g, Axis) else parse_grid(g) for g in grids]
    plan = build(scenario, axes, zip_=zip_, seeds=seeds, keep=keep, perturb=perturb)
    path = Path(out) if out is not None else default_path(scenario.name)
    store = SweepFile.open(path, plan, force, command)  # claimed until the end: one writer
    try:
        done = set(store.outcomes)
        replace = force or store.resumed  # a resumed sweep's own unfinished files may be replaced
        for row in plan.rows:
            if row.results is not None and row.index not in done:
                check_writable(row.results, replace)
        runner = make_executor(executor, workers, len(plan.rows) - len(done), plan, scheduler)
        if notify is not None and store.extended is not None:
            again = (
                f", {store.rerun} run again (their kept files' names change)" if store.rerun else ""
            )
            notify(
                f"extending {path}: its {store.extended} runs kept in the larger grid{again}; "
                f"{len(plan.rows) - len(done)} of {len(plan.rows)} to run"
            )
        if notify is not None and runner.chosen:
            notify(f"running on {runner.chosen}")
        if on_start is not None:
            diverged = sum(store.outcomes[i]["status"] == "diverged" for i in done)
            on_start(plan, len(done), diverged)
        try:
            execute(
                plan,
                runner,
                store=store,
                skip=done,
                force_files=replace,
                on_outcome=on_outcome,
                notify=notify,
                lanes=lanes,
            )
        except KeyboardInterrupt:
            raise SweepInterrupted(path, len(store.outcomes), len(plan.rows)) from None
        return load_sweep(path)
    finally:
        store.close()
