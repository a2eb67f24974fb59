"""The claim table: one row per claim of the paper, our numbers, the commands, a verdict.

Every verdict is computed from the numbers against the criterion printed beside it; the criteria
are the constants below, the same for every run and every gain (none is set from a result):

- "tracks" / "follows": the run does not diverge, and rms(x̂ − x) ≤ FOLLOWS × rms(x) over the
  judged window (t ≥ metrics.steady_after, the paper's 100 s transient left out, when the horizon
  is longer; else the whole horizon), on the recorded samples;
- e_T → 0: max|e_T| over the last tenth of the run ≤ DECAY × its max over the first tenth;
- θ̂_T → θ_T once the filter slides: over the samples in the sampled sliding mode
  (|e_T| ≤ 2 ε̂_T Ts), rms(θ̂_T − y') ≤ FOLLOWS × rms(y');
- ε̂_T bounded: it grew by at most SETTLED of its final value over the second half of the run;
- the closed loop bounded: no divergence, and max|x| over the second half of the run ≤ GROWING ×
  its max over the first half, for each of y, u, F̂, ẑ and k̂.

A claim that fails with the published gains is tried again with the report's good gains
(Context.good): "holds only with …" when it holds there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from frictionlab.report import measures
from frictionlab.report.context import Context
from frictionlab.report.markdown import code, num, pct, table, times
from frictionlab.run import Run

FOLLOWS = 0.10
DECAY = 0.10
SETTLED = 0.01
GROWING = 1.5
BOUNDED = ("position", "control", "friction_estimate", "bristle_estimate", "weights")
LEMMA_SIGNAL = "sine"  # the open-loop record the filter's sliding is shown on (configs/signals/)


@dataclass
class Claim:
    claim: str  # what the paper says, and where
    measured: str  # our numbers
    commands: list[str]
    criterion: str
    verdict: str


def gains(overrides: tuple[str, ...]) -> str:
    """`k = 100, γ = 1000` of estimator overrides."""
    names = {"gamma": "γ"}
    parts = []
    for o in overrides:
        key, value = o.split("=", 1)
        key = key.removeprefix("estimator.")
        parts.append(f"{names.get(key, key)} = {value}")
    return ", ".join(parts)


def status(run: Run) -> str:
    return f"diverged at t = {run.diverged_at:.4g} s" if run.diverged else "ok"


def judged(run: Run) -> tuple[np.ndarray, str]:
    """The rows a claim is judged on and how the report says it."""
    start = run.scenario.metrics.steady_after
    mask, used = measures.window(run, start)
    if used > 0:
        return mask, f"t ≥ {used:g} s"
    return mask, f"the whole {run.scenario.simulation.duration:g} s"


def follows(
    run: Run, estimate: str, truth: str, of: str = "", symbol: str = ""
) -> tuple[bool, str]:
    """(holds, "rms(symbol) = r % of rms(of) over window") of the FOLLOWS criterion; a diverged
    run fails ("diverged at …")."""
    if run.diverged:
        return False, status(run)
    mask, where = judged(run)
    rel = measures.relative_error(run, estimate, truth, mask)
    head = f"rms({symbol}) = " if symbol else ""
    return bool(rel <= FOLLOWS), f"{head}{pct(rel)} of rms({of or truth}) over {where}"


def _with_good(
    ctx: Context, preset: str, ok: bool, found: str, good_ok: bool, good_found: str
) -> str:
    if ok:
        return "**holds**"
    label = gains(ctx.good)
    if good_ok:
        return f"**fails** ({found}); holds only with larger filter gains ({label}: {good_found})"
    return f"**fails** ({found}); fails also with {label} ({good_found})"


def full_state(ctx: Context) -> Claim:
    fs, pd = ctx.run("full-state"), ctx.run("no-compensation")
    ok, found = follows(fs, "position", "position_ref", "y_d", "y_d − y")
    _, pd_found = follows(pd, "position", "position_ref", "y_d", "y_d − y")
    a, b = fs.metrics["rms_error"], pd.metrics["rms_error"]
    return Claim(
        "With the true velocity (the full-state law, Sec. 4.1) y tracks y_d",
        f"{found}; rms_error {num(a)} m over the horizon, against {num(b)} m for the same PD "
        f"gains without compensation ({times(b / a)}× lower; PD: {pd_found})",
        [ctx.command("full-state"), ctx.command("no-compensation")],
        f"tracks: no divergence, rms(y_d − y) ≤ {pct(FOLLOWS)} of rms(y_d)",
        "**holds**" if ok else f"**fails** ({found})",
    )


def tracking(ctx: Context, preset: str, claim: str) -> Claim:
    pub, good = ctx.run(preset), ctx.run(preset, *ctx.good)
    ok, found = follows(pub, "position", "position_ref", "y_d", "y_d − y")
    good_ok, good_found = follows(good, "position", "position_ref", "y_d", "y_d − y")
    reason = f" ({pub.diverged_reason})" if pub.diverged and pub.diverged_reason else ""
    est = pub.scenario.estimator.model_dump()
    published = f"k = {num(est['k'])}, γ = {num(est['gamma'])}" if "gamma" in est else est["kind"]
    return Claim(
        claim,
        f"published {published}: {found}{reason}; {gains(ctx.good)}: {status(good)}"
        + (f", {good_found}" if not good.diverged else ""),
        [ctx.command(preset), ctx.command(preset, *ctx.good)],
        f"tracks: no divergence, rms(y_d − y) ≤ {pct(FOLLOWS)} of rms(y_d)",
        _with_good(ctx, preset, ok, found, good_ok, good_found),
    )


def estimate_follows(ctx: Context, estimate: str, truth: str, claim: str, sym: str) -> Claim:
    """v̂ follows v, or F̂ follows F: published gains, then good gains noise-free and noisy."""
    pub = ctx.run("paper")
    clean, noisy = ctx.run("paper", *ctx.good), ctx.run("paper-noisy", *ctx.good)
    truth_symbol = sym.split(" − ")[1]
    ok, found = follows(pub, estimate, truth, truth_symbol)
    clean_ok, clean_found = follows(clean, estimate, truth, truth_symbol)
    noisy_ok, noisy_found = follows(noisy, estimate, truth, truth_symbol)
    label = gains(ctx.good)
    if ok:
        verdict = "**holds**"
    elif clean_ok and noisy_ok:
        verdict = f"**fails** ({found}); holds only with larger filter gains ({label})"
    elif clean_ok:
        verdict = (
            f"**fails** ({found}); holds only with larger filter gains and no noise "
            f"({label}: {clean_found}; with noise {noisy_found})"
        )
    else:
        verdict = f"**fails** ({found}); fails also with {label}"
    return Claim(
        claim,
        f"rms({sym}), published gains: {found}; {label}: noise-free {clean_found}, noise std "
        f"{noisy.scenario.noise.std:g} m: {noisy_found}",
        [
            ctx.command("paper"),
            ctx.command("paper", *ctx.good),
            ctx.command("paper-noisy", *ctx.good),
        ],
        f"follows: no divergence, rms({sym}) ≤ {pct(FOLLOWS)} of the true signal's rms",
        verdict,
    )


def filter_error(ctx: Context) -> Claim:
    clean, noisy = ctx.run("paper", *ctx.good), ctx.run("paper-noisy", *ctx.good)
    pub = ctx.run("paper")
    parts, oks, lasts = [], [], []
    for name, run in (("noise-free", clean), (f"noise std {noisy.scenario.noise.std:g} m", noisy)):
        first, last = measures.final_decay(run, "estimator/filter_error")
        ok = not run.diverged and last <= DECAY * first
        oks.append(ok)
        lasts.append(last)
        parts.append(
            f"{name}: max|e_T| {num(first)} m in the first tenth, {num(last)} m in the last"
        )
    e_pub = measures.peak(pub, "estimator/filter_error", np.ones(pub.rows, dtype=bool))
    measured = (
        f"published gains: {status(pub)}, |e_T| up to {num(e_pub)} m; {gains(ctx.good)}: "
        + "; ".join(parts)
    )
    if pub.diverged and oks[0] and not oks[1]:
        sigma = noisy.scenario.noise.std
        verdict = (
            f"**fails** with the published gains (the loop diverges); holds only without noise "
            f"({gains(ctx.good)}); under noise max|e_T| stays at {num(lasts[1] / sigma, 2)} σ"
        )
    elif oks[0] and oks[1]:
        verdict = "**holds** with " + gains(ctx.good) + (" only" if pub.diverged else "")
    else:
        verdict = "**fails**"
    return Claim(
        "Lemma 1 (Sec. 2): the filter error e_T = ŷ_T − y_m converges to 0",
        measured,
        [
            ctx.command("paper"),
            ctx.command("paper", *ctx.good),
            ctx.command("paper-noisy", *ctx.good),
        ],
        f"e_T → 0: max|e_T| over the last tenth ≤ {pct(DECAY)} of its max over the first tenth",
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
            f"**fails** with the published gains{why}; holds only with larger gains "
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


def _growth(run: Run) -> tuple[bool, str]:
    """(bounded, text): max|x| over the second half against the first, for BOUNDED signals."""
    if run.diverged:
        return False, status(run)
    t = run.signals["time"]
    first = t < 0.5 * t[-1]
    ratios = {
        name: measures.peak(run, name, ~first) / measures.peak(run, name, first)
        for name in BOUNDED
        if name in run.signals and run.signals[name].size
    }
    worst = max(ratios, key=lambda k: ratios[k])
    ok = all(r <= GROWING for r in ratios.values())
    return ok, f"largest ratio {num(ratios[worst])} ({worst})"


def theorem(ctx: Context) -> Claim:
    pub, pub_noisy = ctx.run("paper"), ctx.run("paper-noisy")
    clean, noisy = ctx.run("paper", *ctx.good), ctx.run("paper-noisy", *ctx.good)
    results = [(n, *_growth(r)) for n, r in (("noise-free", clean), ("noisy", noisy))]
    measured = (
        f"published gains: noise-free {status(pub)}, noisy {status(pub_noisy)}; "
        f"{gains(ctx.good)}: "
        + "; ".join(f"{n}: {text}" for n, _, text in results)
        + " (max over the second half / the first half)"
    )
    if not pub.diverged and not pub_noisy.diverged and all(ok for _, ok, _ in results):
        verdict = "**holds**"
    elif all(ok for _, ok, _ in results):
        verdict = (
            "**fails** with the published gains (the loop diverges); holds only with larger "
            f"filter gains ({gains(ctx.good)}) for y, u, F̂, ẑ, k̂ — not for ε̂_T (Lemma 1 row)"
        )
    else:
        verdict = "**fails**"
    return Claim(
        "Theorem (Sec. 4.2): the closed-loop signals stay bounded",
        measured,
        [ctx.command(p, *o) for p in ("paper", "paper-noisy") for o in ((), ctx.good)],
        f"bounded: no divergence, max|x| over the second half ≤ {GROWING:g} × over the first, for "
        "y, u, F̂, ẑ, k̂",
        verdict,
    )


def claims(ctx: Context) -> list[Claim]:
    return [
        full_state(ctx),
        tracking(
            ctx,
            "paper",
            "Position only, published filter gains, noise-free: y tracks y_d on [0, 300] s "
            "(Sec. 4.3, Figs. 1–2)",
        ),
        tracking(
            ctx,
            "paper-noisy",
            "The same with noise N(0, 10⁻⁴) on the measurement: robust against additive noise "
            "(Sec. 4.3, Sec. 5)",
        ),
        estimate_follows(
            ctx,
            "velocity_estimate",
            "velocity",
            "The velocity estimate v̂ follows the velocity (Sec. 4.3, Fig. 3)",
            "v̂ − v",
        ),
        estimate_follows(
            ctx,
            "friction_estimate",
            "friction",
            "The friction estimate F̂ follows the friction F (Sec. 4.3, Figs. 4–5)",
            "F̂ − F",
        ),
        filter_error(ctx),
        sliding(ctx),
        switching_gain(ctx),
        theorem(ctx),
    ]


def section(ctx: Context) -> str:
    """## Claims: the table, then its criteria."""
    rows = claims(ctx)
    body = table(
        ["#", "claim (paper)", "measured", "commands", "criterion", "verdict"],
        [
            [
                i + 1,
                c.claim,
                c.measured,
                "<br>".join(code(x) for x in c.commands),
                c.criterion,
                c.verdict,
            ]
            for i, c in enumerate(rows)
        ],
        "rlllll",
    )
    held = sum(c.verdict.startswith("**holds**") for c in rows)
    only = sum("holds only" in c.verdict for c in rows)
    return "\n\n".join(
        [
            "## The paper's claims",
            f"{held} of {len(rows)} claims hold as the paper states them; {only} more hold only "
            f"with other filter gains or without noise. Each row's numbers come "
            "from the runs of its commands (on the results file's samples, every "
            f"{ctx.run('paper').scenario.output.every}th); the verdict is computed from them "
            "against the criterion beside it, one constant of the report's code for every run "
            "(frictionlab/report/claims.py). A claim that fails with the published "
            f"gains is tried with {gains(ctx.good)} ({ctx.good_reason}).",
            body,
        ]
    )
