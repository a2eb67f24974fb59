"""`frictionlab sweep`: one scenario over grids of values (and seeds), one sweep file, one table."""

from __future__ import annotations

import contextlib
import math
import shlex
from pathlib import Path
from typing import Annotated

import typer

from frictionlab.base.errors import UserError
from frictionlab.base.formatting import jsonable, mean_std, sample_time
from frictionlab.cli import options, text
from frictionlab.cli.app import command_app, err, user_errors
from frictionlab.cli.progress import Bar, wanted
from frictionlab.loop.batched import LANES, SLABS
from frictionlab.loop.metrics import UNITS
from frictionlab.store.scenarios import load_scenario
from frictionlab.studies.conditioning import conditioning
from frictionlab.studies.sweep import load_sweep
from frictionlab.studies.sweep.grid import PERTURB
from frictionlab.studies.sweep.run import SweepInterrupted, default_path, run_sweep

COLUMNS = ("rms_error", "rms_error_steady", "rms_velocity_error", "control_variation")

Grid = Annotated[
    list[str] | None,
    typer.Option(
        "--grid",
        "-g",
        metavar="PATH=VALUES",
        help="An axis: PATH=1,10,100 | PATH=lin:START:STOP:NUM | PATH=log:START:STOP:NUM | "
        "estimator=KIND[:k=v,…],… (repeatable; the product of the axes, or --zip).",
        show_default=False,
    ),
]


def resume_command(
    scenario: Path,
    assignments: list[str],
    grids: list[str],
    zip_: bool,
    seeds: int,
    workers: int | None,
    out: Path,
    keep: Path | None,
    executor: str,
    scheduler: str | None,
    perturb: float | None = None,
) -> str:
    """The command that runs (or resumes) this sweep into `out` (never with --force)."""
    args = ["frictionlab", "sweep", str(scenario)]
    args += [f"--set={a}" for a in assignments] + [f"--grid={g}" for g in grids]
    if zip_:
        args.append("--zip")
    if seeds != 1:
        args.append(f"--seeds={seeds}")
    if perturb is not None:
        args.append(f"--perturb={perturb!r}")
    if workers is not None:
        args.append(f"--workers={workers}")
    if keep is not None:
        args.append(f"--keep-signals={keep}")
    if executor != "local":
        args += [f"--executor={executor}", f"--scheduler={scheduler}"]
    return shlex.join([*args, f"--out={out}"])


app = command_app()


@app.command()
@user_errors
def sweep(
    scenario: Annotated[Path, typer.Argument(metavar="SCENARIO", help="Scenario YAML file.")],
    overrides: options.Overrides = None,
    grid: Grid = None,
    zip_: Annotated[
        bool,
        typer.Option(
            "--zip",
            help="Pair the grids' i-th values (equal lengths) instead of taking their product.",
        ),
    ] = False,
    seeds: Annotated[
        int,
        typer.Option(
            "--seeds",
            metavar="N",
            help="Noisy points: run the noise seeds seed … "
            "seed+N−1; aggregates are mean ± std. Noise-free points run once.",
        ),
    ] = 1,
    perturb: Annotated[
        float | None,
        typer.Option(
            "--perturb",
            metavar="REL",
            help="Run every point also with its real-valued grid values × (1 + REL) and "
            "× (1 − REL): the axis `perturb` (0, REL, −REL). A result that changes under such "
            "roundoff-level copies (REL = 1e-12) is chance, not a property of the point.",
        ),
    ] = None,
    set_: options.Set = None,
    workers: options.Workers = None,
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            metavar="FILE.h5",
            help="The sweep file (default: runs/sweep-<name>-<time>.h5). An existing one "
            "of the same sweep is resumed.",
        ),
    ] = None,
    keep_signals: Annotated[
        Path | None,
        typer.Option("--keep-signals", metavar="DIR", help="Keep one results file per run in DIR."),
    ] = None,
    executor: options.Executor = "local",
    scheduler: options.Scheduler = None,
    lanes: Annotated[
        int,
        typer.Option(
            "--lanes",
            metavar="N",
            help=f"Points the batched kernel runs in lock-step (default {LANES}; 0: one at a "
            f"time); a worker's batch is up to {SLABS} times as many. The same results, for less "
            "CPU.",
        ),
    ] = LANES,
    as_json: options.Json = False,
    force: options.Force = False,
    quiet: options.Quiet = False,
) -> None:
    """Run SCENARIO at every point of the --grid axes (and seed); record every run in one sweep
    file as it finishes, and print a table per point."""
    if lanes < 0:
        raise UserError(f"--lanes must be >= 0 (got {lanes})")
    out = options.hdf5_out(out, "sweep")
    new_folder = options.missing(out.parent if out is not None else None)
    assignments = options.overrides(overrides, set_)
    sc = load_scenario(scenario, assignments)
    path = out if out is not None else default_path(sc.name)
    command = resume_command(
        scenario,
        assignments,
        grid or [],
        zip_,
        seeds,
        workers,
        path,
        keep_signals,
        executor,
        scheduler,
        perturb,
    )
    chatty = not (as_json or quiet)
    bars: list[Bar] = []
    with contextlib.ExitStack() as shown:  # the bar, from the plan's size to the end

        def on_start(plan, done: int, diverged: int) -> None:
            if chatty and done:
                err(f"resuming {path}: {done} of {len(plan.rows)} runs done ({diverged} diverged)")
            if chatty and plan.seeds > 1:
                once = len({r.point for r in plan.rows if r.seed is None})
                if once:
                    err(
                        f"note: {once} of {len(plan.combos)} points are noise-free (noise.std = "
                        f"0) and run once; --seeds {plan.seeds} would repeat identical runs"
                    )
            bar = Bar(
                len(plan.rows),
                done=done,
                diverged=diverged,
                enabled=wanted(quiet, as_json),
                description="sweep",
            )
            bars.append(shown.enter_context(bar))

        def on_outcome(row, outcome: dict) -> None:
            bars[0].advance(diverged=outcome["status"] == "diverged")

        try:
            result = run_sweep(
                sc,
                grid or [],
                zip_=zip_,
                seeds=seeds,
                out=path,
                keep=keep_signals,
                workers=workers,
                executor=executor,
                scheduler=scheduler,
                force=force,
                perturb=perturb,
                notify=None if quiet else err,
                on_start=on_start,
                on_outcome=on_outcome,
                command=command,
                lanes=lanes,
            )
        except SweepInterrupted as stop:
            shown.close()  # the bar off the terminal before the lines
            err(f"interrupted: {stop.done} of {stop.planned} runs done, saved in {stop.path}")
            err(f"resume with: {command}")
            raise typer.Exit(130) from None
    options.say_created(new_folder, not chatty)
    print_sweep(result, as_json, quiet)
    if chatty:
        typer.echo(f"saved {result.path} ({result.rows_done} runs)")


def summary(result) -> dict:
    """A sweep as JSON-able data: the file, the axes, the table (one object per run) and the
    aggregates (one per point)."""
    table = result.table.reset_index()
    rows = [
        {k: (None if _na(v) else _plain(v)) for k, v in record.items()}
        for record in table.to_dict("records")
    ]
    for row in rows:  # a time of a sample, as the sample time reads (base.formatting)
        at = row.get("diverged_at")
        if isinstance(at, float):
            row["diverged_at"] = sample_time(at)
    aggregates = [
        {k: _plain(v) for k, v in record.items()}
        for record in result.aggregates.reset_index().to_dict("records")
    ]
    return jsonable(
        {
            "file": str(result.path),
            "scenario": result.attrs.get("scenario"),
            "axes": [
                {"path": a.path, "scale": a.scale, "values": list(a.values)} for a in result.axes
            ],
            "zip": result.zip,
            "seeds": result.seeds,
            "rows_planned": result.rows_planned,
            "rows_done": result.rows_done,
            "table": rows,
            "aggregates": aggregates,
        }
    )


def _na(v) -> bool:
    import pandas as pd  # deferred: pandas (0.35 s) only once a table is printed

    return v is None or (not isinstance(v, str) and bool(pd.isna(v)))


def _plain(v):
    return v.item() if hasattr(v, "item") else v


def table(result) -> str:
    """One line per point: its values, status, diverged_at and the COLUMNS (mean ± std over its
    seeds, by the rules of frictionlab.studies.sweep.aggregate)."""
    agg = result.aggregates
    axes = [a.path for a in result.axes]
    head = [*axes, "status", "diverged_at [s]"] + [f"{c} [{UNITS[c]}]" for c in COLUMNS]
    body = []
    for _, point in agg.iterrows():
        cells = [_label(point[a]) for a in axes]
        cells += [
            str(point["status"]),
            mean_std(point["diverged_at.mean"], point["diverged_at.std"]),
        ]
        cells += [mean_std(point[f"{c}.mean"], point[f"{c}.std"]) for c in COLUMNS]
        body.append(cells)
    left = tuple(i for i, a in enumerate(result.axes) if not _numeric(a)) + (len(axes),)
    return text.table(head, body, left=left)


def _numeric(axis) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in axis.values)


def _label(v) -> str:
    if isinstance(v, float):
        return f"{v:g}"
    return str(v)


def print_sweep(result, as_json: bool = False, quiet: bool = False) -> None:
    """What `sweep` and `show SWEEP.h5` print: the table per point, or --json."""
    if as_json:
        text.echo_json(summary(result))
        return
    if not quiet:
        name = next(iter(result.scenario_text.splitlines()), "").removeprefix("name: ")
        axes = " × ".join(f"{a.path} ({len(a.values)})" for a in result.axes)
        typer.echo(
            f"{name}: sweep of {axes}{' (zipped)' if result.zip else ''}, "
            f"{result.rows_done} of {result.rows_planned} runs done"
        )
        if result.seeds > 1:
            typer.echo("mean ± std (ddof 1) over the seeds that did not diverge")
    typer.echo(table(result))
    if not quiet and any(a.path == PERTURB for a in result.axes):
        typer.echo(fragile_line(result))


def fragile_line(result, metric: str = "rms_error_steady") -> str:
    """The points whose printed `metric` or status changes under --perturb's copies."""
    found = conditioning(result, metric)
    fragile = [c for c in found if c.fragile]
    head = (
        f"fragile under --perturb: {len(fragile)} of {len(found)} points (their {metric} to 3 "
        "digits, or their status, changes in a copy)"
    )
    if not fragile:
        return head
    listed = "; ".join(
        ", ".join(f"{k}={_label(v)}" for k, v in c.values.items())
        + (f" (spread {100 * c.spread:.2g} %)" if math.isfinite(c.spread) else "")
        for c in fragile
    )
    return f"{head}: {listed}"


def show_sweep(path: Path, as_json: bool) -> None:
    """`frictionlab show SWEEP.h5`."""
    result = load_sweep(path)
    if not as_json:
        typer.echo(
            f"{path}  (created {result.attrs.get('created')}, frictionlab "
            f"{result.attrs.get('frictionlab_version')})"
        )
        if result.attrs.get("command"):
            typer.echo(f"command: {result.attrs['command']}")
    print_sweep(result, as_json)
