"""`frictionlab estimate`: estimators open loop on a position record; errors, lag, one HDF5 file."""

from __future__ import annotations

import math
from pathlib import Path

import typer

from frictionlab.cli import echo_json, err, table, user_errors
from frictionlab.cli.compare import ESTIMATOR_HELP


def _num(x: float, unit: str = "") -> str:
    return "—" if math.isnan(x) else f"{x:.4g}{unit}"


def format_table(result) -> str:
    head = ["estimator", "rms_error [m/s]", "max_error [m/s]", "lag [s]", "note"]
    body = []
    for e in result.estimates:
        m = e.metrics
        note = "" if e.not_finite_from is None else f"not finite from t = {e.not_finite_from:g} s"
        body.append(
            [e.variant.label, _num(m["rms_error"]), _num(m["max_error"]), _num(m["lag"]), note]
        )
    return table(head, body, left=(0, 4))


def register(app: typer.Typer) -> None:
    @app.command()
    @user_errors
    def estimate(
        source: Path = typer.Argument(..., help="Signal spec (.yaml), results file (.h5) or CSV."),
        estimator: list[str] | None = typer.Option(None, "--estimator", "-e", help=ESTIMATOR_HELP),
        out: Path | None = typer.Option(
            None,
            "--out",
            help="HDF5 file of the estimates (default: runs/estimate-<source>-<time>.h5).",
        ),
        force: bool = typer.Option(False, "--force", help="Overwrite an existing output file."),
        as_json: bool = typer.Option(
            False, "--json", help="Print the table as one JSON object only."
        ),
        skip: float | None = typer.Option(
            None,
            "--skip",
            help="Transient left out of the metrics, in s (default: the first 10 % of the record).",
        ),
        max_lag: float | None = typer.Option(
            None, "--max-lag", help="Largest |lag| searched, in s (default: 10 % of the record)."
        ),
        time_column: str = typer.Option("time", "--time-column", help="CSV: time column (s)."),
        position_column: str = typer.Option(
            "position", "--position-column", help="CSV: measured position column (m)."
        ),
        velocity_column: str | None = typer.Option(
            None,
            "--velocity-column",
            help="CSV: true velocity column (m/s) (ground truth; optional).",
        ),
        allow_irregular: bool = typer.Option(
            False,
            "--allow-irregular",
            help="Run a record with "
            "irregular time stamps as if equally spaced at the "
            "median step (default: an error).",
        ),
        rerun: bool = typer.Option(False, "--rerun", help="Open the estimates in a Rerun viewer."),
        rerun_connect: str | None = typer.Option(
            None,
            "--rerun-connect",
            metavar="URL",
            help="Send the estimates to a running Rerun viewer.",
        ),
        rrd: Path | None = typer.Option(
            None, "--rrd", metavar="FILE", help="Write the estimates to a Rerun recording."
        ),
    ):
        """Run estimators open loop on a position record: RMS and max error and lag against the
        true velocity (where known); the estimates go to one HDF5 file."""
        from frictionlab.estimate import estimate as run_estimate
        from frictionlab.estimate_file import save_estimation
        from frictionlab.files import check_writable
        from frictionlab.results import default_path
        from frictionlab.sources import load_source
        from frictionlab.variants import parse_variants

        variants = parse_variants(estimator or [])
        src = load_source(
            source,
            time_column=time_column,
            position_column=position_column,
            velocity_column=velocity_column,
            allow_irregular=allow_irregular,
        )
        path = out if out is not None else default_path(f"estimate-{src.name}")
        check_writable(path, force)
        to_rerun = rerun or rerun_connect is not None or rrd is not None
        if to_rerun:  # checked before running; rerun is imported only to log
            from frictionlab.viewer import check

            check(rerun, rerun_connect, rrd, force, keep=[path])
        result = run_estimate(src, variants, skip=skip, max_lag=max_lag)
        save_estimation(result, path, force=force)
        if to_rerun:
            from frictionlab.viewer import show_estimation

            show_estimation(
                result, spawn=rerun, connect=rerun_connect, rrd=rrd, force=force, notify=err
            )
        if as_json:
            echo_json(result.summary())
            return
        typer.echo(
            f"{source}: {src.kind}, {src.time.size} samples at {src.sample_time:.6g} s; "
            f"metrics after its first {result.skip:g} s, lag searched within ±{result.max_lag:g} s"
        )
        for note in result.notes:
            typer.echo(f"note: {note}")
        typer.echo(format_table(result))
        typer.echo(f"saved {path}" + (f" and {rrd}" if rrd else ""))
