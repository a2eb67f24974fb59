"""`frictionlab run`: simulate one scenario, print its metrics, save its results file."""

from __future__ import annotations

from pathlib import Path

import typer

from frictionlab.cli import echo_json, err, user_errors

SET_HELP = "Override a scenario value before validation: dotted.path=value (repeatable)."


def format_metrics(run) -> str:
    """The terminal table of one run."""
    from frictionlab.metrics import UNITS

    head = f"status: {run.status}"
    if run.diverged:
        head += f" at t = {run.diverged_at:g} s"
    lines = [head + f"  ({run.samples} samples, {run.wall_time:.3f} s wall)"]
    if run.diverged and run.diverged_reason:
        lines.append(f"  ({run.diverged_reason}; the samples up to then are kept)")
    for key, value in run.metrics.items():
        lines.append(f"  {key:<20} {value:>12.6g} {UNITS.get(key, '')}")
    return "\n".join(lines)


def register(app: typer.Typer) -> None:
    @app.command()
    @user_errors
    def run(
        scenario: Path = typer.Argument(..., help="Scenario YAML file."),
        set_: list[str] | None = typer.Option(None, "--set", help=SET_HELP),
        out: Path | None = typer.Option(
            None, "--out", help="Results file (default: runs/<name>-<time>.h5)."
        ),
        force: bool = typer.Option(False, "--force", help="Overwrite an existing results file."),
        as_json: bool = typer.Option(
            False, "--json", help="Print one JSON object and nothing else."
        ),
        quiet: bool = typer.Option(False, "--quiet", help="Print nothing but errors."),
        fail_on_divergence: bool = typer.Option(
            False, "--fail-on-divergence", help="Exit 3 when the run diverges."
        ),
        rerun: bool = typer.Option(
            False,
            "--rerun",
            help="Stream the run live to a Rerun viewer it spawns (needs a display).",
        ),
        rerun_connect: str | None = typer.Option(
            None,
            "--rerun-connect",
            metavar="URL",
            help="Stream the run live to a running Rerun viewer (URL, HOST:PORT or PORT), "
            "e.g. rerun+http://127.0.0.1:9876/proxy.",
        ),
        rrd: Path | None = typer.Option(
            None,
            "--rrd",
            metavar="FILE",
            help="Save the run as a Rerun recording (with or without a viewer).",
        ),
    ):
        """Simulate SCENARIO, print its metrics and save one HDF5 results file."""
        from frictionlab.config import load_scenario
        from frictionlab.files import check_writable
        from frictionlab.results import default_path, save_run
        from frictionlab.simulate import simulate

        sc = load_scenario(scenario, set_ or [])
        path = out if out is not None else default_path(sc.name)
        check_writable(path, force)
        notify = None if quiet else err
        live = None
        if rerun or rerun_connect is not None or rrd:  # rerun is imported only then
            from frictionlab.viewer import Live

            live = Live(
                sc,
                spawn=rerun,
                connect=rerun_connect,
                rrd=rrd,
                force=force,
                notify=err,
                keep=[path],
            )  # checks the viewer and the file before anything runs
        if live is None:
            result = simulate(sc, notify=notify)
            save_run(result, path, force=force)
        else:
            try:
                result = simulate(
                    sc, notify=notify, on_chunk=live.on_chunk, chunk_seconds=live.chunk_seconds
                )
                live.send_rest(result)  # rerun encodes the rows while the results file is written
            except BaseException:  # Ctrl-C, or a failing kernel: no recording is left behind
                live.abort()
                raise
            try:
                save_run(result, path, force=force)
            finally:  # the recording is complete either way
                live.finish(result)
        if as_json:
            echo_json(result.summary())
        elif not quiet:
            typer.echo(f"{sc.name}: {sc.description}".rstrip(": "))
            typer.echo(format_metrics(result))
            typer.echo(f"saved {path}" + (f" and {rrd}" if rrd else ""))
        if result.diverged and fail_on_divergence:
            raise typer.Exit(3)
