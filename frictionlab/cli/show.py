"""`frictionlab show`: what a results file holds."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from frictionlab.cli import options, text
from frictionlab.cli.app import app, user_errors


@app.command()
@user_errors
def show(
    results: Annotated[
        Path, typer.Argument(metavar="RUN.h5", help="Results file (or a sweep file).")
    ],
    as_json: options.Json = False,
) -> None:
    """Print a results file's status, metrics and signals (a sweep file's table per point)."""
    from frictionlab.hdf5 import file_format
    from frictionlab.results import load_run
    from frictionlab.sweep.store import FORMAT as SWEEP_FORMAT

    if file_format(results) == SWEEP_FORMAT:
        from frictionlab.cli.sweep import show_sweep

        show_sweep(results, as_json)
        return

    run = load_run(results)
    if as_json:
        summary = run.summary()
        summary.update(
            created=run.attrs.get("created"),
            scenario=run.scenario_text,
            frictionlab_version=run.attrs.get("frictionlab_version"),
            signals={
                k: {"shape": list(v.shape), "units": run.meta[k][0]} for k, v in run.signals.items()
            },
        )
        text.echo_json(summary)
        return
    typer.echo(
        f"{results}  (created {run.attrs.get('created')}, frictionlab "
        f"{run.attrs.get('frictionlab_version')})"
    )
    typer.echo(text.metrics(run))
    typer.echo("signals:")
    for name, values in run.signals.items():
        units, description = run.meta[name]
        typer.echo(f"  {name:<24} {values.shape!s:<12} [{units}] {description}")
