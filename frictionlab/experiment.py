"""One run from end to end: outputs checked first, the simulation (streamed to Rerun when asked),
the results file saved. What `frictionlab run` does, for a notebook as well."""

from __future__ import annotations

from pathlib import Path

from frictionlab.files import check_writable
from frictionlab.results import default_path, save_run
from frictionlab.run import Run
from frictionlab.scenario import Scenario
from frictionlab.simulate import Notify, OnChunk, simulate


def run_to_file(
    scenario: Scenario,
    path: str | Path | None = None,
    *,
    force: bool = False,
    notify: Notify | None = None,
    spawn: bool = False,
    connect: str | None = None,
    rrd: str | Path | None = None,
    on_chunk: OnChunk | None = None,
    chunk_seconds: float | None = None,
) -> Run:
    """Simulate `scenario` and save its results file at `path` (default
    `runs/<name>-<time>.h5`); an existing file is replaced only with `force`.

    With a viewer (`spawn` one, or `connect` to a running one) the run is streamed to it live, a
    chunk at a time; with `rrd` it is also saved as a Rerun recording. Every output is checked
    before anything runs. A failure or a Ctrl-C leaves no recording; a viewer that goes away costs
    nothing but the viewer (the results file is saved). `notify` hears of a first-time compile and
    of a lost viewer. Without a viewer, `on_chunk` and `chunk_seconds` go to `simulate` (a
    progress bar)."""
    path = Path(path) if path is not None else default_path(scenario.name)
    check_writable(path, force)
    if not (spawn or connect is not None or rrd is not None):
        run = simulate(scenario, notify=notify, on_chunk=on_chunk, chunk_seconds=chunk_seconds)
        save_run(run, path, force=force)
        return run
    from frictionlab.viewer import Live  # rerun is imported only here

    live = Live(  # checks the viewer and the recording's file before anything runs
        scenario, spawn=spawn, connect=connect, rrd=rrd, force=force, notify=notify, keep=[path]
    )
    try:
        run = simulate(
            scenario, notify=notify, on_chunk=live.on_chunk, chunk_seconds=live.chunk_seconds
        )
        live.send_rest(run)  # rerun encodes the rows while the results file is written
    except BaseException:  # Ctrl-C, or a failing kernel: no recording is left behind
        live.abort()
        raise
    try:
        save_run(run, path, force=force)
    finally:  # the recording is complete either way
        live.finish(run)
    return run


def estimate_to_file(
    source,
    variants,
    path: str | Path | None = None,
    *,
    skip: float | None = None,
    max_lag: float | None = None,
    force: bool = False,
    notify: Notify | None = None,
    spawn: bool = False,
    connect: str | None = None,
    rrd: str | Path | None = None,
):
    """Run the estimator `variants` open loop on `source` (frictionlab.sources), save the estimate
    file at `path` (default `runs/estimate-<source>-<time>.h5`) and, when asked, show it in Rerun
    (`spawn`, `connect`, `rrd`). Every output is checked before anything runs."""
    from frictionlab.estimate import estimate
    from frictionlab.estimate_file import save_estimation
    from frictionlab.variants import parse_variants

    variants = parse_variants(list(variants))
    path = Path(path) if path is not None else default_path(f"estimate-{source.name}")
    check_writable(path, force)
    viewing = spawn or connect is not None or rrd is not None
    if viewing:
        from frictionlab.viewer import check

        check(spawn, connect, rrd, force, keep=[path])
    result = estimate(source, variants, skip=skip, max_lag=max_lag)
    save_estimation(result, path, force=force)
    if viewing:
        from frictionlab.viewer import show_estimation

        show_estimation(result, spawn=spawn, connect=connect, rrd=rrd, force=force, notify=notify)
    return result
