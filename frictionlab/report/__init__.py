"""The reproduction report, docs/reproduction.md, made from runs it makes itself.

    frictionlab report [--out docs] [--configs configs] [--duration S] [--seeds N] [--workers N]

    >>> from frictionlab.report import build_report
    >>> report = build_report("docs", duration=5.0)   # a short horizon, for a test
    >>> report.path, report.seconds

Every number and figure of the report comes from the presets in `configs` (and
`configs/signals`), run by this command: nothing is typed in. Each section is a function of the
`Context` (frictionlab.report.context) in SECTIONS that returns its markdown; the sections share
the runs they use (each scenario is simulated once). Adding a section is adding a function to
SECTIONS. The claims and the figures use the best gains of the noisy k × γ map (Context.good,
frictionlab.report.maps), whichever section asks first; the maps, 300 s against 3000 s and the
best gains are in frictionlab.report.findings, leakage and dead zone in frictionlab.report.robust.

`build_report(out, friction=True)` (`frictionlab report --friction`) writes the second report,
out/friction-report.md, from FRICTION_SECTIONS: the 1995 validation experiments on every friction
model of the plant (frictionlab.report.lugre1995), identification on its own simulated experiments
(frictionlab.report.identification), and the compensator on each plant model and under a wrong σ0
(frictionlab.report.mismatch).

Layer: under `cli` only; it may import the outputs (`figures`) and every layer below
(docs/architecture.md).
"""

from __future__ import annotations

import contextlib
import shlex
import shutil
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

from frictionlab.base import interrupt
from frictionlab.base.errors import UserError
from frictionlab.report import (
    approximation,
    claims,
    encoder,
    estimators,
    fast,
    findings,
    identification,
    lugre1995,
    lyapunov,
    mismatch,
    noise,
    robust,
    sections,
    tuned,
)
from frictionlab.report.context import IMAGES, PRESETS, SEEDS, Context, Notify
from frictionlab.report.maps import best_gains
from frictionlab.store.claims import gone, me
from frictionlab.store.files import check_writable, write_atomically
from frictionlab.store.provenance import versions

NAME = "reproduction.md"
Section = Callable[[Context], str]
SECTIONS: list[Section] = [
    claims.section,
    sections.figures,
    lyapunov.section,
    findings.gain_maps,
    findings.discretisation,
    findings.horizons,
    findings.best,
    fast.section,
    approximation.section,
    noise.section,
    robust.section,
    estimators.closed_loop,
    tuned.section,
    estimators.open_loop,
    encoder.section,
]
# The second report, docs/friction-report.md (`frictionlab report --friction`): the plant's
# friction models on the 1995 validation experiments, and the compensator on each of them. Its
# own: the stiff experiments need their whole horizons and small steps (a --duration would judge
# a shortened experiment), and it compiles a kernel per model and drive (about 40).
FRICTION_NAME = "friction-report.md"
FRICTION_IMAGES = Path("img") / "friction"
FRICTION_SECTIONS: list[Section] = [lugre1995.section, identification.section, mismatch.section]


@dataclass
class Report:
    path: Path
    figures: list[Path]
    seconds: float
    timings: dict[str, float] = field(default_factory=dict)
    text: str = ""


def command_line(
    out: Path,
    configs: Path,
    duration: float | None,
    seeds: int,
    workers: int | None,
    friction: bool = False,
) -> str:
    """The `frictionlab report` command that makes this report (defaults left out)."""
    words = ["frictionlab", "report", *(["--friction"] if friction else [])]
    if out != Path("docs"):
        words += ["--out", str(out)]
    if configs != Path("configs"):
        words += ["--configs", str(configs)]
    if duration is not None:
        words += ["--duration", f"{duration:g}"]
    if seeds != SEEDS:
        words += ["--seeds", str(seeds)]
    if workers is not None:
        words += ["--workers", str(workers)]
    return shlex.join(words)


def build_report(
    out: str | Path = "docs",
    *,
    configs: str | Path = "configs",
    duration: float | None = None,
    seeds: int = SEEDS,
    workers: int | None = None,
    notify: Notify | None = None,
    sections: list[Section] | None = None,
    variants_closed: tuple[str, ...] | None = None,
    variants_open: tuple[str, ...] | None = None,
    friction: bool = False,
    keep: str | Path | None = None,
) -> Report:
    """Run everything the report needs and write out/reproduction.md and its figures in
    out/img/reproduction/ (replacing the report's previous ones); with `friction`, the friction
    report out/friction-report.md and out/img/friction/ instead. `duration` shortens every
    scenario and signal (a test; the presets' 300 s otherwise). `sections` and the variant lists
    replace the report's own (a test of fewer runs). `keep`: a folder for the report's own runs,
    kept when it ends (a temporary one otherwise): a report interrupted or re-made with the same
    folder resumes its sweeps and tuning studies (each resumed only by its own: same scenario,
    grid, seeds) and re-runs the rest."""
    name, images = (FRICTION_NAME, FRICTION_IMAGES) if friction else (NAME, IMAGES)
    sections = sections or (FRICTION_SECTIONS if friction else None)
    out, configs = Path(out), Path(configs)
    if not configs.is_dir():
        raise UserError(
            f"{configs}: no such folder of presets (run from the repository, or --configs)"
        )
    if duration is not None and not 0 < duration <= 1e6:
        raise UserError(f"--duration must be > 0 and <= 1e6 s (got {duration:g})")
    if seeds < 2:
        raise UserError(f"--seeds must be >= 2 for an interval (got {seeds})")
    if out.exists() and not out.is_dir():
        raise UserError(f"{out}: is a file; give the folder of the report")
    check_writable(out / name, force=True, what="report")
    check_writable(out / images / "x.png", force=True, what="figures")
    started = time.perf_counter()
    if keep is not None:
        Path(keep).mkdir(parents=True, exist_ok=True)
    place = contextlib.nullcontext(Path(keep)) if keep is not None else scratch_folder()
    with place as scratch:
        ctx = Context(
            configs, out, Path(scratch), duration, seeds, workers, notify, choose_best=best_gains
        )
        ctx.kept = keep is not None
        if variants_closed is not None:
            ctx.variants_closed = variants_closed
        if variants_open is not None:
            ctx.variants_open = variants_open
        ctx.images = images
        ctx.check()
        parts, timings = [], {}
        for section in sections or SECTIONS:
            t0 = time.perf_counter()
            ctx.say(f"{section.__module__.rsplit('.', 1)[-1]}.{section.__name__}")
            parts.append(section(ctx))
            timings[f"{section.__module__.rsplit('.', 1)[-1]}.{section.__name__}"] = (
                time.perf_counter() - t0
            )
    seconds = time.perf_counter() - started
    command = command_line(out, configs, duration, seeds, workers, friction)
    text = (
        "\n\n".join(
            [
                (_friction_head if friction else _head)(ctx, command, seconds),
                *parts,
                _colophon(ctx, command, seconds, timings, versions()),
            ]
        )
        + "\n"
    )

    def write(tmp: Path) -> None:
        tmp.write_text(text, encoding="utf-8")

    path = write_atomically(out / name, write, True, "report")
    return Report(path, ctx.figures, seconds, timings, text)


SCRATCH = "frictionlab-report-"


@contextlib.contextmanager
def scratch_folder() -> Iterator[Path]:
    """A folder in $TMPDIR for the report's own runs, removed on every way out (an error, a
    Ctrl-C, which is held while it goes: an interrupted removal left it half there). Its name
    carries this process's identity (frictionlab.store.claims), so that the folders of reports
    killed outright (SIGKILL, a job's time limit) are removed by the next report."""
    root = Path(tempfile.gettempdir())
    for old in root.glob(f"{SCRATCH}*"):
        if old.is_dir() and gone(old.name):
            shutil.rmtree(old, ignore_errors=True)
    folder = Path(tempfile.mkdtemp(prefix=f"{SCRATCH}{me().tag}-"))
    try:
        yield folder
    finally:
        with interrupt.held():
            shutil.rmtree(folder, ignore_errors=True)


def _head(ctx: Context, command: str, seconds: float) -> str:

    own = sorted({ctx.scenario(name).simulation.duration for name in PRESETS})
    if ctx.duration is None:
        horizon = "the presets' own horizons (" + ", ".join(f"{d:g} s" for d in own) + ")"
    else:
        horizon = (
            f"every scenario and signal shortened to at most {ctx.duration:g} s (a quick run; a "
            "signal's `frictionlab estimate` command then needs its duration edited)"
        )
    return "\n\n".join(
        [
            "# Reproduction report: Mitsunaga & Matsuo 2008",
            "K. Mitsunaga and T. Matsuo, *Adaptive Compensation of Friction Forces with "
            "Differential Filter*, IJCCC III(1), 2008, run as [docs/model.md](model.md) reads it.",
            f"Made by {code_text(command)} in {seconds:.0f} s, over {horizon}. Every number and "
            "figure below comes from that command, from the presets in "
            f"{code_text(ctx.shown(ctx.configs))}; none is typed in. Do not edit this file: "
            "run the command again (from the repository's root; [plot.md](plot.md) describes it, "
            "with `--duration` for a quick run).",
        ]
    )


def _friction_head(ctx: Context, command: str, seconds: float) -> str:
    horizon = (
        "the presets' own horizons"
        if ctx.duration is None
        else f"every scenario shortened to at most {ctx.duration:g} s (a quick run: the "
        "verdicts are of shortened experiments)"
    )
    return "\n\n".join(
        [
            "# The plant's friction: validation experiments and the compensator under mismatch",
            "The friction models of frictionlab's plant ([docs/model.md](model.md) §10) on the "
            "validation experiments of the LuGre model (Canudas de Wit, Olsson, Åström & "
            "Lischinsky, IEEE TAC 40(3), 1995), and the compensator of Mitsunaga & Matsuo "
            "(2008) on each of them; [friction.md](friction.md) describes the experiments, the "
            "drives and identification.",
            f"Made by {code_text(command)} in {seconds:.0f} s, over {horizon}. Every number and "
            "figure below comes from that command, from the presets in "
            f"{code_text(ctx.shown(ctx.configs))}; none is typed in. Do not edit this file: "
            "run the command again (from the repository's root).",
        ]
    )


def code_text(text: str) -> str:
    return f"`{text}`"


def _colophon(
    ctx: Context, command: str, seconds: float, timings: dict[str, float], made_by: dict
) -> str:
    spent = ", ".join(f"{name} {t:.1f} s" for name, t in timings.items())
    tools = ", ".join(f"{k} {v}" for k, v in made_by.items())
    return "\n\n".join(
        [
            "## How this report was made",
            f"{code_text(command)}: {seconds:.1f} s on {datetime.now(UTC):%Y-%m-%d} ({spent}); "
            f"{len(ctx.runs)} runs and {len(ctx.estimations)} open-loop records in this process, "
            f"{sum(len(sw.table) for sw, _ in ctx.sweeps.values())} runs in "
            f"{len(ctx.sweeps)} sweeps and the closed-loop comparisons by `frictionlab.studies.compare` "
            "in worker processes; "
            f"{len(ctx.figures)} figures in {code_text(ctx.images.as_posix() + '/')}.",
            f"Made with {tools}.",
        ]
    )
