"""Leakage and dead zone (estimator.leakage, estimator.deadzone: docs/estimators.md, `adaptive`):
do the textbook robustness fixes of an adaptive law cure the noisy loop's long-horizon divergence?

Each is a sweep of the noisy example with the best gains found (Context.good) over a few values,
with the report's seeds, over the short and the long horizon (the maps' windows). Besides the
tracking error, each run's switching gain ε̂_T is read from its results file (kept with
output.every = EVERY, which thins the record only: the metrics use every sample): its value at the
end and how much it grew over the second half of the run (settled: by at most SETTLED of its final
value). The error is given as the mean ± the half width of its 95 % t interval, and a value
tracks by the maps' criterion (frictionlab.report.maps).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from frictionlab.figures.maps import seconds
from frictionlab.report import measures
from frictionlab.report.context import Context
from frictionlab.report.criteria import FOLLOWS, gains, over_seeds
from frictionlab.report.maps import METRIC, reference_rms, tick, window_overrides
from frictionlab.report.markdown import code, num, pct, table
from frictionlab.store.results import load_run

LEAKAGE = (0, 0.01, 0.1, 1, 10)  # [1/s]
DEADZONE = (0, 1, 2, 3, 5)  # multiples of the noise std σ [m]
EVERY = 100  # the kept results files' thinning (0.1 s at Ts = 1 ms)
EPS = "estimator/epsilon"
# ε̂_T settled: it grew by at most this share of its final value over the second half of the run
# (with a leakage ε̂_T tends to a bound; this says whether a run has reached it)
SETTLED = 0.01


def values(ctx: Context, name: str) -> tuple[str, ...]:
    if name == "leakage":
        return tuple(f"{v:g}" for v in LEAKAGE)
    sigma = ctx.scenario("paper-noisy").noise.std
    return tuple(f"{m * sigma:g}" for m in DEADZONE)


def run_sweep(ctx: Context, name: str, long: bool):
    """(sweep, command, window, rms(y_d) over it) of estimator.`name` over its values."""
    horizon, window = window_overrides(ctx.scenario("paper-noisy"), ctx.horizon, long)
    extra = (*ctx.good, f"output.every={EVERY}", *horizon)
    grid = f"estimator.{name}=" + ",".join(values(ctx, name))
    key = f"{name}-paper-noisy-{window[1]:g}s"
    sweep, command = ctx.sweep(key, "paper-noisy", [grid], extra, ctx.seeds, keep=True)
    return sweep, command, window, reference_rms(ctx.scenario("paper-noisy", *extra), *window)


def epsilon(path: str) -> tuple[float, float]:
    """(ε̂_T at the end [m/s], its growth over the second half / its final value) of a kept run."""
    run = load_run(Path(path))
    end = float(run.signals["time"][-1])
    last = measures.value_at(run, EPS, end)
    mid = measures.value_at(run, EPS, 0.5 * end)
    return last, (last - mid) / last if last > 0 else math.nan


def rows(ctx: Context, name: str, long: bool) -> tuple[list[dict], str, tuple, float]:
    """Per value: runs, diverged, first divergence, mean error and its t half width, mean ε̂_T and
    growth."""
    sweep, command, window, ref = run_sweep(ctx, name, long)
    t = sweep.table
    out = []
    for value in sweep.axes[0].values:
        r = t[t[f"estimator.{name}"] == value]
        ok = r[r["status"] != "diverged"]
        eps = [epsilon(p) for p in ok["results"]]
        err = ok[METRIC].to_numpy(dtype=float)
        div = r.loc[r["status"] == "diverged", "diverged_at"]
        out.append(
            {
                "value": float(value),
                "runs": len(r),
                "diverged": len(div),
                "first": float(div.min()) if len(div) else math.nan,
                "mean": float(err.mean()) if err.size else math.nan,
                "half": over_seeds(list(err), 0, FOLLOWS * ref).interval.half_width,
                "eps": float(np.mean([e for e, _ in eps])) if eps else math.nan,
                "growth": float(np.mean([g for _, g in eps])) if eps else math.nan,
                "tracks": over_seeds(list(err), len(div), FOLLOWS * ref).verdict == "holds",
            }
        )
    return out, command, window, ref


def _cells(r: dict) -> list[str]:
    state = (
        "ok"
        if not r["diverged"]
        else f"{r['diverged']}/{r['runs']} div. (first {seconds(r['first'])})"
    )
    err = (
        "—"
        if not math.isfinite(r["mean"])
        else num(r["mean"]) + (f" ± {num(r['half'], 2)}" if math.isfinite(r["half"]) else "")
    )
    if r["tracks"]:
        err = f"**{err}**"
    return [state, err, num(r["eps"]), pct(r["growth"])]


def verdict(name: str, short: list[dict], long: list[dict], horizon: float) -> str:
    """Whether a nonzero value cures the long-horizon divergence, from the numbers."""
    on = [r for r in long if r["value"] > 0]
    cured = [r for r in on if not r["diverged"] and r["tracks"]]
    survive = [r for r in on if not r["diverged"]]
    base = next((r for r in long if r["value"] == 0), None)
    head = ""
    if base is not None and base["diverged"]:
        head = (
            f"without it {base['diverged']} of {base['runs']} seeds diverge within {horizon:g} s; "
        )
    if cured:
        bounded = [r for r in cured if math.isfinite(r["growth"]) and r["growth"] <= SETTLED]
        return head + (
            f"**{name} = {', '.join(tick(r['value']) for r in cured)} cures it**: every seed "
            f"runs {horizon:g} s and tracks"
            + (
                f", and ε̂_T stays bounded with {', '.join(tick(r['value']) for r in bounded)}"
                if bounded
                else ", though ε̂_T still grows"
            )
        )
    if survive:
        return head + (
            f"**{name} does not cure it**: with {', '.join(tick(r['value']) for r in survive)} "
            f"every seed runs {horizon:g} s, but the loop does not track"
        )
    first = [r["first"] for r in on if math.isfinite(r["first"])]
    return head + (
        f"**{name} does not cure it**: with every value tried some seeds diverge within "
        f"{horizon:g} s (each value's first divergence comes between {seconds(min(first))} "
        f"and {seconds(max(first))})"
        if first
        else f"**{name}: no value tried runs**"
    )


def sentence(text: str) -> str:
    """`text` with its first letter upper-case (markup before it left alone) and a full stop."""
    i = next((i for i, ch in enumerate(text) if ch.isalpha()), 0)
    return text[:i] + text[i : i + 1].upper() + text[i + 1 :] + "."


def part(ctx: Context, name: str, unit: str, title: str, note: str) -> str:
    short, c_short, w_short, _ = rows(ctx, name, False)
    long, c_long, w_long, _ = rows(ctx, name, True)
    head = [f"{name} [{unit}]"]
    for w in (w_short, w_long):
        span = f"{w[1]:g} s"
        head += [
            f"{span}: runs",
            f"{span}: {METRIC} [m]",
            f"{span}: ε̂_T end [m/s]",
            f"{span}: ε̂_T growth",
        ]
    body = [[tick(a["value"])] + _cells(a) + _cells(b) for a, b in zip(short, long)]
    return "\n\n".join(
        [
            f"#### {title} (estimator.{name})",
            note,
            f"{code(c_short)}<br>{code(c_long)}",
            table(head, body, "r" + "lrrr" * 2),
            sentence(verdict(name, short, long, w_long[1])),
        ]
    )


def section(ctx: Context) -> str:
    """### Leakage and dead zone."""
    sigma = ctx.scenario("paper-noisy").noise.std
    _, window = window_overrides(ctx.scenario("paper-noisy"), ctx.horizon, True)
    return "\n\n".join(
        [
            "### Leakage and dead zone",
            f"The noisy example (noise std σ = {sigma:g} m, {ctx.seeds} seeds) with the best "
            f"gains found ({gains(ctx.good)}) and one of the two robustness modifications of "
            "the filter's adaptation that are not in the paper. Per value: the runs (how many "
            f"seeds diverged, and the first divergence time), {METRIC} mean ± the half width of "
            "its 95 % t interval over the seeds that did not diverge (bold: tracks, the maps' "
            "criterion), the switching gain ε̂_T at the end (mean) and its growth over the second "
            f"half of the run as a share of its final value (settled: at most {pct(SETTLED)}; "
            "without leakage ε̂_T − ε̂_T(0) is the total variation of θ̂_T over γ, docs/model.md "
            f"§3). The error windows are the maps'; the long horizon is {window[1]:g} s.",
            part(
                ctx,
                "leakage",
                "1/s",
                "Leakage",
                "ε̂_T' = |e_T| − leakage·ε̂_T (σ-modification): bounds ε̂_T at about "
                "max|e_T| / leakage.",
            ),
            part(
                ctx,
                "deadzone",
                "m",
                "Dead zone",
                f"No adaptation of θ̂_T and ε̂_T while |e_T| < deadzone; the values are "
                f"{', '.join(str(m) for m in DEADZONE)} × σ.",
            ),
        ]
    )
