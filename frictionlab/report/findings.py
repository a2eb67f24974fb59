"""The report's findings beyond the paper from the k × γ maps (frictionlab.report.maps): which
filter gains track, how long they keep tracking (T against 10 T), which cells are fragile or
limited by the filter's step, the map with the exact discretisation, and the best gains found.
Every sentence's numbers are computed from the maps' sweeps."""

from __future__ import annotations

import math
import shlex
from collections.abc import Iterable

from frictionlab.figures import run_figure
from frictionlab.figures.maps import seconds
from frictionlab.figures.sweeps import sweep_figure
from frictionlab.report.context import Context
from frictionlab.report.criteria import FOLLOWS, gains, status
from frictionlab.report.maps import (
    GAMMA,
    GRIDS,
    METRIC,
    PERTURB_REL,
    PRESETS,
    GainMap,
    K,
    Point,
    X,
    Y,
    choose,
    gain_map,
    printed,
    tick,
)
from frictionlab.report.maps import window_overrides as horizon_overrides
from frictionlab.report.markdown import code, num, pct, table
from frictionlab.studies.sweep.grid import PERTURB

UNPERTURBED = (f"{PERTURB}=0",)  # the maps drawn at the points themselves, not their copies

FRAGILE, STEP = "†", "§"  # the marks of a fragile and of a step-limited cell


def cell(p: Point | None, bold: bool = True, marks: bool = True) -> str:
    """A point in a table: its error [m] (noisy: mean ± the t interval's half width; bold when it
    tracks), or how it diverged; † fragile, § step-limited."""
    if p is None or p.runs == 0:
        return "not run"
    if p.all_diverged:
        text = f"div. {seconds(p.diverged_at)}"
    else:
        i = p.interval
        text = num(i.value)
        if i.n > 1 and math.isfinite(i.half_width):
            text += f" ± {num(i.half_width, 2)}"
        if p.tracks and bold:
            text = f"**{text}**"
        if p.diverged:
            text += f" ({p.diverged}/{p.runs} div., Wilson {pct(p.rate.low)}–{pct(p.rate.high)})"
        elif p.undecided:
            text += " (undecided)"
    if marks:
        text += (FRAGILE if p.fragile else "") + (STEP if p.step_limited else "")
    return text


def grid_table(cells: dict[tuple[float, float], str]) -> str:
    head = ["k \\ γ"] + [tick(g) for g in GAMMA]
    rows = [[tick(k)] + [cells.get((float(k), float(g)), "") for g in GAMMA] for k in K]
    return table(head, rows, "r" + "l" * len(GAMMA))


def ks(points: Iterable[Point]) -> str:
    return ", ".join(tick(p.k) for p in sorted(points, key=lambda p: p.k))


def by_gamma(points: list[Point]) -> str:
    """ "γ = 300: k = 1, 3; γ = 1000: every k" for the given points."""
    parts = []
    for g in GAMMA:
        here = [p for p in points if p.gamma == g]
        if here:
            every = len(here) == len(K)
            parts.append(f"γ = {tick(g)}: " + ("every k" if every else f"k = {ks(here)}"))
    return "; ".join(parts) or "none"


def between(times: list[float]) -> str:
    """ "between 2.37 s and 115 s" (or "at 2.37 s") of divergence times."""
    times = [t for t in times if math.isfinite(t)]
    if not times:
        return "—"
    lo, hi = min(times), max(times)
    return f"at {seconds(lo)}" if lo == hi else f"between {seconds(lo)} and {seconds(hi)}"


def span(values: list[float], unit: str) -> str:
    values = [v for v in values if math.isfinite(v)]
    if not values:
        return "—"
    lo, hi = min(values), max(values)
    return f"{num(lo)} {unit}" if lo == hi else f"{num(lo)}–{num(hi)} {unit}"


def criterion(m: GainMap) -> str:
    t0, t1 = m.window
    over = (
        f"the t interval (95 %) of the mean {METRIC} over its {m.seeds} seeds"
        if m.noisy
        else METRIC
    )
    return (
        f"tracks: no {'seed' if m.noisy else 'run'} diverged and {over} over [{t0:g}, {t1:g}] s "
        f"is below {pct(FOLLOWS)} of rms(y_d) there ({num(m.reference_rms)} m), i.e. "
        f"{num(m.bound)} m" + ("; undecided when the interval straddles it" if m.noisy else "")
    )


def describe(ctx: Context, m: GainMap, label: str) -> str:
    """One paragraph on a map: how many points track, where, what the rest do."""
    pts = list(m.points.values())
    track = [p for p in pts if p.tracks]
    undecided = [p for p in pts if p.undecided]
    every = [p for p in pts if p.all_diverged]
    some = [p for p in pts if p.diverged and not p.all_diverged]
    loose = [p for p in pts if not p.diverged and p.runs and not p.tracks and not p.undecided]
    est = ctx.scenario("paper").estimator.model_dump()
    published = m.points.get((float(est["k"]), float(est["gamma"])))
    text = f"**{label}**: {len(track)} of {len(pts)} points track ({by_gamma(track)})"
    if track:
        low = min(track, key=lambda p: p.mean)
        text += f"; the lowest error {num(low.mean)} m at k = {tick(low.k)}, γ = {tick(low.gamma)}"
    if m.noisy:
        text += f"; {len(undecided)} are undecided at {m.seeds} seeds" + (
            f" ({by_gamma(undecided)})" if undecided else ""
        )
    text += f". {len(every)} diverge with every {'seed' if m.noisy else 'run'}"
    if every:
        text += (
            f" (each point's first divergence comes {between([p.first_diverged for p in every])})"
        )
    if some:
        text += f"; {len(some)} with some of their seeds ({by_gamma(some)})"
    if loose:
        text += (
            f"; {len(loose)} run without diverging but do not track (error "
            f"{span([p.mean for p in loose], 'm')}: {by_gamma(loose)})"
        )
    if published is not None:
        text += (
            f". The published k = {tick(published.k)}, γ = {tick(published.gamma)}: "
            f"{cell(published, bold=False, marks=False)}"
        )
    return text + "."


def conditioning_notes(m: GainMap, label: str) -> str:
    """The fragile and step-limited points of a map, with what changed and the spread."""
    fragile = [p for p in m.points.values() if p.fragile]
    limited = [p for p in m.points.values() if p.step_limited]
    lines = []
    if fragile:
        parts = []
        for p in sorted(fragile, key=lambda p: (p.k, p.gamma)):
            spread = f", spread {pct(p.spread)}" if math.isfinite(p.spread) else ""
            parts.append(
                f"k = {tick(p.k)}, γ = {tick(p.gamma)} (printed {printed_text(m, p)}; "
                + "; ".join(p.fragile)
                + f"{spread})"
            )
        lines.append(f"{FRAGILE} {label}, fragile ({len(fragile)}): " + "; ".join(parts) + ".")
    else:
        lines.append(f"{label}: no point is fragile.")
    if limited:
        lines.append(
            f"{STEP} {label}, step-limited ({len(limited)}): "
            + "; ".join(
                f"k = {tick(p.k)}, γ = {tick(p.gamma)} (ρ = {p.radius:.7g})"
                for p in sorted(limited, key=lambda p: (p.k, p.gamma))
            )
            + "."
        )
    return "<br>".join(lines)


def printed_text(m: GainMap, p: Point) -> str:
    agg = m.sweep.aggregates
    if "perturb" in agg:
        agg = agg[agg["perturb"] == 0.0]
    row = agg[(agg[Y] == p.k) & (agg[X] == p.gamma)].iloc[0]
    return printed(row, m.bound)


def plot_command(maps: list[GainMap]) -> str:
    files = [shlex.split(m.command)[-1] for m in maps]
    where = ["--where", "perturb=0"] if any("--perturb" in m.command for m in maps) else []
    return shlex.join(["frictionlab", "plot", *files, "--x", X, "--y", Y, *where])


def conditioning_text(ctx: Context, m: GainMap) -> str:
    ts = ctx.scenario(PRESETS[m.noisy]).simulation.sample_time
    checks = []
    if m.perturbed:
        checks.append(
            f"k and γ are multiplied by 1 ± {PERTURB_REL:g} (`--perturb {PERTURB_REL:g}`)"
        )
    if m.halved:
        checks += [
            "the plant step is halved (`simulation.plant_step`)",
            "the sample time is halved at that plant step",
        ]
    parts = [
        f"{FRAGILE}: fragile — the printed value or verdict changes when "
        + ", or when ".join(checks)
        if checks
        else f"{FRAGILE}: not checked on this map (a quick report skips its roundoff copies)"
    ]
    parts.append(
        f"{STEP}: step-limited — outside forward Euler's stability region γ Ts < k < 2/Ts + "
        f"γ Ts/2 at Ts = {ts * 1e3:g} ms, or on its boundary γ Ts = k (ρ: the spectral radius "
        "of the filter's Euler step, docs/model.md §3)"
    )
    return "; ".join(parts) + "."


def gain_maps(ctx: Context) -> str:
    """## Beyond the paper, ### the k × γ map over the short horizon, noise-free and noisy."""
    clean, noisy = gain_map(ctx, False, False), gain_map(ctx, True, False)
    img = ctx.figure(
        "gain-map", sweep_figure([clean.sweep, noisy.sweep], X, Y, METRIC, where=UNPERTURBED)
    )
    full = ctx.run(
        "full-state", *horizon_overrides(ctx.scenario("full-state"), ctx.horizon, False)[0]
    )
    sigma = ctx.scenario("paper-noisy").noise.std
    undecided = sum(p.undecided for p in noisy.points.values())
    return "\n\n".join(
        [
            "## Beyond the paper",
            f"### Filter gains: the k × γ map over {clean.horizon:g} s",
            f"The paper's example over k ∈ {{{', '.join(tick(k) for k in K)}}} 1/s × γ ∈ "
            f"{{{', '.join(tick(g) for g in GAMMA)}}} 1/s² (half-decade steps that hold the "
            f"published gains), noise-free (one run a point) and with noise std {sigma:g} m "
            f"({noisy.seeds} seeds a point: the mean over the seeds that did not diverge ± the "
            f"half width of its 95 % t interval), {clean.horizon:g} s; the error is {METRIC} "
            f"over [{clean.window[0]:g}, {clean.window[1]:g}] s. A point {criterion(noisy)}. "
            f"The full-state loop (true velocity) has {num(full.metrics[METRIC])} m over the "
            f"same window. {undecided} noisy points are undecided at {noisy.seeds} seeds.",
            "<br>".join(code(c) for c in [clean.command, noisy.command, *clean.checks])
            + f"<br>{code(plot_command([clean, noisy]))}",
            f"![The k × γ map over {clean.horizon:g} s, noise-free and noisy]({img})",
            "- " + describe(ctx, clean, "Noise-free"),
            "- " + describe(ctx, noisy, f"Noise std {sigma:g} m"),
            f"{METRIC} [m], noise-free (bold: tracks; div.: the mean divergence time of its "
            f"runs). {conditioning_text(ctx, clean)}",
            grid_table({key: cell(p) for key, p in clean.points.items()}),
            conditioning_notes(clean, "Noise-free"),
            f"{METRIC} [m], noise std {sigma:g} m, mean ± half width of the 95 % t interval over "
            f"{noisy.seeds} seeds (bold: tracks; k/n div.: k of n seeds diverged, with the "
            f"rate's Wilson 95 % interval, the mean is the others'). {conditioning_text(ctx, noisy)}",
            grid_table({key: cell(p) for key, p in noisy.points.items()}),
            conditioning_notes(noisy, f"Noise std {sigma:g} m"),
        ]
    )


def discretisation(ctx: Context) -> str:
    """### The filter's step: the noise-free map with the exact discretisation."""
    euler = gain_map(ctx, False, False)
    extra, window = horizon_overrides(ctx.scenario("paper"), ctx.horizon, False)
    key = f"kg-paper-exact-{window[1]:g}s"
    sweep, command = ctx.sweep(key, "paper", GRIDS, (*extra, "estimator.discretisation=exact"))
    bound = euler.bound
    agg = {(float(a[Y]), float(a[X])): a for _, a in sweep.aggregates.iterrows()}
    cells, changed = {}, []
    for point_key, p in euler.points.items():
        a = agg.get(point_key)
        if a is None:
            continue
        cells[point_key] = f"{cell(p, marks=False)} / {_exact_cell(a, bound)}"
        if outcome(printed(a, bound)) != outcome(printed_text(euler, p)):
            changed.append((p, printed(a, bound)))
    limited = [p for p in euler.points.values() if p.step_limited]
    cured = [p for p, text in changed if p.diverged and not text.startswith("div.")]
    return "\n\n".join(
        [
            "### The filter's step: the map with `estimator.discretisation: exact`",
            "Forward Euler's step of the filter's linear part is stable only for γ Ts < k < "
            "2/Ts + γ Ts/2 (docs/model.md §3), while the continuous filter is stable for every "
            "k, γ > 0. The same noise-free map with the filter's linear part integrated exactly "
            "(first-order hold of y_m, implicit relay; stable for every k, γ, Ts) separates the "
            "divergences of the sampling from those of the law.",
            code(command),
            f"{METRIC} [m] noise-free, forward Euler / exact (bold: tracks):",
            grid_table(cells),
            f"{len(limited)} cells are step-limited at Ts = "
            f"{ctx.scenario('paper').simulation.sample_time * 1e3:g} ms ("
            + ", ".join(f"k = {tick(p.k)}, γ = {tick(p.gamma)}" for p in limited)
            + f"); the verdict changes in {len(changed)} cells ("
            + (", ".join(f"k = {tick(p.k)}, γ = {tick(p.gamma)}" for p, _ in changed) or "none")
            + f"), of which {len(cured)} diverge with Euler and not with the exact step ("
            + (", ".join(f"k = {tick(p.k)}, γ = {tick(p.gamma)}" for p in cured) or "none")
            + "). Every other divergence of the noise-free map is the loop's, not the step's.",
        ]
    )


def outcome(text: str) -> str:
    """The verdict of a printed cell: diverged, or the word after the value."""
    return "diverged" if text.startswith("div.") else text.rsplit(": ", 1)[-1]


def _exact_cell(a, bound: float) -> str:
    text = printed(a, bound)
    if text.startswith("div."):
        return text
    value, verdict = text.split(": ")
    return f"**{value}**" if verdict == "holds" else value


def _longer(short: GainMap, long: GainMap, label: str) -> str:
    """What the points that track over T do over 10 T."""
    before = [p for p in short.points.values() if p.tracks]
    after = [long.points[(p.k, p.gamma)] for p in before if (p.k, p.gamma) in long.points]
    still = [p for p in after if p.tracks]
    gone = [p for p in after if p.diverged]
    drift = [p for p in after if not p.diverged and not p.tracks]
    new = [p for p in long.points.values() if p.tracks and not short.points[(p.k, p.gamma)].tracks]
    survive = [p for p in long.points.values() if p.runs and not p.diverged]
    if not before:
        text = f"**{label}**: no point tracks over {short.horizon:g} s"
    elif still:
        text = (
            f"**{label}**: of the {len(before)} points that track over {short.horizon:g} s, "
            f"{len(still)} still track over {long.horizon:g} s ({by_gamma(still)}, error "
            f"{span([p.mean for p in still], 'm')})"
        )
    else:
        text = (
            f"**{label}**: none of the {len(before)} points that track over {short.horizon:g} s "
            f"still tracks over {long.horizon:g} s"
        )
    if gone:
        times = [p.first_diverged for p in gone]
        text += (
            f"; {len(gone)} diverge later ({by_gamma(gone)}): each point's first divergence "
            f"comes {between(times)}"
        )
    if drift:
        was = [short.points[(p.k, p.gamma)].mean for p in drift]
        text += (
            f"; {len(drift)} run on but no longer track ({by_gamma(drift)}): their error grows "
            f"from {span(was, 'm')} to {span([p.mean for p in drift], 'm')}"
        )
    if new:
        text += f"; {len(new)} track only over the long horizon ({by_gamma(new)})"
    text += "."
    if not survive:
        text += (
            f" **No point of the map runs {long.horizon:g} s without a diverged "
            f"{'seed' if long.noisy else 'run'}.**"
        )
    return text


def horizons(ctx: Context) -> str:
    """### How long it keeps tracking: the maps over T against 10 T."""
    maps = {(n, lg): gain_map(ctx, n, lg) for n in (False, True) for lg in (False, True)}
    clean, noisy = maps[(False, True)], maps[(True, True)]
    img = ctx.figure(
        "gain-map-long", sweep_figure([clean.sweep, noisy.sweep], X, Y, METRIC, where=UNPERTURBED)
    )
    extra = horizon_overrides(ctx.scenario("full-state"), ctx.horizon, True)[0]
    full = ctx.run("full-state", *extra)
    sigma = ctx.scenario("paper-noisy").noise.std
    short, long = maps[(False, False)].horizon, clean.horizon
    tables = []
    for n, label in ((False, "noise-free"), (True, f"noise std {sigma:g} m")):
        s, lg = maps[(n, False)], maps[(n, True)]
        cells = {key: f"{cell(p)} / {cell(lg.points.get(key))}" for key, p in s.points.items()}
        tables += [f"{label} — {short:g} s / {long:g} s:", grid_table(cells)]
    return "\n\n".join(
        [
            f"### How long it keeps tracking: {short:g} s against {long:g} s",
            f"The same maps over {long:g} s; the error is {METRIC} over [{clean.window[0]:g}, "
            f"{clean.window[1]:g}] s. A point {criterion(noisy)}. The full-state loop has "
            f"{num(full.metrics[METRIC])} m over that window. The noisy long map is not run with "
            "roundoff copies (its points diverge or not by their seeds).",
            "<br>".join(code(c) for c in [clean.command, noisy.command, *clean.checks])
            + f"<br>{code(plot_command([clean, noisy]))}",
            f"![The k × γ map over {long:g} s, noise-free and noisy]({img})",
            "- " + _longer(maps[(False, False)], clean, "Noise-free"),
            "- " + _longer(maps[(True, False)], noisy, f"Noise std {sigma:g} m"),
            *tables,
            conditioning_notes(clean, f"Noise-free, {long:g} s"),
        ]
    )


def best(ctx: Context) -> str:
    """### The best gains found: chosen on the report's seeds, the points tied with them, and
    the confirmation on fresh seeds; how they fare over the long horizon."""
    chosen = choose(ctx)
    good = ctx.good
    values = dict(o.split("=", 1) for o in good)
    key = (float(values["estimator.k"]), float(values["estimator.gamma"]))
    maps = {(n, lg): gain_map(ctx, n, lg) for n in (False, True) for lg in (False, True)}
    extra = horizon_overrides(ctx.scenario("paper"), ctx.horizon, True)[0]
    runs = [ctx.run("paper", *good, *extra), ctx.run("paper-noisy", *good, *extra)]
    img = ctx.figure("best-gains-long", run_figure(runs, names=["paper", "paper-noisy"]))
    lines = []
    for n, label in ((False, "noise-free"), (True, "noisy")):
        s, lg = maps[(n, False)].points.get(key), maps[(n, True)].points.get(key)
        lines.append(
            f"{label.capitalize()}: over {maps[(n, False)].horizon:g} s {_fares(s)}; over "
            f"{maps[(n, True)].horizon:g} s {_fares(lg)}"
        )
    parts = [
        f"### The best gains found: {gains(good)}",
        f"The rule: {ctx.good_reason}. The claim table and the figures of the paper's example "
        "above use these gains. " + ". ".join(lines) + ".",
    ]
    if chosen.chosen is not None:
        parts += [_ties(chosen), code(chosen.fresh_command)]
    parts += [
        f"{code(ctx.command('paper', *good, *extra))} and "
        f"{code(ctx.command('paper-noisy', *good, *extra))} (noise seed "
        f"{runs[1].scenario.noise.seed}): noise-free {status(runs[0])}, noisy "
        f"{status(runs[1])}:",
        f"![The best gains over {maps[(False, True)].horizon:g} s, noise-free and noisy]({img})",
    ]
    return "\n\n".join(parts)


def _ties(chosen) -> str:
    """The points tied with the best, and the fresh seeds' verdict."""
    c = chosen.chosen
    key = (c.k, c.gamma)
    head = ["k", "γ", f"seeds 1–{c.interval.n}: mean [95 % t interval] [m]"]
    first, last = chosen.fresh_seeds
    head.append(f"fresh seeds {first}–{last} [m]")
    rows = []
    for p in [c, *chosen.tied]:
        fresh = chosen.fresh.get((p.k, p.gamma))
        div = chosen.fresh_diverged.get((p.k, p.gamma), 0)
        fresh_text = fresh.text(".3g") if fresh is not None else "—"
        if div:
            fresh_text += f"; {div} diverged"
        rows.append([tick(p.k), tick(p.gamma), p.interval.text(".3g"), fresh_text])
    ties = (
        f"{len(chosen.tied)} other points are tied with it (their intervals overlap its own): "
        + ", ".join(f"k = {tick(p.k)}, γ = {tick(p.gamma)}" for p in chosen.tied)
        if chosen.tied
        else "no other point is tied with it (no interval overlaps its own)"
    )
    word = "**confirmed**" if chosen.confirmed else "**not confirmed**"
    fresh = chosen.fresh.get(key)
    return "\n\n".join(
        [
            f"Chosen on the seeds 1–{c.interval.n}: k = {tick(c.k)}, γ = {tick(c.gamma)}, "
            f"{c.interval.text('.3g', 'm')}; {ties}. The chosen point and those tied with it, "
            f"run again on the fresh seeds {first}–{last}: {word} (the chosen point has no "
            "diverged seed there and its interval overlaps that of the lowest fresh mean)"
            + (f"; fresh: {fresh.text('.3g', 'm')}" if fresh is not None else "")
            + ".",
            table(head, rows, "rrll"),
        ]
    )


def _fares(p: Point | None) -> str:
    if p is None or p.runs == 0:
        return "not in the map"
    if p.all_diverged:
        return f"every run diverged (mean {seconds(p.diverged_at)})"
    text = f"{METRIC} {p.interval.text('.3g', 'm')}"
    text += ", " + ("tracks" if p.tracks else "undecided" if p.undecided else "does not track")
    if p.diverged:
        text += (
            f", {p.diverged} of {p.runs} seeds diverged (the first at {seconds(p.first_diverged)}"
            f"; rate Wilson 95 % {pct(p.rate.low)}–{pct(p.rate.high)})"
        )
    return text
