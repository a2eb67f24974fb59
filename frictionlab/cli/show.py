"""`frictionlab show`: what a results file holds."""

from __future__ import annotations

from pathlib import Path

import typer

from frictionlab.cli import echo_json, user_errors
from frictionlab.cli.run import format_metrics


def register(app: typer.Typer) -> None:
    @app.command()
    @user_errors
    def show(
        results: Path = typer.Argument(..., metavar="RUN.h5", help="Results file."),
        as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    ):
        """Print a results file's scenario, status, metrics and signals."""
        from frictionlab.results import load_run

        run = load_run(results)
        if as_json:
            summary = run.summary()
            summary.update(
                created=run.attrs.get("created"),
                scenario=run.scenario_text,
                frictionlab_version=run.attrs.get("frictionlab_version"),
                signals={
                    k: {"shape": list(v.shape), "units": run.meta[k][0]}
                    for k, v in run.signals.items()
                },
            )
            echo_json(summary)
            return
        typer.echo(
            f"{results}  (created {run.attrs.get('created')}, frictionlab "
            f"{run.attrs.get('frictionlab_version')})"
        )
        typer.echo(format_metrics(run))
        typer.echo("signals:")
        for name, values in run.signals.items():
            units, description = run.meta[name]
            typer.echo(f"  {name:<24} {values.shape!s:<12} [{units}] {description}")
