"""`frictionlab identify`: fit LuGre's σ0, σ1, σ2, fc, fs, vs to records of force and position, with
their uncertainty, and write them as a scenario's plant section (docs/friction.md)."""

from __future__ import annotations

import shlex
from pathlib import Path
from typing import Annotated

import typer

from frictionlab.base.formatting import number
from frictionlab.cli import options, text
from frictionlab.cli.app import command_app, user_errors
from frictionlab.store.files import check_writable, write_atomically
from frictionlab.store.force_records import load_force_record
from frictionlab.studies.identify import identify as identify_model
from frictionlab.studies.identify import plant_section, rows, section_text

app = command_app()


@app.command()
@user_errors
def identify(
    curve: Annotated[
        Path,
        typer.Argument(
            metavar="STEPS",
            help="Record of a velocity-driven run at constant velocities (CSV or results file): "
            "the Stribeck curve fc, fs, vs, sigma2.",
        ),
    ],
    presliding: Annotated[
        Path | None,
        typer.Argument(
            metavar="[PRESLIDING]",
            help="Record of a force-driven run in presliding (CSV or results file): sigma0, "
            "sigma1. Without it the plant section is the static curve (kind stribeck).",
        ),
    ] = None,
    mass: Annotated[
        float | None,
        typer.Option(
            "--mass", metavar="KG", help="The plant's mass (default: the results file's)."
        ),
    ] = None,
    out: Annotated[
        Path | None,
        typer.Option("--out", metavar="FILE.yaml", help="Write the plant section there."),
    ] = None,
    force: options.Force = False,
    trials: Annotated[
        int,
        typer.Option(
            "--trials",
            metavar="N",
            min=0,
            max=1000,
            help="Refits for the spread of each value (0: the Jacobian std alone).",
        ),
    ] = 20,
    seed: Annotated[
        int, typer.Option("--seed", metavar="N", min=0, help="Seed of the refits.")
    ] = 1,
    time_column: Annotated[
        str, typer.Option("--time-column", metavar="NAME", help="CSV: time [s].")
    ] = "time",
    force_column: Annotated[
        str, typer.Option("--force-column", metavar="NAME", help="CSV: force [N].")
    ] = "force",
    position_column: Annotated[
        str, typer.Option("--position-column", metavar="NAME", help="CSV: position [m].")
    ] = "position",
    as_json: options.Json = False,
) -> None:
    """Fit the Stribeck curve to the constant-velocity segments of STEPS and sigma0, sigma1 to
    PRESLIDING, print each value with its uncertainty, and print (or write, --out) the plant
    section of a scenario."""
    columns = {
        "time_column": time_column,
        "force_column": force_column,
        "position_column": position_column,
    }
    steps = load_force_record(curve, **columns)
    pre = load_force_record(presliding, **columns) if presliding is not None else None
    if out is not None:
        check_writable(out, force, "plant section")  # before any work
    result = identify_model(steps, pre, mass=mass, trials=trials, seed=seed)
    words = ["frictionlab", "identify", str(curve), *([str(presliding)] if presliding else [])]
    if mass is not None:
        words += ["--mass", f"{mass:g}"]
    words += ["--trials", str(trials), "--seed", str(seed)]
    yaml_text = section_text(result, shlex.join(words))
    if out is not None:

        def write(tmp: Path) -> None:
            tmp.write_text(yaml_text, encoding="utf-8")

        write_atomically(out, write, force, "plant section")
    if as_json:
        text.echo_json(
            {
                "plant": plant_section(result),
                "parameters": rows(result),
                "segments": len(result.segments),
                "notes": result.notes,
            }
        )
        return
    body = [
        [
            r["parameter"],
            number(r["value"], ".6g"),
            r["unit"],
            number(r["std"], ".3g"),
            f"[{number(r['low'], '.6g')}, {number(r['high'], '.6g')}]",
            number(r["jacobian_std"], ".3g"),
        ]
        for r in rows(result)
    ]
    typer.echo(f"{len(result.segments)} constant-velocity segments; mass {result.mass:g} kg")
    typer.echo(
        text.table(
            ["parameter", "value", "unit", "std", "95 % interval", "Jacobian std"], body, (0, 2)
        )
    )
    for f in result.fits:
        if f.method:
            typer.echo(f"spread: {f.method}")
    for note in result.notes:
        typer.echo(f"note: {note}")
    typer.echo(f"saved {out}" if out is not None else yaml_text.rstrip())
