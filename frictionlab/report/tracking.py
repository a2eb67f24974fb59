"""The claim table's rows on the closed loop: the compensation against PD, the figures of Sec. 4.3
(y tracks y_d, v̂ follows v, the input u, F̂ follows F), the robustness conclusion, [3]'s
full-state result as the paper reports it, and the lab's "the signals stay bounded".

A noise-free verdict is checked on roundoff copies (frictionlab.report.conditioning); a noisy one
is over the report's seeds (frictionlab.report.criteria.over_seeds) and checked on the same seeds
with the gains × (1 ± 1e-12).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from frictionlab.loop.run import Run
from frictionlab.report import measures
from frictionlab.report.conditioning import fragile
from frictionlab.report.context import Context
from frictionlab.report.criteria import (
    BOUNDED,
    CHATTER,
    CITED,
    DECAY,
    FOLLOWS,
    GROWING,
    LAB,
    ROBUST,
    Claim,
    OverSeeds,
    follows,
    gains,
    judged,
    over_seeds,
    relative,
    status,
)
from frictionlab.report.maps import PERTURB_REL, choose, gain_map, tick, window_overrides
from frictionlab.report.markdown import num, pct, times
from frictionlab.report.noise import second_reading
from frictionlab.report.paper import (
    CITED_3,
    COMPENSATES,
    FRICTION,
    INPUT,
    OUTPUT,
    VELOCITY,
)
from frictionlab.report.paper import ROBUST as ROBUST_QUOTE
from frictionlab.studies.statistics import difference_interval, judge, mean_interval

PerRun = Callable[[Run], float]


def steady(run: Run) -> float:
    """rms_error_steady, or over the whole run when the horizon has no steady window (a quick
    report: the rule of criteria.judged); NaN for a diverged run."""
    if run.diverged:
        return math.nan
    value = run.metrics["rms_error_steady"]
    return value if math.isfinite(value) else run.metrics["rms_error"]


def pd_section(ctx: Context) -> str:
    """The override that replaces the compensator by PD with the paper's gains."""
    ctl = ctx.scenario("paper").controller
    return f"controller={{kind: pd, kp: {ctl.kp!r}, kd: {ctl.kd!r}}}"  # type: ignore[attr-defined]


def seeded(ctx: Context, name: str, *extra: str) -> list[Run]:
    return ctx.seeded(name, *extra, first=ctx.scenario(name).noise.seed)


def over(
    ctx: Context, name: str, extra: tuple[str, ...], value: PerRun, criterion: float
) -> OverSeeds:
    """`value` of every seed's run (NaN for a diverged one) judged against `criterion`."""
    runs = seeded(ctx, name, *extra)
    values = [value(r) for r in runs if not r.diverged]
    return over_seeds(values, sum(r.diverged for r in runs), criterion)


def perturbed(ctx: Context, extra: tuple[str, ...]) -> list[tuple[str, tuple[str, ...]]]:
    """The filter gains of `extra` (or the preset's) × (1 ± 1e-12), as overrides."""
    sc = ctx.scenario("paper-noisy", *extra)
    k, g = float(sc.estimator.k), float(sc.estimator.gamma)  # type: ignore[attr-defined]
    out = []
    for sign, text in ((1.0, "+"), (-1.0, "−")):
        f = 1.0 + sign * PERTURB_REL
        out.append(
            (
                f"k, γ × (1 {text} {PERTURB_REL:g})",
                (*extra, f"estimator.k={k * f!r}", f"estimator.gamma={g * f!r}"),
            )
        )
    return out


def noisy_fragile(
    ctx: Context, name: str, extra: tuple[str, ...], value: PerRun, criterion: float
) -> list[str]:
    """What changes of a noisy verdict (and its mean, 3 digits) on the same seeds with the filter
    gains × (1 ± 1e-12)."""
    base = over(ctx, name, extra, value, criterion)
    shown = _shown(base)
    out = []
    for label, overrides in perturbed(ctx, extra):
        copy = over(ctx, name, overrides, value, criterion)
        if _shown(copy) != shown:
            what = "verdict" if copy.verdict != base.verdict else "value"
            out.append(f"the {what} with {label}: {_shown(copy)} (was {shown})")
    return out


def _shown(o: OverSeeds) -> str:
    return f"{o.verdict}: mean {o.interval.value:.3g}, {o.diverged} diverged"


def _rel(estimate: str, truth: str) -> PerRun:
    return lambda run: relative(run, estimate, truth)


def _follow_text(run: Run, estimate: str, truth: str) -> str:
    ok, text = follows(run, estimate, truth)
    return f"{'holds' if ok else 'fails'}: {text}"


def compensates(ctx: Context) -> Claim:
    """The abstract's "compensated": the compensator against PD with the same estimator."""
    pd = pd_section(ctx)
    good = ctx.good
    pairs = [("published gains", ()), (gains(good), good)]
    parts, verdicts, marks = [], [], []
    for label, extra in pairs:
        comp, base = ctx.run("paper", *extra), ctx.run("paper", *extra, pd)
        a, b = steady(comp), steady(base)
        ok = not comp.diverged and (base.diverged or a < b)
        verdicts.append(ok)
        parts.append(
            f"{label}, noise-free: with compensation {status(comp)}"
            + (f", rms_error_steady {num(a)} m" if not comp.diverged else "")
            + f"; PD {status(base)}"
            + (f", {num(b)} m" if not base.diverged else "")
        )

        def measure(run: Run, extra=extra) -> str:
            comp, base = run, ctx.run("paper", *extra, pd)
            if comp.diverged:
                return f"fails: compensated {status(comp)}"
            word = "holds" if base.diverged or steady(comp) < steady(base) else "fails"
            return f"{word}: compensated {steady(comp):.3g} m, PD {status(base)}"

        marks += fragile(ctx, "paper", extra, measure)
    comp_runs, pd_runs = seeded(ctx, "paper-noisy", *good), seeded(ctx, "paper-noisy", *good, pd)
    diverged = sum(r.diverged for r in comp_runs)
    with_comp = [steady(r) for r in comp_runs if not r.diverged]
    with_pd = [steady(r) for r in pd_runs if not r.diverged]
    diff = difference_interval(with_comp, with_pd)
    noisy_word = "fails" if diverged else str(judge(diff, 0.0))
    parts.append(
        f"{gains(good)}, noise std {ctx.scenario('paper-noisy').noise.std:g} m: with compensation "
        f"{mean_interval(with_comp).text('.3g', 'm')}, PD {mean_interval(with_pd).text('.3g', 'm')}; the "
        f"difference {diff.text('.3g', 'm')} (Welch)"
        + (f"; {diverged} of {len(comp_runs)} compensated seeds diverged" if diverged else "")
    )
    if verdicts[0] and noisy_word == "holds":
        verdict = "**holds**"
    elif verdicts[1] and noisy_word == "holds":
        verdict = (
            "**fails** with the published gains: compensation is worse than none (it diverges "
            f"where PD runs); holds only with the best gains found ({gains(good)}), noise-free "
            f"and noisy"
        )
    elif verdicts[1]:
        verdict = (
            f"**fails** with the published gains; with {gains(good)} holds noise-free, noisy "
            f"{noisy_word}"
        )
    else:
        verdict = "**fails**"
    return Claim(
        COMPENSATES.cell(),
        "; ".join(parts),
        [
            ctx.command("paper"),
            ctx.command("paper", pd),
            ctx.command("paper", *good),
            ctx.command("paper", *good, pd),
            ctx.command("paper-noisy", *good) + f" (and with --set '{pd}'; {ctx.seeds} seeds)",
        ],
        "the compensator's rms_error_steady below PD's with the same estimator and gains "
        "(noise-free: the two numbers; noisy: Welch's 95 % interval of the difference below 0), "
        "and the compensated loop does not diverge",
        verdict,
        fragile=marks,
    )


def output(ctx: Context, noisy: bool) -> Claim:
    """Figs. 1–2: y tracks y_d on [0, 300] s, noise-free or over the report's seeds."""
    preset = "paper-noisy" if noisy else "paper"
    pub, good = ctx.run(preset), ctx.run(preset, *ctx.good)
    ok, found = follows(pub, "position", "position_ref", "y_d", "y_d − y")
    reason = f" ({pub.diverged_reason})" if pub.diverged and pub.diverged_reason else ""
    est = pub.scenario.estimator.model_dump()
    published = f"k = {num(est['k'])}, γ = {num(est['gamma'])}"
    label = gains(ctx.good)
    marks: list[str] = []
    if not noisy:
        good_ok, good_found = follows(good, "position", "position_ref", "y_d", "y_d − y")
        measured = f"published {published}: {found}{reason}; {label}: {status(good)}" + (
            f", {good_found}" if not good.diverged else ""
        )
        for extra in ((), ctx.good):
            marks += fragile(
                ctx, preset, extra, lambda r: _follow_text(r, "position", "position_ref")
            )
        good_word = "holds" if good_ok else "fails"
        commands = [ctx.command(preset), ctx.command(preset, *ctx.good)]
    else:
        value = _rel("position", "position_ref")
        pub_o = over(ctx, preset, (), value, FOLLOWS)
        good_o = over(ctx, preset, ctx.good, value, FOLLOWS)
        ok = pub_o.verdict == "holds"
        found = pub_o.text(percent=True)
        where = judged(good)[1]
        good_found = f"rms(y_d − y)/rms(y_d) over {where}: {good_o.text(percent=True)}"
        measured = f"published {published}, {pub_o.runs} seeds: {found}; {label}: {good_found}"
        marks = noisy_fragile(ctx, preset, ctx.good, value, FOLLOWS)
        good_word = good_o.verdict
        commands = [
            ctx.command(preset) + f" (seeds 1…{ctx.seeds})",
            ctx.command(preset, *ctx.good) + f" (seeds 1…{ctx.seeds})",
        ]
    if ok:
        verdict = "**holds**"
    elif good_word == "holds":
        verdict = f"**fails** ({'every seed diverges' if noisy else found}); holds only with the best gains found ({label})"
    else:
        verdict = f"**fails**; with {label}: {good_word}"
    quote = OUTPUT.cell() + (
        "<br>Right-hand panels: the noisy case (the noise on y_m, docs/model.md §5)"
        if noisy
        else "<br>Left-hand panels: noise-free"
    )
    return Claim(
        quote,
        measured,
        commands,
        f"tracks: no divergence, rms(y_d − y) ≤ {pct(FOLLOWS)} of rms(y_d) over "
        f"{judged(good)[1]}"
        + (f" (over {ctx.seeds} seeds: the t interval below it)" if noisy else ""),
        verdict,
        fragile=marks,
    )


def estimate_follows(ctx: Context, estimate: str, truth: str, quote, sym: str) -> Claim:
    """v̂ follows v (Fig. 3) or F̂ follows F (Fig. 5): published gains, then good gains
    noise-free and over the seeds."""
    pub = ctx.run("paper")
    clean = ctx.run("paper", *ctx.good)
    truth_symbol = sym.split(" − ")[1]
    ok, found = follows(pub, estimate, truth, truth_symbol)
    clean_ok, clean_found = follows(clean, estimate, truth, truth_symbol)
    value = _rel(estimate, truth)
    noisy = over(ctx, "paper-noisy", ctx.good, value, FOLLOWS)
    label = gains(ctx.good)
    marks = []
    for extra in ((), ctx.good):
        marks += fragile(ctx, "paper", extra, lambda r: _follow_text(r, estimate, truth))
    marks += noisy_fragile(ctx, "paper-noisy", ctx.good, value, FOLLOWS)
    if ok:
        verdict = "**holds**"
    elif clean_ok and noisy.verdict == "holds":
        verdict = f"**fails** ({found}); holds only with the best gains found ({label})"
    elif clean_ok:
        verdict = (
            f"**fails** ({found}); holds only with the best gains found and no noise "
            f"({label}; with noise: {noisy.verdict})"
        )
    else:
        verdict = f"**fails** ({found}); fails also with {label}"
    sigma = ctx.scenario("paper-noisy").noise.std
    return Claim(
        quote.cell(),
        f"rms({sym}), published gains: {found}; {label}: noise-free {clean_found}; noise std "
        f"{sigma:g} m, rms({sym})/rms({truth_symbol}) over {judged(clean)[1]}: "
        f"{noisy.text(percent=True)}",
        [
            ctx.command("paper"),
            ctx.command("paper", *ctx.good),
            ctx.command("paper-noisy", *ctx.good) + f" (seeds 1…{ctx.seeds})",
        ],
        f"follows: no divergence, rms({sym}) ≤ {pct(FOLLOWS)} of the true signal's rms "
        f"(noisy: the t interval over {ctx.seeds} seeds below it)",
        verdict,
        fragile=marks,
    )


def velocity(ctx: Context) -> Claim:
    return estimate_follows(ctx, "velocity_estimate", "velocity", VELOCITY, "v̂ − v")


def friction(ctx: Context) -> Claim:
    return estimate_follows(ctx, "friction_estimate", "friction", FRICTION, "F̂ − F")


def _ratio(metric: str, clean: Run) -> PerRun:
    if metric == "rms_error_steady":
        base = steady(clean)
        return lambda run: steady(run) / base
    base = clean.metrics[metric]
    return lambda run: run.metrics[metric] / base


def control(ctx: Context) -> Claim:
    """Fig. 4: the input u in both cases, noisy against noise-free."""
    pub, pub_noisy = ctx.run("paper"), ctx.run("paper-noisy")
    clean = ctx.run("paper", *ctx.good)
    label = gains(ctx.good)
    if clean.diverged:
        return Claim(INPUT.cell(), f"{label}: noise-free {status(clean)}", [ctx.command("paper", *ctx.good)],
                     "—", "**fails**")  # fmt: skip
    chatter = over(ctx, "paper-noisy", ctx.good, _ratio("control_variation", clean), CHATTER)
    level = mean_interval(
        [
            _ratio("rms_control", clean)(r)
            for r in seeded(ctx, "paper-noisy", *ctx.good)
            if not r.diverged
        ]
    )
    peak = mean_interval(
        [
            measures.peak(r, "control", np.ones(r.rows, dtype=bool))
            / measures.peak(clean, "control", np.ones(clean.rows, dtype=bool))
            for r in seeded(ctx, "paper-noisy", *ctx.good)
            if not r.diverged
        ]
    )
    marks = noisy_fragile(ctx, "paper-noisy", ctx.good, _ratio("control_variation", clean), CHATTER)
    measured = (
        f"published gains: u diverges with the loop (noise-free {status(pub)}, noisy "
        f"{status(pub_noisy)}). {label}: noise-free control_variation "
        f"{num(clean.metrics['control_variation'])} N/s, rms_control "
        f"{num(clean.metrics['rms_control'])} N; noisy / noise-free over {ctx.seeds} seeds: "
        f"control_variation {chatter.interval.text('.3g')}×, rms_control "
        f"{level.text('.3g')}×, max|u| {peak.text('.3g')}×"
    )
    word = chatter.verdict
    if word == "fails":
        verdict = (
            f"**fails**: with noise the input chatters {times(chatter.interval.value)} times as "
            "much (its rms level is comparable); with the published gains u diverges"
        )
    else:
        verdict = f"**{word}** with {label}; with the published gains u diverges"
    return Claim(
        INPUT.cell(),
        measured,
        [
            ctx.command("paper", *ctx.good),
            ctx.command("paper-noisy", *ctx.good) + f" (seeds 1…{ctx.seeds})",
        ],
        f"comparable: the noisy control_variation ≤ {CHATTER:g} × the noise-free one (this "
        "report's reading; the ratio is printed to apply another)",
        verdict,
        fragile=marks,
    )


def robust(ctx: Context) -> Claim:
    """Sec. 4.3/5: robust against the additive noise — the noisy error against the noise-free
    one, under the reading of the noise the lab runs (on the measurement)."""
    pub, pub_noisy = ctx.run("paper"), ctx.run("paper-noisy")
    clean = ctx.run("paper", *ctx.good)
    label = gains(ctx.good)
    if clean.diverged:
        return Claim(ROBUST_QUOTE.cell(), f"{label}: noise-free {status(clean)}",
                     [ctx.command("paper", *ctx.good)], "—", "**fails**")  # fmt: skip
    ratio = over(ctx, "paper-noisy", ctx.good, _ratio("rms_error_steady", clean), ROBUST)
    marks = noisy_fragile(ctx, "paper-noisy", ctx.good, _ratio("rms_error_steady", clean), ROBUST)
    reading = second_reading(ctx)
    second = (
        f" The other reading (the noise on y_d, `noise.on: reference`): {reading[0]}"
        if reading is not None
        else " The other reading of the paper's sentence (the noise on y_d) needs `noise.on`, "
        "which this version's scenario does not have: not run (section Noise, below)"
    )
    measured = (
        f"published gains: noise-free {status(pub)}, noisy {status(pub_noisy)}: nothing to "
        f"compare. {label}: noise-free rms_error_steady {num(steady(clean))} "
        f"m; noisy / noise-free over {ctx.seeds} seeds: {ratio.text()} (noise on the measured "
        f"position, docs/model.md §5).{second}"
    )
    measured += _tied_ratios(ctx)
    if ratio.verdict == "holds":
        verdict = f"**fails** with the published gains (the loop diverges); holds only with {label}"
    else:
        verdict = (
            f"**fails**: with the published gains the loop diverges; with {label} the noise "
            f"multiplies the error by {times(ratio.interval.value)} ({ratio.verdict} at "
            f"{ROBUST:g}×)"
        )
    if reading is not None:
        verdict += f"; with the noise on y_d: {reading[1]} with {label}"
    return Claim(
        ROBUST_QUOTE.cell(),
        measured,
        [
            ctx.command("paper"),
            ctx.command("paper-noisy"),
            ctx.command("paper", *ctx.good),
            ctx.command("paper-noisy", *ctx.good) + f" (seeds 1…{ctx.seeds})",
        ],
        f"robust: the noisy rms_error_steady ≤ {ROBUST:g} × the noise-free one over the seeds "
        "(this report's reading of “robust”; the ratio is printed to apply another), the loop "
        "not diverging",
        verdict,
        fragile=marks,
    )


def _tied_ratios(ctx: Context) -> str:
    """The robust verdict for each point tied with the best gains, from the maps' runs (noisy
    seeds against the noise-free point): the verdict is the chosen point's only if they agree."""
    chosen = choose(ctx)
    if not chosen.tied:
        return ""
    clean, noisy = gain_map(ctx, False, False), gain_map(ctx, True, False)
    table = noisy.sweep.table
    if "perturb" in table:
        table = table[table["perturb"] == 0.0]
    parts = []
    for p in chosen.tied:
        free = clean.points.get((p.k, p.gamma))
        if free is None or free.diverged or not math.isfinite(free.mean):
            parts.append(f"k = {tick(p.k)}, γ = {tick(p.gamma)}: noise-free diverges")
            continue
        runs = table[(table["estimator.k"] == p.k) & (table["estimator.gamma"] == p.gamma)]
        values = [v / free.mean for v in runs.loc[runs["status"] != "diverged", "rms_error_steady"]]
        o = over_seeds(values, int((runs["status"] == "diverged").sum()), ROBUST)
        parts.append(f"k = {tick(p.k)}, γ = {tick(p.gamma)}: {o.interval.text('.3g')}, {o.verdict}")
    return (
        ". The points tied with the best gains (section The best gains found), from the maps: "
        + "; ".join(parts)
    )


def _windows(run: Run, t0: float, t1: float) -> float:
    s = run.signals
    t = s["time"]
    inside = (t >= t0) & (t < t1)
    return measures.rms((s["position_ref"] - s["position"])[inside])


def cited(ctx: Context) -> Claim:
    """[3] as the paper reports it: the full-state law tracks, its signals stay bounded, and the
    tracking error is asymptotically stable — over the long horizon."""
    fs, pd = ctx.run("full-state"), ctx.run("no-compensation")
    ok, found = follows(fs, "position", "position_ref", "y_d", "y_d − y")
    a, b = fs.metrics["rms_error"], pd.metrics["rms_error"]
    long = window_overrides(ctx.scenario("full-state"), ctx.horizon, True)[0]
    far = ctx.run("full-state", *long)
    end = far.scenario.simulation.duration
    after = ctx.scenario("full-state").metrics.steady_after
    start = after if after < ctx.horizon else 0.0
    tenth = 0.1 * (end - start)
    first = _windows(far, start, start + tenth)
    last = _windows(far, end - tenth, end + 1.0)
    decays = math.isfinite(first) and last <= DECAY * first
    grows = _growth(far)
    bounded = not far.diverged and grows[0]
    marks = fragile(ctx, "full-state", (), lambda r: _follow_text(r, "position", "position_ref"))
    measured = (
        f"{found}; rms_error {num(a)} m over the horizon, against {num(b)} m for the same PD "
        f"gains without compensation ({times(b / a)}× lower). Over {end:g} s: rms(y_d − y) "
        f"{num(first)} m over [{start:g}, {start + tenth:g}) s, {num(last)} m over "
        f"[{end - tenth:g}, {end:g}] s ({pct(last / first)}); signals {grows[1]}"
    )
    if ok and bounded and decays:
        verdict = "**holds**"
    elif ok and bounded:
        verdict = (
            "**fails** as stated (asymptotic): the tracking error plateaus "
            f"({pct(last / first)} of its early level after {end:g} s; [3]'s theorem assumes an "
            "exact expansion of α, which the five sets do not give); it tracks and its signals "
            "stay bounded (holds)"
        )
    else:
        verdict = f"**fails** ({found}; {grows[1]})"
    return Claim(
        CITED_3.cell(),
        measured,
        [
            ctx.command("full-state"),
            ctx.command("no-compensation"),
            ctx.command("full-state", *long),
        ],
        f"tracks (rms(y_d − y) ≤ {pct(FOLLOWS)} of rms(y_d) over t ≥ 100 s), bounded (max|x| over "
        f"the second half ≤ {GROWING:g} × the first, y, u, F̂, ẑ, k̂) and asymptotic (rms(y_d − y) "
        f"over the last tenth of the run after t = {start:g} s ≤ {pct(DECAY)} of that over its "
        "first tenth)",
        verdict,
        whose=CITED,
        fragile=marks,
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


def bounded_loop(ctx: Context) -> Claim:
    """The lab's addition (the paper states no stability result for the position-only loop):
    its signals stay bounded, over T and 10 T, noise-free, and over the seeds of the noisy long
    map."""
    pub, pub_noisy = ctx.run("paper"), ctx.run("paper-noisy")
    clean = ctx.run("paper", *ctx.good)
    long = window_overrides(ctx.scenario("paper"), ctx.horizon, True)[0]
    far = ctx.run("paper", *ctx.good, *long)
    short_ok, short_text = _growth(clean)
    far_ok, far_text = _growth(far)
    lmap = gain_map(ctx, noisy=True, long=True)
    values = dict(o.split("=", 1) for o in ctx.good)
    p = lmap.points.get((float(values["estimator.k"]), float(values["estimator.gamma"])))
    alive = sum(q.runs > 0 and not q.diverged for q in lmap.points.values())
    T, L = ctx.horizon, lmap.horizon
    noisy_text = (
        f"{p.diverged} of {p.runs} seeds diverged (Wilson 95 % {pct(p.rate.low)}–"
        f"{pct(p.rate.high)}; the first at {p.first_diverged:.4g} s)"
        if p is not None and p.diverged
        else "no seed diverged"
    )
    measured = (
        f"published gains: noise-free {status(pub)}, noisy {status(pub_noisy)}; "
        f"{gains(ctx.good)}, noise-free: over {T:g} s {short_text}, over {L:g} s {far_text} (max "
        f"over the second half / the first half); noisy over {L:g} s: {noisy_text}. Noisy k × γ "
        f"map over {L:g} s: {alive} of {len(lmap.points)} points run without a diverged seed"
    )
    noisy_ok = p is not None and not p.diverged
    label = gains(ctx.good)
    if not pub.diverged and short_ok and far_ok and noisy_ok:
        verdict = "**holds**"
    elif short_ok and far_ok and noisy_ok:
        verdict = f"**fails** with the published gains; holds only with {label}"
    elif short_ok and far_ok:
        verdict = (
            f"**fails** with the published gains (the loop diverges); with {label} bounded "
            f"noise-free over {L:g} s, but with noise {noisy_text}"
        )
    elif short_ok:
        verdict = (
            f"**fails** with the published gains (the loop diverges); with {label} it holds "
            f"over {T:g} s only (over {L:g} s: noise-free {far_text}; noisy {noisy_text})"
        )
    else:
        verdict = "**fails**"
    return Claim(
        "The position-only loop's signals stay bounded (the paper states no stability result "
        "for it: Sec. 4.2 is the derivation, eqs. 26–33)",
        measured,
        [
            ctx.command("paper"),
            ctx.command("paper-noisy"),
            ctx.command("paper", *ctx.good),
            ctx.command("paper", *ctx.good, *long),
            lmap.command,
        ],
        f"bounded: no divergence, max|x| over the second half ≤ {GROWING:g} × over the first, "
        "for y, u, F̂, ẑ, k̂; noisy: no seed diverges",
        verdict,
        whose=LAB,
    )
