"""The paper's noise, read more than one way: its power across sample times, and where it enters.

"N(0, 10⁻⁴)" is a per-sample variance at a sample time the paper does not print. Per-sample white
noise of std σ at Ts is the sampled form of a noise of amplitude density q = σ √Ts [m √s]: at a
fixed σ a shorter Ts means less noise power in any band, so a sample-time study must hold q
(σ(Ts) = q/√Ts) to compare like with like. The section runs the noisy verdicts (tracks; robust:
the error against the noise-free one at the same Ts) at Ts ∈ SAMPLE_TIMES, the plant step held at
the smallest of them, both at the paper's σ per sample and at its density q = σ √Ts (Ts of the
preset); and under the second reading of the paper's sentence ("the output y_d with the additive
noise"), the noise on the reference instead of the measurement — when the scenario has
`noise.on` (the measurement chain); otherwise that part says it is not run.
"""

from __future__ import annotations

import math

from frictionlab.report.context import Context
from frictionlab.report.criteria import FOLLOWS, ROBUST, gains, over_seeds
from frictionlab.report.maps import METRIC, reference_rms, window_overrides
from frictionlab.report.markdown import code, num, pct, table
from frictionlab.report.paper import NOISE
from frictionlab.scenario.model import Noise

SAMPLE_TIMES = (0.0005, 0.001, 0.002)  # [s]
READINGS = ("measurement", "reference")


def has(key: str) -> bool:
    """Whether this version's scenario has `noise.<key>`."""
    return key in Noise.model_fields


def _grids(ctx: Context, stds: list[float] | None = None) -> list[str]:
    """The zipped axes of the sample-time study: Ts, output.every keeping the record's spacing,
    and the noise's std at each Ts (None: the same at every Ts, set on the base); the plant step
    is held at the smallest Ts by simulation.plant_step on the base."""
    sc = ctx.scenario("paper-noisy")
    spacing = sc.simulation.sample_time * sc.output.every
    grids = [
        "simulation.sample_time=" + ",".join(f"{ts!r}" for ts in SAMPLE_TIMES),
        "output.every=" + ",".join(str(max(1, round(spacing / ts))) for ts in SAMPLE_TIMES),
    ]
    if stds is not None:
        grids.append("noise.std=" + ",".join(f"{s!r}" for s in stds))
    return grids


def _study(ctx: Context) -> dict:
    sc = ctx.scenario("paper-noisy")
    sigma, ts0 = sc.noise.std, sc.simulation.sample_time
    q = sigma * math.sqrt(ts0)
    extra, window = window_overrides(sc, ctx.horizon, False)
    step = min(SAMPLE_TIMES) / sc.simulation.steps_per_sample
    base = (*extra, *ctx.good, f"simulation.plant_step={step!r}")
    out: dict = {"q": q, "sigma": sigma, "window": window, "commands": []}
    ref = reference_rms(ctx.scenario("paper-noisy", *extra), *window)
    out["bound"] = FOLLOWS * ref
    clean, command = ctx.sweep(
        "noise-ts-free", "paper-noisy", _grids(ctx), (*base, "noise.std=0"), zip_=True
    )
    out["commands"].append(command)
    free = {float(r["simulation.sample_time"]): float(r[METRIC]) for _, r in clean.table.iterrows()}
    cases: dict[str, tuple[str, list[str], tuple[str, ...]]] = {
        "σ per sample": ("measurement", _grids(ctx), ())
    }
    if has("density"):
        cases["density q"] = ("measurement", _grids(ctx), ("noise.std=0", f"noise.density={q!r}"))
    else:
        cases["density q"] = (
            "measurement",
            _grids(ctx, [q / math.sqrt(ts) for ts in SAMPLE_TIMES]),
            (),
        )
    if has("on"):
        cases["on y_d, σ per sample"] = ("reference", _grids(ctx), ("noise.on=reference",))
        density = cases["density q"]
        cases["on y_d, density q"] = ("reference", density[1], (*density[2], "noise.on=reference"))
    rows = {}
    for name, (reading, grids, more) in cases.items():
        key = "noise-ts-" + name.replace(" ", "-").replace(",", "")
        sweep, command = ctx.sweep(key, "paper-noisy", grids, (*base, *more), ctx.seeds, zip_=True)
        out["commands"].append(command)
        t = sweep.table
        for ts in SAMPLE_TIMES:
            runs = t[t["simulation.sample_time"] == ts]
            ok = runs[runs["status"] != "diverged"]
            values = list(ok[METRIC].to_numpy(dtype=float))
            diverged = int((runs["status"] == "diverged").sum())
            ratio = [v / free[ts] for v in values]
            std = float(runs["noise.std"].iloc[0]) if "noise.std" in runs else math.nan
            if not math.isfinite(std):
                noise = sweep.point_scenario(runs.index[0]).noise
                std = noise.std_at(ts) if hasattr(noise, "std_at") else noise.std
            rows[(name, ts)] = (
                reading,
                std,
                over_seeds(values, diverged, out["bound"]),
                over_seeds(ratio, diverged, ROBUST),
                free[ts],
            )
    out["rows"] = rows
    return out


def study(ctx: Context) -> dict:
    return ctx.study("noise", lambda: _study(ctx))


def section(ctx: Context) -> str:
    s = study(ctx)
    head = [
        "noise",
        "on",
        "Ts [ms]",
        "std per sample [m]",
        f"noise-free {METRIC} [m]",
        f"{METRIC} [m], 95 % t interval",
        "tracks",
        "noisy / noise-free",
        f"robust (≤ {ROBUST:g}×)",
    ]
    body = []
    for (name, ts), (reading, std, track, ratio, free) in s["rows"].items():
        body.append(
            [
                name,
                reading,
                f"{ts * 1e3:g}",
                num(std, 4),
                num(free),
                track.text(),
                track.verdict,
                ratio.interval.text(".3g"),
                ratio.verdict,
            ]
        )
    undecided = sum(
        v[2].verdict.startswith("undecided") + v[3].verdict.startswith("undecided")
        for v in s["rows"].values()
    )
    second = (
        ""
        if has("on")
        else " **The second reading is not run**: it needs the scenario key `noise.on: "
        "measurement | reference`, which this version does not have; the rows above are the "
        "first reading (the noise on the measured position, docs/model.md §5)."
    )
    density = (
        "`noise.density`"
        if has("density")
        else "noise.std set to q/√Ts at each Ts (what a `noise.density` key would do)"
    )
    t0, t1 = s["window"]
    return "\n\n".join(
        [
            "### Noise: its power across sample times, and where it enters",
            f"{NOISE.cell()} The lab's reading puts it on the measured position, std "
            f"{s['sigma']:g} m per sample at the preset's Ts; that is an amplitude density q = σ "
            f"√Ts = {s['q']:.4g} m √s. With {gains(ctx.good)}, {ctx.seeds} seeds, the plant step "
            f"held at {min(SAMPLE_TIMES) * 1e3:g} ms, {METRIC} over [{t0:g}, {t1:g}] s: at each Ts "
            f"the paper's σ per sample, and the density q ({density}). Tracks: the t interval "
            f"below {pct(FOLLOWS)} of rms(y_d) ({num(s['bound'])} m); robust: the ratio to the "
            f"noise-free run at the same Ts below {ROBUST:g}.{second} {undecided} verdicts here "
            f"are undecided at {ctx.seeds} seeds.",
            "<br>".join(code(c) for c in s["commands"]),
            table(head, body, "llrrrllll"),
        ]
    )


def second_reading(ctx: Context) -> tuple[str, str] | None:
    """(the ratio's text, the robust verdict) under the second reading at the preset's Ts, for
    the claim table; None when the scenario has no `noise.on`."""
    if not has("on"):
        return None
    s = study(ctx)
    ts = ctx.scenario("paper-noisy").simulation.sample_time
    row = s["rows"].get(("on y_d, σ per sample", ts))
    if row is None:
        return None
    _, _, _, ratio, _ = row
    return f"noisy / noise-free {ratio.interval.text('.3g')}", ratio.verdict
