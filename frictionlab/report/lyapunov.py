"""Lyapunov functions as signals (frictionlab.studies.lyapunov): the filter's V1 and the
compensator's V2 along the full-state loop, the position-only loop with the best gains and with
the published ones; where the filter error breaks V2; the lab's claim row on V2.

The runs record every sample (output.every = 1) and start the compensator's filter at the e_f(0)
that makes eq. 17's z̃ equal z − ẑ (frictionlab.studies.lyapunov.consistent_filter; the presets'
e_f(0) = 0 leaves them apart by that much times e^{−ρt}, which V2 would show as a transient that is
no property of the law). The reference weights k* are the full-state run's trajectory weights
(frictionlab.studies.basis.trajectory_weights), one k* for every run.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from frictionlab.figures.curves import Curve, Panel, curves_figure
from frictionlab.report.context import Context
from frictionlab.report.criteria import LAB, Claim, gains, status
from frictionlab.report.markdown import code, num, pct, table
from frictionlab.studies import basis
from frictionlab.studies import lyapunov as lf

EVERY = "output.every=1"
BREAK = 0.1  # a sample breaks V2 when its rate exceeds the bound by this share of the terms' scale


@dataclass
class Series:
    label: str
    command: str
    status: str
    v2: lf.CompensatorLyapunov
    v1: lf.FilterLyapunov | None


def study(ctx: Context) -> list[Series]:
    return ctx.study("lyapunov", lambda: _study(ctx))


def _study(ctx: Context) -> list[Series]:
    consistent = f"controller.initial.filter={lf.consistent_filter(ctx.scenario('full-state'))!r}"
    cases = [
        ("full state (true velocity)", "full-state", ()),
        (f"position only, {gains(ctx.good)}", "paper", ctx.good),
        ("position only, published gains", "paper", ()),
    ]
    full = ctx.run("full-state", EVERY, consistent)
    weights = basis.trajectory_weights(full, full.signals["time"] >= 0)
    part = lf.storage(ctx.scenario("full-state"))
    out = []
    for label, preset, extra in cases:
        run = ctx.run(preset, *extra, EVERY, consistent)
        v1 = None
        if preset == "paper":
            v1 = lf.filter_function(run, *lf.measured_bounds(run))
        out.append(
            Series(
                label,
                ctx.command(preset, *extra, EVERY, consistent),
                status(run),
                lf.compensator(run, weights, part),
                v1,
            )
        )
    ctx.results["lyapunov-weights"] = weights
    return out


def _amount(x: float) -> str:
    """An excess: a number, or ∞ once the run has blown up."""
    return "∞ (the run blows up)" if x == math.inf else num(x)


def _first_break(v2: lf.CompensatorLyapunov) -> float:
    b = v2.beyond(BREAK)
    return float(v2.time[np.argmax(b)]) if b.any() else math.nan


def _drop(v2: lf.CompensatorLyapunov) -> float:
    return float(v2.value[0] - v2.value[-1])


def claim(ctx: Context) -> Claim:
    """The lab's row: V2 (reconstructed; the paper prints none) non-increasing up to the
    approximation error in the full-state loop, and in the position-only loop."""
    series = study(ctx)
    parts, ok = [], []
    for s in series:
        excess, drop = float(s.v2.excess[-1]), _drop(s.v2)
        ok.append(excess <= 0.01 * abs(drop) if drop > 0 else False)
        first = _first_break(s.v2)
        parts.append(
            f"{s.label} ({s.status}): V2 {num(s.v2.value[0])} → {num(s.v2.value[-1])}, risen "
            f"{_amount(excess)} above its bound in all"
            + (f", first at t = {first:.3g} s" if math.isfinite(first) else "")
        )
    full_ok, rest = ok[0], ok[1:]
    if full_ok and not any(rest):
        verdict = (
            "**holds** for the full-state loop (V2 rises above its bound by less than 1 % of its "
            "drop: the sampling's residue); **fails** for the position-only loop: the filter "
            "error ε = v̂ − v breaks it"
        )
    elif full_ok and all(rest):
        verdict = "**holds**, the position-only loop included"
    else:
        verdict = "**fails**" + ("" if full_ok else " even for the full-state loop")
    return Claim(
        "The compensator's Lyapunov function V2 = ½z̃² + (k1/2γ_k)|k* − k̂|² + k1 xᵀPx "
        "(reconstructed from eqs. 20, 24, 25; the paper prints none) does not increase beyond "
        "its full-state bound −α|v|z̃² − k0(z̃ − Kx)² − z̃ε_f|v|ẑ",
        "; ".join(parts),
        [s.command for s in series],
        "the integral of V2's rise above the bound ≤ 1 % of V2's drop over the run "
        "(frictionlab.studies.lyapunov.compensator)",
        verdict,
        whose=LAB,
    )


def section(ctx: Context) -> str:
    """## Lyapunov functions: V1 and V2 as signals, and where the filter error breaks V2."""
    series = study(ctx)
    weights = ctx.results["lyapunov-weights"]
    part = lf.storage(ctx.scenario("full-state"))
    panels = [
        Panel(
            "V1, the filter's Lyapunov function (Lemma 1)",
            "V1",
            [
                Curve(s.label, np.arange(s.v1.value.size) * s.v1.ts, s.v1.value)
                for s in series
                if s.v1
            ],
            log=True,
        ),
        Panel(
            "V2, the compensator's (reconstructed)",
            "V2",
            [Curve(s.label, np.append(s.v2.time, s.v2.time[-1]), s.v2.value) for s in series],
            log=True,
        ),
        Panel(
            "∫ max(0, V2' − full-state bound) dt: where the filter error breaks V2",
            "excess",
            [Curve(s.label, s.v2.time, s.v2.excess) for s in series],
            log=True,
        ),
    ]
    img = ctx.figure("lyapunov", curves_figure(panels))
    rows = []
    for s in series:
        b = s.v2.beyond(BREAK)
        windows = _windows(s.v2)
        v1_text = "—"
        if s.v1 is not None:
            v1_text = (
                f"{num(s.v1.value[0])} → {num(s.v1.value[-1])}; {int(s.v1.beyond.sum())} samples "
                "beyond the tolerance"
            )
        rows.append(
            [
                s.label,
                s.status,
                v1_text,
                f"{num(s.v2.value[0])} → {num(s.v2.value[-1])}",
                _amount(float(s.v2.excess[-1])),
                pct(float(b.mean())),
                windows,
            ]
        )
    return "\n\n".join(
        [
            "## Lyapunov functions as signals",
            "Lemma 1's V1 of the filter and a Lyapunov function V2 of the compensator, computed "
            "at every sample from the run (frictionlab.studies.lyapunov; the plant's true z and "
            "v, which only the simulation knows). V1 = ½(e_T² + (θ̂_T − θ_T0)²/γ + (ε̂_T − "
            "ε_T0)²) with θ_T0, ε_T0 from the step means of y_m. V2 = ½z̃² + (k1/2γ_k)|k* − k̂|² + "
            "k1 xᵀPx, z̃ = z − ẑ, x = (e, e_f*) the state of eq. 24, P the storage of the KYP "
            f"lemma for δ = k0/k1 (P = [[{part.p[0, 0]:.5g}, {part.p[0, 1]:.5g}], "
            f"[{part.p[1, 0]:.5g}, {part.p[1, 1]:.5g}]], K = ({part.k[0]:.4g}, {part.k[1]:.4g})); "
            "with the true velocity, V2' = −α(v)|v|z̃² − k0(z̃ − Kx)² − z̃ε_f(v)|v|ẑ, ε_f = α − "
            "k*ᵀζ the expansion's error. k* = ("
            + ", ".join(f"{w:.4g}" for w in weights)
            + ") 1/m: the full-state run's trajectory fit of eq. 20's α(v)|v|z. The runs start "
            "the compensator's filter at the e_f(0) for which eq. 17's z̃ is z − ẑ.",
            "<br>".join(code(s.command) for s in series),
            f"![V1, V2 and V2's excess over its full-state bound]({img})",
            table(
                [
                    "run",
                    "status",
                    "V1 start → end",
                    "V2 start → end",
                    "V2's rise above the bound",
                    f"samples where V2' exceeds it by > {pct(BREAK)} of its terms",
                    "rise above the bound per window",
                ],
                rows,
                "llllrrl",
            ),
            "In the full-state loop V2 follows its bound: it decreases except where the "
            "expansion's error term z̃ε_f|v|ẑ is negative, and its rise above the bound is the "
            "sampling's residue. In the position-only loop ẑ, e_f and k̂ are driven by v̂: V2' "
            "gains the terms of eqs. 29–30 in ε = v̂ − v, and the bound no longer holds — the "
            "paper gives no Lyapunov function there (Sec. 4.2 states no stability result).",
        ]
    )


def _windows(v2: lf.CompensatorLyapunov) -> str:
    """The rise above the bound over [0, 10), [10, 100) and the rest of the run."""
    t, excess = v2.time, v2.excess
    edges = [0.0, 10.0, 100.0, float(t[-1]) + 1.0]
    parts = []
    for a, b in itertools.pairwise(edges):
        inside = (t >= a) & (t < b)
        if not inside.any():
            continue
        idx = np.flatnonzero(inside)
        before = excess[idx[0] - 1] if idx[0] > 0 else 0.0
        rise = float(excess[idx[-1]] - before) if math.isfinite(excess[idx[-1]]) else math.inf
        parts.append(f"[{a:g}, {min(b, float(t[-1])):.4g}): {_amount(rise)}")
    return "; ".join(parts)
