"""`frictionlab validate`: check a scenario without running it."""

from __future__ import annotations

from pathlib import Path

import typer

from frictionlab.cli import user_errors
from frictionlab.cli.run import SET_HELP


def register(app: typer.Typer) -> None:
    @app.command()
    @user_errors
    def validate(
        scenario: Path = typer.Argument(..., help="Scenario YAML file."),
        set_: list[str] | None = typer.Option(None, "--set", help=SET_HELP),
    ):
        """Validate SCENARIO (and overrides); print what it would run."""
        from frictionlab.config import load_scenario

        sc = load_scenario(scenario, set_ or [])
        sim = sc.simulation
        typer.echo(
            f"{scenario}: ok: {sc.name}: estimator {sc.estimator.kind_key}, controller "
            f"{sc.controller.kind_key}, {sim.integrator} x{sim.substeps}, "
            f"{sim.samples} samples of {sim.sample_time:g} s, noise std {sc.noise.std:g} m"
        )
