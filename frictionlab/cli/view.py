"""`frictionlab view`: saved runs in the Rerun viewer, overlaid, or in one .rrd recording."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from frictionlab.cli import options
from frictionlab.cli.app import app, err, user_errors
from frictionlab.errors import UserError


@app.command()
@user_errors
def view(
    results: Annotated[
        list[Path],
        typer.Argument(
            metavar="RUN.h5...",
            help="Results files (or one estimate file of `frictionlab estimate`).",
        ),
    ],
    rrd: options.Rrd = None,
    rerun: Annotated[
        bool, typer.Option("--rerun", help="Also open a viewer when --rrd is given.")
    ] = False,
    rerun_connect: options.RerunConnect = None,
    force: options.Force = False,
) -> None:
    """Open results files overlaid in a Rerun viewer it spawns (or write them with --rrd); or one
    file of `frictionlab estimate`."""
    from frictionlab.estimate_file import FORMAT as ESTIMATE_FORMAT
    from frictionlab.estimate_file import load_estimation
    from frictionlab.hdf5 import file_format
    from frictionlab.results import load_run
    from frictionlab.viewer import check, show_estimation, show_runs

    spawn = rerun or (rrd is None and rerun_connect is None)
    check(spawn, rerun_connect, rrd, force, keep=results, runs=len(results))  # before reading
    estimates = [path for path in results if file_format(path) == ESTIMATE_FORMAT]
    if estimates:
        if len(results) > 1:
            raise UserError(f"{estimates[0]}: an estimate file is viewed alone, not with others")
        result = load_estimation(estimates[0])
        show_estimation(
            result, spawn=spawn, connect=rerun_connect, rrd=rrd, force=force, notify=err
        )
        typer.echo(f"{estimates[0]}: estimate of {result.source.name} → /estimate/*")
    else:
        runs = [load_run(path) for path in results]
        names = show_runs(
            runs, spawn=spawn, connect=rerun_connect, rrd=rrd, force=force, notify=err
        )
        for path, (label, slug) in zip(results, names):
            typer.echo(f"{path}: {label} → /runs/{slug}")
    if rrd is not None:
        typer.echo(f"saved {rrd}")
