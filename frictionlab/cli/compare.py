"""`frictionlab compare`: one scenario, several estimators (and noise seeds), one table."""

from __future__ import annotations

import math
from pathlib import Path

import typer

from frictionlab.cli import echo_json, err, table, user_errors
from frictionlab.cli.run import SET_HELP

ESTIMATOR_HELP = (
    "Estimator variant KIND[:key=value,…], e.g. adaptive:gamma=1000,k=50 (repeatable). "
    "It replaces the scenario's estimator section; unnamed fields take their defaults."
)


def _cell(mean: float, std: float, digits: int = 4) -> str:
    if math.isnan(mean):
        return "—"
    if math.isnan(std):
        return f"{mean:.{digits}g}"
    return f"{mean:.{digits}g} ± {std:.2g}"


def format_table(comparison) -> str:
    """The terminal table: estimator, status, diverged_at and the COLUMNS, mean ± std over seeds."""
    from frictionlab.compare import COLUMNS
    from frictionlab.metrics import UNITS

    head = ["estimator", "status", "diverged_at [s]"] + [f"{c} [{UNITS[c]}]" for c in COLUMNS]
    body = [
        [row.variant.label, row.status, _cell(*row.stats("diverged_at"))]
        + [_cell(*row.stats(c)) for c in COLUMNS]
        for row in comparison.rows
    ]
    return table(head, body, left=(0, 1))


def register(app: typer.Typer) -> None:
    @app.command()
    @user_errors
    def compare(
        scenario: Path = typer.Argument(..., help="Scenario YAML file."),
        estimator: list[str] | None = typer.Option(None, "--estimator", "-e", help=ESTIMATOR_HELP),
        set_: list[str] | None = typer.Option(None, "--set", help=SET_HELP),
        seeds: int = typer.Option(
            1,
            "--seeds",
            help="Noisy scenarios: run noise seeds seed … "
            "seed+N−1 per variant; the table shows mean ± std. Noise-free "
            "scenarios run once.",
        ),
        out: Path | None = typer.Option(
            None,
            "--out",
            help="Folder for the results files (default: runs/compare-<name>-<time>/).",
        ),
        force: bool = typer.Option(False, "--force", help="Overwrite existing results files."),
        workers: int | None = typer.Option(
            None,
            "--workers",
            help="Worker processes (default: min(runs, CPUs); 1 runs in this process).",
        ),
        as_json: bool = typer.Option(
            False, "--json", help="Print the table as one JSON object only."
        ),
        quiet: bool = typer.Option(
            False, "--quiet", help="Print nothing but the table and errors."
        ),
        rerun: bool = typer.Option(
            False, "--rerun", help="Open the runs overlaid in a Rerun viewer."
        ),
        rerun_connect: str | None = typer.Option(
            None, "--rerun-connect", metavar="URL", help="Send the runs to a running Rerun viewer."
        ),
        rrd: Path | None = typer.Option(
            None, "--rrd", metavar="FILE", help="Write the runs to one Rerun recording."
        ),
    ):
        """Run SCENARIO once per --estimator variant (in parallel) and tabulate the metrics."""
        from frictionlab.compare import compare as run_compare
        from frictionlab.config import load_scenario
        from frictionlab.errors import UserError
        from frictionlab.variants import parse_variants

        for assignment in set_ or []:
            if assignment.split("=", 1)[0].strip().split(".")[0] == "estimator":
                raise UserError(
                    f"--set {assignment}: compare replaces the estimator section; "
                    "give estimator fields in --estimator KIND:key=value"
                )
        variants = parse_variants(estimator or [])
        sc = load_scenario(scenario, set_ or [])
        chatty = not (as_json or quiet)
        to_rerun = rerun or rerun_connect is not None or rrd is not None
        if to_rerun:  # checked before running; rerun is imported only to log
            from frictionlab.compare import seed_list
            from frictionlab.viewer import check

            check(rerun, rerun_connect, rrd, force, runs=len(variants) * len(seed_list(sc, seeds)))

        def on_run(r):
            if chatty:
                seed = f" seed {r.seed}" if r.seed is not None else ""
                err(f"  {r.variant.label}{seed}: {r.status} ({r.wall_time:.2f} s) → {r.path}")

        try:
            result = run_compare(
                sc,
                variants,
                folder=out,
                seeds=seeds,
                workers=workers,
                force=force,
                notify=None if quiet else err,
                on_run=on_run,
            )
        except KeyboardInterrupt:
            err("interrupted; the runs that finished kept their results files")
            raise typer.Exit(130) from None
        if to_rerun:
            from frictionlab.results import load_run
            from frictionlab.viewer import show_runs

            show_runs(
                [load_run(r.path) for r in result.runs],
                spawn=rerun,
                connect=rerun_connect,
                rrd=rrd,
                force=force,
                notify=err,
                titles=[
                    f"{sc.name} {r.variant.label}"
                    + (f" seed {r.seed}" if r.seed is not None else "")
                    for r in result.runs
                ],
            )
        if as_json:
            echo_json(result.summary())
            return
        if not quiet:
            typer.echo(f"{sc.name}: {sc.description}".rstrip(": "))
            for note in result.notes:
                typer.echo(f"note: {note}")
            if result.seeds != [None]:
                typer.echo(
                    f"seeds {result.seeds[0]}…{result.seeds[-1]}: mean ± std (ddof 1) over "
                    "the runs that did not diverge"
                )
        typer.echo(format_table(result))
        if not quiet:
            typer.echo(f"saved {len(result.runs)} results file(s) in {result.folder}/")
