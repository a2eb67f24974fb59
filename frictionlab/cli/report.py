"""`frictionlab report`: regenerate the reproduction report (docs/reproduction.md) and its figures,
or the friction report (docs/friction-report.md, --friction)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from frictionlab.cli import options
from frictionlab.cli.app import command_app, err, user_errors
from frictionlab.report import build_report
from frictionlab.report.context import SEEDS  # the report's noise seeds: the full report's
from frictionlab.store.files import stamped_path

app = command_app()
FULL_REPORT = Path("docs")  # where the full report lives (docs/reproduction.md)


@app.command()
@user_errors
def report(
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            metavar="DIR",
            help="Folder of reproduction.md (friction-report.md with --friction); its figures go "
            "to DIR/img/reproduction/ (DIR/img/friction/) (default: "
            "docs/ for the full report; a quick run, with --duration or other --seeds, goes to "
            "runs/report-<time>/ and leaves the full report alone).",
            show_default=False,
        ),
    ] = None,
    configs: Annotated[
        Path, typer.Option("--configs", metavar="DIR", help="The presets (and DIR/signals/).")
    ] = Path("configs"),
    duration: Annotated[
        float | None,
        typer.Option(
            "--duration",
            metavar="SECONDS",
            help="Shorten every scenario and signal to this horizon, and the long horizon to 10 "
            "times it (a quick run; default: the presets' 300 s, and 3000 s).",
        ),
    ] = None,
    seeds: Annotated[
        int,
        typer.Option(
            "--seeds",
            metavar="N",
            help="Noise seeds of every noisy result: the claims' noisy rows, the noisy maps, the "
            "leakage and dead-zone sweeps and the comparison; the best gains are confirmed on as "
            "many fresh ones (fewer for a quick run).",
        ),
    ] = SEEDS,
    workers: Annotated[
        int | None,
        typer.Option(
            "--workers",
            metavar="N",
            help="Worker processes of the sweeps and the comparison (default: the CPUs the load leaves idle, at least 1).",
        ),
    ] = None,
    friction: Annotated[
        bool,
        typer.Option(
            "--friction",
            help="Write the friction report instead (DIR/friction-report.md, figures in "
            "DIR/img/friction/): the 1995 validation experiments on every friction model, the "
            "step each needs, and the compensator on each plant model and under a wrong σ0.",
        ),
    ] = False,
    keep: Annotated[
        Path | None,
        typer.Option(
            "--keep",
            metavar="DIR",
            help="Keep the report's own runs in DIR (default: a temporary folder, removed at the "
            "end): the same command again with the same DIR resumes the sweeps and tuning studies "
            "it finished, after a Ctrl-C or a killed job.",
        ),
    ] = None,
    quiet: options.Quiet = False,
) -> None:
    """Run the paper's example, the claims' checks, the k × γ maps (300 s and 3000 s, noise-free
    and noisy), leakage and dead zone, and the estimator comparisons, and write the reproduction
    report with its claim table and figures (or, with --friction, the friction report). Every
    number in it comes from this run."""
    out, note = folder(out, duration, seeds)
    if note:
        err(note)
    result = build_report(
        out,
        configs=configs,
        duration=duration,
        seeds=seeds,
        workers=workers,
        notify=None if quiet else err,
        friction=friction,
        keep=keep,
    )
    images = out / ("img/friction" if friction else "img/reproduction")
    typer.echo(
        f"wrote {result.path} and {len(result.figures)} figures in {images}/ "
        f"({result.seconds:.1f} s)"
    )


def folder(out: Path | None, duration: float | None, seeds: int) -> tuple[Path, str]:
    """(where the report goes, a note or ""): `out` when given; else docs/ for the full report,
    and for a quick or partial run (--duration, other --seeds) a folder of its own, so that it
    never replaces the full report."""
    if out is not None:
        return out, ""
    if duration is None and seeds == SEEDS:
        return FULL_REPORT, ""
    quick = stamped_path("report", "runs", suffix="")
    return quick, (
        f"a quick run (--duration or --seeds): writing to {quick}/, not {FULL_REPORT}/ (the full "
        f"report; --out {FULL_REPORT} replaces it)"
    )
