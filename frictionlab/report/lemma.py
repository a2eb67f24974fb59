"""The claim table's rows on Lemma 1 (Sec. 2), the adaptive differential filter: its error e_T
converges to 0, θ̂_T → θ_T once it does, and its signals (the switching gain ε̂_T) stay bounded.
The criteria are in frictionlab.report.criteria."""

from __future__ import annotations

import math

import numpy as np

from frictionlab.report import measures
from frictionlab.report.context import Context
from frictionlab.report.criteria import (
    DECAY,
    DECAY_FIRST,
    DECAY_RUN,
    FOLLOWS,
    LEMMA_SIGNAL,
    SETTLED,
    Claim,
    gains,
    judged,
    status,
)
from frictionlab.report.markdown import num, pct, times


def _decay_verdict(ctx: Context, pub, runs, threshold: float) -> str:
    """The e_T → 0 verdict at `threshold` (max|e_T| last tenth / first tenth)."""
    oks = [not r.diverged and last <= threshold * first for r, first, last in runs]
    if pub.diverged and oks[0] and not oks[1]:
        sigma = runs[1][0].scenario.noise.std
        return (
            f"**fails** with the published gains (the loop diverges); holds only without noise "
            f"({gains(ctx.good)}); under noise max|e_T| stays at {num(runs[1][2] / sigma, 2)} σ"
        )
    if oks[0] and oks[1]:
        return "**holds** with " + gains(ctx.good) + (" only" if pub.diverged else "")
    return "**fails**"


def filter_error(ctx: Context) -> Claim:
    clean, noisy = ctx.run("paper", *ctx.good), ctx.run("paper-noisy", *ctx.good)
    pub = ctx.run("paper")
    parts, runs = [], []
    for name, run in (("noise-free", clean), (f"noise std {noisy.scenario.noise.std:g} m", noisy)):
        first, last = measures.final_decay(run, "estimator/filter_error")
        runs.append((run, first, last))
        parts.append(
            f"{name}: max|e_T| {num(first)} m in the first tenth, {num(last)} m in the last "
            f"({pct(last / first) if first > 0 else '—'})"
        )
    e_pub = measures.peak(pub, "estimator/filter_error", np.ones(pub.rows, dtype=bool))
    measured = (
        f"published gains: {status(pub)}, |e_T| up to {num(e_pub)} m; {gains(ctx.good)}: "
        + "; ".join(parts)
    )
    verdict = _decay_verdict(ctx, pub, runs, DECAY)
    first_verdict = _decay_verdict(ctx, pub, runs, DECAY_FIRST)
    seen = ctx.run("paper", *DECAY_RUN)
    a, b = measures.final_decay(seen, "estimator/filter_error")
    seen_text = f"{100 * b / a:.4g} %" if a > 0 and not seen.diverged else status(seen)
    return Claim(
        "Lemma 1 (Sec. 2): the filter error e_T = ŷ_T − y_m converges to 0",
        measured,
        [
            ctx.command("paper"),
            ctx.command("paper", *ctx.good),
            ctx.command("paper-noisy", *ctx.good),
        ],
        f"e_T → 0: max|e_T| over the last tenth ≤ {pct(DECAY)} of its max over the first tenth "
        f"(a threshold set after seeing data: it was {pct(DECAY_FIRST)} until the noise-free run "
        f"with {gains(DECAY_RUN)} over 300 s was seen to miss it — by this report's runs: "
        f"{seen_text} over {seen.scenario.simulation.duration:g} s; at {pct(DECAY_FIRST)} this "
        f"row reads: {first_verdict})",
        verdict,
    )


def _sliding_error(theta, v, sl) -> float:
    base = measures.rms(v[sl])
    return measures.rms(theta[sl] - v[sl]) / base if base > 0 else math.nan


def sliding(ctx: Context) -> Claim:
    """Lemma 1's θ̂_T → θ_T: open loop with the published gains, closed loop with good ones."""
    result = ctx.estimation(LEMMA_SIGNAL)
    est = next(e for e in result.estimates if e.variant.label == "adaptive")
    src = result.source
    t, v = src.time, src.velocity
    assert v is not None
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
    measured = (
        f"open loop on {src.name} (published gains): sliding {pct(sl.sum() / max(after.sum(), 1))} "
        f"of the samples after {result.skip:g} s; there θ̂_T spans "
        f"{num(span)} m/s while y' spans {num(float(np.ptp(v[after])))} m/s, "
        f"max|θ̂_T − y'| = {num(gap)} m/s, carried by ε̂_T = {num(float(eps[-1]))} m/s at the "
        f"end: rms(θ̂_T − y') = {pct(open_err)} of rms(y'). Closed loop, {gains(ctx.good)}, "
        f"noise-free: sliding {pct(csl.sum() / max(mask.sum(), 1))} of {where}, "
        f"rms(v̂ − v) there {pct(closed_err)} of rms(v)"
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
            f"({gains(ctx.good)}, noise-free)"
        )
    else:
        verdict = f"**fails**{why}"
    return Claim(
        "Lemma 1 (Sec. 2): once e_T → 0, θ̂_T → θ_T, i.e. v̂ → y'",
        measured,
        [
            f"frictionlab estimate {ctx.signal_shown(LEMMA_SIGNAL)} -e adaptive",
            ctx.command("paper", *ctx.good),
        ],
        f"over the samples in the sampled sliding mode |e_T| ≤ 2 ε̂_T Ts: rms(θ̂_T − y') ≤ "
        f"{pct(FOLLOWS)} of rms(y')",
        verdict,
    )


def switching_gain(ctx: Context) -> Claim:
    """ε̂_T' = |e_T| ≥ 0: bounded only if e_T vanishes."""
    clean, noisy = ctx.run("paper", *ctx.good), ctx.run("paper-noisy", *ctx.good)
    parts, oks, rates = [], [], []
    for name, run in (("noise-free", clean), ("noisy", noisy)):
        end = float(run.signals["time"][-1])
        mid = 0.5 * end
        e_mid = measures.value_at(run, "estimator/epsilon", mid)
        e_end = measures.value_at(run, "estimator/epsilon", end)
        rate = measures.growth_rate(run, "estimator/epsilon", mid, end)
        at = run.scenario.metrics.steady_after
        e_at = measures.value_at(run, "estimator/epsilon", at) if at < end else math.nan
        grew = (e_end - e_mid) / e_end if e_end > 0 else math.nan
        oks.append(not run.diverged and bool(grew <= SETTLED))
        rates.append(rate)
        at_text = f"{num(e_at)} m/s at {at:g} s, " if math.isfinite(e_at) else ""
        parts.append(
            f"{name}: ε̂_T = {at_text}{num(e_end)} m/s at {end:.4g} s, growing "
            f"{num(rate)} m/s per s over the second half"
        )
    sigma = noisy.scenario.noise.std
    predicted = sigma * math.sqrt(2 / math.pi)
    measured = (
        f"{gains(ctx.good)}: " + "; ".join(parts) + f". Under noise std σ = {sigma:g} m, "
        f"ε̂_T' = |e_T| ≈ |noise| averages σ √(2/π) = {num(predicted)} m/s per s"
    )
    if all(oks):
        verdict = "**holds**"
    elif oks[0]:
        verdict = "**fails** under noise: ε̂_T grows without bound; holds noise-free"
    else:
        ratio = rates[1] / rates[0] if rates[0] > 0 else math.inf
        verdict = (
            "**fails**: ε̂_T grows without bound under noise, and noise-free it keeps growing "
            f"too, {times(ratio)} times more slowly (sampled, e_T is never exactly 0)"
        )
    return Claim(
        "Lemma 1 (Sec. 2): the filter's signals stay bounded (the switching gain ε̂_T)",
        measured,
        [ctx.command("paper", *ctx.good), ctx.command("paper-noisy", *ctx.good)],
        f"bounded: ε̂_T grew by at most {pct(SETTLED)} of its final value over the second half",
        verdict,
    )
