"""The estimator comparison of the report: closed loop (frictionlab.studies.compare, noise seeds, mean ±
std) and open loop (frictionlab.openloop.estimate on the signal specs of configs/signals/)."""

from __future__ import annotations

import math
import shlex

from frictionlab.figures import estimation_figure
from frictionlab.loop.metrics import UNITS
from frictionlab.report.context import SIGNALS, Context
from frictionlab.report.criteria import gains
from frictionlab.report.markdown import code, num, pct, table
from frictionlab.studies.compare import COLUMNS, Comparison, Row, compare
from frictionlab.studies.statistics import mean_interval, wilson

CLOSED_PRESET = "compare-noisy"  # the paper's noisy example set up for compare
FIGURE_SIGNAL = "chirp"  # the open-loop record drawn


def best_variant(ctx: Context) -> str:
    """The filter with the best gains found, as `compare --estimator` takes it."""
    values = dict(o.removeprefix("estimator.").split("=", 1) for o in ctx.good)
    return "adaptive:" + ",".join(f"{k}={v}" for k, v in sorted(values.items()))


def variants(ctx: Context) -> tuple[str, ...]:
    """The closed-loop variants: the report's, and the filter with the best gains found (after
    the published one) when it is not among them."""
    best = best_variant(ctx)
    listed = list(ctx.variants_closed)
    if best in listed or "adaptive" not in listed:
        return tuple(listed)
    listed.insert(listed.index("adaptive") + 1, best)
    return tuple(listed)


def _compare(ctx: Context, noisy: bool) -> tuple[Comparison, str]:
    extra = () if noisy else ("noise.std=0",)
    sc = ctx.scenario(CLOSED_PRESET, *extra)
    folder = ctx.scratch / ("compare-noisy" if noisy else "compare-noise-free")
    words = ["frictionlab", "compare", ctx.shown(ctx.preset(CLOSED_PRESET))]
    for o in ctx.overrides(extra):
        words += ["--set", o]
    if noisy:
        words += ["--seeds", str(ctx.seeds)]
    chosen = variants(ctx)
    for v in chosen:
        words += ["-e", v]
    ctx.say(f"  compare {len(chosen)} estimators ({'noisy' if noisy else 'noise-free'})")
    result = compare(
        sc,
        list(chosen),
        folder=folder,
        seeds=ctx.seeds if noisy else 1,
        workers=ctx.workers,
        notify=ctx.notify,
        force=True,  # the report's own folder: a kept one (--keep) holds a previous report's
    )
    return result, shlex.join(words)


def interval(row: Row, metric: str) -> str:
    """mean ± t half width of `metric` over the runs that did not diverge."""
    i = mean_interval([r.metrics[metric] for r in row.runs if not r.diverged])
    if i.n == 0:
        return "—"
    return num(i.value, 4) + (f" ± {num(i.half_width, 2)}" if i.n > 1 else "")


def closed_loop(ctx: Context) -> str:
    noisy, noisy_cmd = _compare(ctx, True)
    clean, clean_cmd = _compare(ctx, False)
    head = ["estimator", "status (noisy)"] + [f"{c} [{UNITS[c]}]" for c in COLUMNS]
    head += ["noise-free: status", "noise-free: rms_error [m]"]
    rows = []
    for row, free in zip(noisy.rows, clean.rows):
        status = row.status
        if row.diverged:
            rate = wilson(row.diverged, len(row.runs))
            at = mean_interval([r.diverged_at for r in row.runs if r.diverged])
            status += f" (Wilson 95 % {pct(rate.low)}–{pct(rate.high)}) at {num(at.value, 4)} s" + (
                f" ± {num(at.half_width, 2)}" if at.n > 1 else ""
            )
        free_run = free.runs[0]
        free_status = (
            f"diverged at {free_run.diverged_at:.4g} s" if free_run.diverged else free_run.status
        )
        rms = num(free_run.metrics["rms_error"], 4) if not free_run.diverged else "—"
        rows.append(
            [code(row.variant.label), status]
            + [interval(row, c) for c in COLUMNS]
            + [free_status, rms]
        )
    sc = noisy.scenario
    seeds = noisy.seeds
    return "\n\n".join(
        [
            "## Velocity estimators compared",
            "### Closed loop",
            f"The paper's plant, reference and compensator with each estimator "
            f"({code(ctx.shown(ctx.preset(CLOSED_PRESET)))}: {sc.simulation.duration:g} s), noise "
            f"std {sc.noise.std:g} m over the seeds {seeds[0]}…{seeds[-1]}: mean ± the half "
            "width of its 95 % t interval over the runs that did not diverge (a diverged run's "
            "metrics are left out); a variant some of whose seeds diverged gives the rate's "
            "Wilson 95 % interval. The "
            "right-hand columns: the same estimators noise-free. The filter with the best gains "
            f"found ({gains(ctx.good)}) is {code(best_variant(ctx))}.",
            f"{code(noisy_cmd)}",
            f"{code(clean_cmd)}",
            table(head, rows, "ll" + "r" * len(COLUMNS) + "lr"),
        ]
    )


def open_loop(ctx: Context) -> str:
    results = {name: ctx.estimation(name) for name in SIGNALS}
    head = ["estimator"]
    for name in SIGNALS:
        head += [f"{name}: rms_error [m/s]", f"{name}: lag [ms]"]
    rows = []
    for i, variant in enumerate(ctx.variants_open):
        cells: list[object] = [code(variant)]
        for name in SIGNALS:
            e = results[name].estimates[i]
            lag = e.metrics["lag"]
            cells += [num(e.metrics["rms_error"]), num(1e3 * lag) if math.isfinite(lag) else "—"]
        rows.append(cells)
    described = []
    for name in SIGNALS:
        s = results[name].source
        described.append(
            f"{code(ctx.signal_shown(name))} ({s.time.size:,} samples at {s.sample_time:g} s, "
            f"metrics after {results[name].skip:g} s)"
        )
    img = ctx.figure(
        f"open-loop-{FIGURE_SIGNAL}",
        estimation_figure(results[FIGURE_SIGNAL], name=ctx.signal_shown(FIGURE_SIGNAL)),
    )
    example = shlex.join(
        ["frictionlab", "estimate", ctx.signal_shown(FIGURE_SIGNAL)]
        + [w for v in ctx.variants_open for w in ("-e", v)]
    )
    return "\n\n".join(
        [
            "### Open loop",
            "The estimators alone on position records with an analytic derivative (no plant, no "
            "controller): " + "; ".join(described) + ". A lag of — is outside the search or "
            "undefined.",
            code(example) + " (and likewise for the others)",
            table(head, rows, "l" + "r" * (2 * len(SIGNALS))),
            f"![The estimators on {FIGURE_SIGNAL}]({img})",
        ]
    )
