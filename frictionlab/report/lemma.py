"""The claim table's rows on Lemma 1 (Sec. 2), the adaptive differential filter, judged by what
the lemma says: its Lyapunov function V1 does not increase (noise-free, within the sampled
identity's tolerance: frictionlab.studies.lyapunov), θ̂_T → θ_T once ė_T → 0, and the signals are
bounded by the proof's own bound; and, as the lab's addition, what V1 does under noise. The
criteria are in frictionlab.report.criteria."""

from __future__ import annotations

import math

import numpy as np

from frictionlab.loop.run import Run
from frictionlab.loop.simulate import simulate
from frictionlab.report import measures
from frictionlab.report.context import Context
from frictionlab.report.criteria import (
    FOLLOWS,
    LAB,
    LEMMA_SIGNAL,
    Claim,
    gains,
    judged,
    status,
)
from frictionlab.report.markdown import num, pct
from frictionlab.report.paper import LEMMA, LEMMA_BOUNDED, LEMMA_PART_2
from frictionlab.studies import lyapunov
from frictionlab.studies.statistics import mean_interval, wilson

EVERY = "output.every=1"  # V1's increments need every sample
FINE = 10  # the sample time divided by this for the ε̂_T growth at Ts/10 (docs/model.md §3)


def _open_loop(ctx: Context):
    """(estimate, source) of the published filter on the lemma's open-loop signal."""
    result = ctx.estimation(LEMMA_SIGNAL)
    est = next(e for e in result.estimates if e.variant.label == "adaptive")
    return est, result.source


def _open_v1(ctx: Context) -> lyapunov.FilterLyapunov:
    est, src = _open_loop(ctx)
    p = est.parameters
    i = est.internals
    bounds = lyapunov.step_bounds(src.position, src.sample_time)
    return lyapunov.filter_samples(
        i["filter_error"],
        i["theta"],
        i["epsilon"],
        src.position,
        float(p["k"]),
        float(p["gamma"]),
        src.sample_time,
        *bounds,
    )


def _closed_v1(run: Run) -> lyapunov.FilterLyapunov:
    return lyapunov.filter_function(run, *lyapunov.measured_bounds(run))


def _describe(name: str, f: lyapunov.FilterLyapunov, run: Run | None = None) -> str:
    budget, allowed = f.l2_budget
    where = f" ({status(run)})" if run is not None and run.diverged else ""
    return (
        f"{name}{where}: θ_T0 = {num(f.theta0)}, ε_T0 = {num(f.eps0)} m/s; V1 {num(f.value[0])} "
        f"→ {num(f.value[-1])}, rose at {f.rises:,} of {f.increase.size:,} samples, "
        f"{int(f.beyond.sum())} beyond the tolerance; k Σ e_T² Ts = {num(budget)} ≤ "
        f"{num(allowed)}"
    )


def decrease(ctx: Context) -> Claim:
    """Lemma 1: V1 non-increasing, noise-free, on the open-loop signal (published gains) and in
    the closed loop (published gains up to the divergence, the best gains over the horizon)."""
    pub, good = ctx.run("paper", EVERY), ctx.run("paper", *ctx.good, EVERY)
    cases = [
        (f"open loop on {LEMMA_SIGNAL}, published gains", _open_v1(ctx), None),
        ("closed loop, published gains", _closed_v1(pub), pub),
        (f"closed loop, {gains(ctx.good)}", _closed_v1(good), good),
    ]
    ok = [f.non_increasing and f.l2_budget[0] <= f.l2_budget[1] for _, f, _ in cases]
    identity = max(float(np.max(np.abs(f.residual)) / np.max(f.value)) for _, f, _ in cases)
    measured = (
        "; ".join(_describe(n, f, r) for n, f, r in cases)
        + f". The sampled identity holds to {identity:.1e} of V1 in every run. V1 does not "
        "increase while the loop diverges: the lemma is about the filter given a signal with a "
        "bounded derivative, not about the loop"
    )
    verdict = "**holds** (noise-free)" if all(ok) else f"**fails** in {ok.count(False)} runs"
    return Claim(
        LEMMA.cell(),
        measured,
        [
            f"frictionlab estimate {ctx.signal_shown(LEMMA_SIGNAL)} -e adaptive",
            ctx.command("paper", EVERY),
            ctx.command("paper", *ctx.good, EVERY),
        ],
        "V1 = ½(e_T² + (θ̂_T − θ_T0)²/γ + (ε̂_T − ε_T0)²) with θ_T0, ε_T0 the centre and "
        "half-range of the step means of y_m (the hypothesis |θ_T − θ_T0| ≤ ε_T0, tightest): V1 "
        "non-increasing at every sample within the sampled identity's tolerance ½Ts²(r_j² + "
        "(γ+1)e_j²) (forward Euler's excess), and e_T ∈ L2: k Σ e_T² Ts ≤ V1(0) + Σ tolerance",
        verdict,
    )


def _share_beyond(
    ctx: Context, name: str, extra: tuple[str, ...], seed: int
) -> tuple[float, float]:
    """(share of samples where V1 rose beyond its tolerance, ε̂_T's growth rate over the second
    half [m/s per s]) of one noisy run, with θ_T0, ε_T0 from the plant's velocity."""
    run = simulate(ctx.scenario(name, *extra, EVERY, f"noise.seed={seed}"))
    if run.diverged:
        return math.nan, math.nan
    f = lyapunov.filter_function(run, *lyapunov.velocity_bounds(run))
    end = float(run.signals["time"][-1])
    rate = measures.growth_rate(run, "estimator/epsilon", 0.5 * end, end)
    return float(f.beyond.mean()), rate


def noisy(ctx: Context) -> Claim:
    """The lab's addition: V1 under the paper's noise, with θ_T0, ε_T0 from the true velocity
    (the signal the lemma would need) over the report's seeds."""
    first = ctx.scenario("paper-noisy").noise.seed
    seeds = range(first, first + ctx.seeds)
    values = ctx.study(
        "lemma-noisy", lambda: [_share_beyond(ctx, "paper-noisy", ctx.good, s) for s in seeds]
    )
    shares = [v[0] for v in values]
    rates = [v[1] for v in values]
    failing = sum(1 for s in shares if math.isfinite(s) and s > 0)
    runs = sum(1 for s in shares if math.isfinite(s))
    share = mean_interval(shares)
    rate = mean_interval(rates)
    sigma = ctx.scenario("paper-noisy").noise.std
    proportion = wilson(runs - failing, runs) if runs else None
    measured = (
        f"{gains(ctx.good)}, noise std {sigma:g} m, {runs} seeds: V1 rose beyond its tolerance in "
        f"{failing} of {runs} seeds, at {pct(share.value)} of the samples (95 % t interval "
        f"{pct(share.low)}–{pct(share.high)}); ε̂_T grows by {rate.text('.3g', 'm/s per s')} over "
        f"the second half (|e_T| ≈ |noise|: σ √(2/π) = {num(sigma * math.sqrt(2 / math.pi))}). "
        "With the step means of y_m instead, ε_T0 is the noise's difference quotient and V1 is "
        "non-increasing but vacuous"
    )
    ok = failing == 0 and runs > 0
    verdict = (
        "**holds**"
        if ok
        else f"**fails** under noise: the filter's input has no bounded derivative, so the lemma "
        f"does not apply (V1 non-increasing in {runs - failing} of {runs} seeds"
        + (
            f", Wilson 95 % {pct(proportion.low)}–{pct(proportion.high)})"
            if proportion is not None
            else ")"
        )
    )
    return Claim(
        "Lemma 1 under the paper's noise: V1 non-increasing with the hypothesis taken on the "
        "true velocity",
        measured,
        [
            ctx.command("paper-noisy", *ctx.good, EVERY)
            + f" (seeds {first}…{first + ctx.seeds - 1})"
        ],
        "V1 with θ_T0, ε_T0 from the plant's velocity: non-increasing within its tolerance in "
        "every seed",
        verdict,
        whose=LAB,
    )


def _sliding_error(theta, v, sl) -> float:
    base = measures.rms(v[sl])
    return measures.rms(theta[sl] - v[sl]) / base if base > 0 else math.nan


def sliding(ctx: Context) -> Claim:
    """Lemma 1's θ̂_T → θ_T: open loop with the published gains, closed loop with good ones (the
    Euler filter's sampled band, and the exact filter, whose e_T is 0 while it slides)."""
    est, src = _open_loop(ctx)
    t, v = src.time, src.velocity
    assert v is not None
    result = ctx.estimation(LEMMA_SIGNAL)
    after = t >= t[0] + result.skip
    th, eps, e = (est.internals[k] for k in ("theta", "epsilon", "filter_error"))
    sl = after & (np.abs(e) <= 2.0 * eps * src.sample_time)
    open_err = _sliding_error(th, v, sl) if sl.any() else math.nan
    open_ok = bool(open_err <= FOLLOWS)
    span = float(np.ptp(th[sl])) if sl.any() else math.nan
    gap = float(np.max(np.abs(th[sl] - v[sl]))) if sl.any() else math.nan

    clean = ctx.run("paper", *ctx.good)
    mask, where = judged(clean)
    csl = measures.sliding(clean, mask)
    s = clean.signals
    closed_err = (
        _sliding_error(s["velocity_estimate"], s["velocity"], csl) if csl.any() else math.nan
    )
    closed_ok = not clean.diverged and bool(closed_err <= FOLLOWS)
    exact = ctx.run("paper", *ctx.good, "estimator.discretisation=exact")
    xs = exact.signals
    xmask, _ = judged(exact)
    xsl = xmask & (xs["estimator/filter_error"] == 0.0)
    mismatch = (
        float(np.max(np.abs(xs["velocity_estimate"][xsl] - xs["velocity"][xsl])))
        if xsl.any()
        else math.nan
    )
    eps_there = float(np.max(xs["estimator/epsilon"][xsl])) if xsl.any() else math.nan
    measured = (
        f"open loop on {src.name} (published gains): sliding {pct(sl.sum() / max(after.sum(), 1))} "
        f"of the samples after {result.skip:g} s; there θ̂_T spans "
        f"{num(span)} m/s while y' spans {num(float(np.ptp(v[after])))} m/s, "
        f"max|θ̂_T − y'| = {num(gap)} m/s, carried by ε̂_T = {num(float(eps[-1]))} m/s at the "
        f"end: rms(θ̂_T − y') = {pct(open_err)} of rms(y'). Closed loop, {gains(ctx.good)}, "
        f"noise-free: sliding {pct(csl.sum() / max(mask.sum(), 1))} of {where}, "
        f"rms(v̂ − v) there {pct(closed_err)} of rms(v). With the exact discretisation e_T is 0 "
        f"while the filter slides ({pct(xsl.sum() / max(xmask.sum(), 1))} of {where}): there "
        f"max|θ̂_T − y'| = {num(mismatch)} m/s against ε̂_T ≤ {num(eps_there)} m/s — the proof "
        "drops −ε̂_T sgn(e_T), which carries θ̂_T − θ_T while e_T ≡ 0"
    )
    stops = bool(span <= FOLLOWS * float(np.ptp(v[after])))  # θ̂_T all but still
    why = (
        f": while the filter slides θ̂_T spans {pct(span / float(np.ptp(v[after])))} of y''s "
        "range, and the switching term carries the mismatch"
        if stops
        else ""
    )
    if open_ok:
        verdict = "**holds**"
    elif closed_ok:
        verdict = (
            f"**fails** with the published gains{why}; holds only with the best gains found "
            f"({gains(ctx.good)}, noise-free), where the mismatch is small but not 0"
        )
    else:
        verdict = f"**fails**{why}"
    return Claim(
        LEMMA_PART_2.cell(),
        measured,
        [
            f"frictionlab estimate {ctx.signal_shown(LEMMA_SIGNAL)} -e adaptive",
            ctx.command("paper", *ctx.good),
            ctx.command("paper", *ctx.good, "estimator.discretisation=exact"),
        ],
        f"over the samples where the filter slides (Euler: |e_T| ≤ 2 ε̂_T Ts; exact: e_T = 0): "
        f"rms(θ̂_T − y') ≤ {pct(FOLLOWS)} of rms(y')",
        verdict,
    )


def _growth(run: Run, t0: float, t1: float) -> tuple[float, float, float]:
    """(ε̂_T(t0), ε̂_T(t1), TV(y') over [t0, t1] / γ) from the recorded samples."""
    s = run.signals
    t = s["time"]
    inside = (t >= t0) & (t <= t1)
    tv = float(np.sum(np.abs(np.diff(s["velocity"][inside]))))
    gamma = float(run.scenario.estimator.gamma)  # type: ignore[attr-defined]
    return (
        measures.value_at(run, "estimator/epsilon", t0),
        measures.value_at(run, "estimator/epsilon", t1),
        tv / gamma,
    )


def bounded(ctx: Context) -> Claim:
    """Lemma 1's θ̃_T, ε̃_T ∈ L∞, with the proof's bounds; and why ε̂_T grows noise-free."""
    pub, good = ctx.run("paper", EVERY), ctx.run("paper", *ctx.good, EVERY)
    cases = [
        (f"open loop on {LEMMA_SIGNAL}, published gains", _open_v1(ctx)),
        ("closed loop, published gains", _closed_v1(pub)),
        (f"closed loop, {gains(ctx.good)}", _closed_v1(good)),
    ]
    parts, oks = [], []
    for name, f in cases:
        top, bound = f.epsilon_bound
        oks.append(top <= bound)
        parts.append(f"{name}: max ε̂_T = {num(top)} ≤ ε_T0 + √(2V1(0)) = {num(bound)} m/s")
    s = good.signals
    identity = float(
        np.max(
            np.abs(
                s["estimator/epsilon"]
                - s["estimator/epsilon"][0]
                - np.concatenate([[0.0], np.cumsum(np.abs(np.diff(s["estimator/theta"])))])
                / float(good.scenario.estimator.gamma)  # type: ignore[attr-defined]
            )
        )
    )
    end = ctx.horizon
    t0 = 0.5 * end
    ts = ctx.scenario("paper").simulation.sample_time
    fine = ctx.run("paper", *ctx.good, f"simulation.sample_time={ts / FINE!r}")
    growth = []
    for label, run in ((f"Ts = {ts * 1e3:g} ms", good), (f"Ts = {ts / FINE * 1e3:g} ms", fine)):
        a, b, tv = _growth(run, t0, end)
        growth.append(
            f"{label}: ε̂_T {num(a)} → {num(b)} m/s over [{t0:g}, {end:g}] s, growth {num(b - a)} "
            f"against TV(y')/γ = {num(tv)}"
        )
    measured = (
        "; ".join(parts)
        + f". Noise-free ε̂_T still grows, and not by the sampling: ε̂_T − ε̂_T(0) = TV(θ̂_T)/γ "
        f"(to {identity:.1e} m/s in the run), "
        + "; ".join(growth)
        + " — the same at Ts/10 (docs/model.md §3)"
    )
    verdict = "**holds** (noise-free)" if all(oks) else "**fails**"
    return Claim(
        LEMMA_BOUNDED.cell(),
        measured,
        [
            f"frictionlab estimate {ctx.signal_shown(LEMMA_SIGNAL)} -e adaptive",
            ctx.command("paper", EVERY),
            ctx.command("paper", *ctx.good, EVERY),
            ctx.command("paper", *ctx.good, f"simulation.sample_time={ts / FINE!r}"),
        ],
        "bounded as the proof bounds them: ε̂_T ≤ ε_T0 + √(2 V1(0)) at every sample (from V1(t) "
        "≤ V1(0)); the lemma does not say ε̂_T settles",
        verdict,
    )
