"""The k × γ maps of the report: the paper's example over a grid of filter gains, noise-free and
noisy (with noise seeds), over the short horizon T and the long one LONG × T, and the best gains
found in them.

The grids are half-decade steps (1, 3, 10, …) that hold the published k = 1, γ = 0.5. Each map
is a sweep (frictionlab.studies.sweep) of a preset. Its metric is rms_error_steady, the error after
the paper's transient: over [steady_after, T] and [steady_after, LONG × T] (from 0 when the short
horizon is no longer than steady_after), the window the claim table judges a run on. A point
*tracks* (holds) when no seed diverged and the t interval of its mean error (95 %) lies below
FOLLOWS × rms(y_d) over that window; it fails when a seed diverged or the interval lies above;
it is `undecided at n seeds` when the interval straddles the bound (frictionlab.studies.statistics).
A noise-free point is one run, judged on its value.

Conditioning (frictionlab.studies.conditioning): the noise-free maps and the short noisy map are
run with `--perturb PERTURB` (each point also with k, γ × (1 ± 1e-12)), and the noise-free maps
also with the plant step halved (simulation.plant_step) and with the sample time halved at that
plant step;
a point whose printed value or verdict changes in any of them is *fragile* (with what changed and
the spread). A point outside forward Euler's stability region γ Ts < k < 2/Ts + γ Ts/2
(frictionlab.model.estimators.adaptive.euler_stable), or on its boundary, is *step-limited*: the
filter's sampling alone is (marginally) unstable there.

(A first version judged the long horizon on its last T − steady_after seconds only, a window as
long as the short one's; the best gains' noise-free run showed why that is too lenient: it
oscillates with growing amplitude from about 1800 s, settles by 2800 s, and passed.)
"""

from __future__ import annotations

import importlib
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from frictionlab.model.estimators.adaptive import euler_radius
from frictionlab.report.context import GOOD_GAINS, LONG, Context
from frictionlab.report.criteria import FOLLOWS
from frictionlab.scenario.model import Scenario
from frictionlab.studies.conditioning import relative_spread
from frictionlab.studies.statistics import (
    Interval,
    best,
    judge,
    mean_interval,
    t_quantile,
    tied_with,
    wilson,
)
from frictionlab.studies.sweep.grid import PERTURB
from frictionlab.studies.sweep.load import Sweep

K = (1, 3, 10, 30, 100, 300)  # [1/s]
GAMMA = (0.5, 3, 10, 30, 100, 300, 1000, 3000, 10000)  # [1/s²]
GRIDS = [
    "estimator.k=" + ",".join(f"{v:g}" for v in K),
    "estimator.gamma=" + ",".join(f"{v:g}" for v in GAMMA),
]
X, Y = "estimator.gamma", "estimator.k"
METRIC = "rms_error_steady"
PRESETS = {False: "paper", True: "paper-noisy"}
PERTURB_REL = 1e-12  # the roundoff-level copies (sweep --perturb)
RADIUS_TOLERANCE = 1e-9  # |ρ − 1| below this is the stability boundary itself


@dataclass
class Point:
    """One point of a map: its gains, runs and diverged runs (mean and first divergence time
    [s], the rate's Wilson interval), the metric's t interval over the seeds that did not diverge
    [m], the verdict of "tracks", and its conditioning: what changed in the copies (fragile) and
    the spread, and forward Euler's spectral radius at the map's sample time."""

    k: float
    gamma: float
    runs: int
    diverged: int
    diverged_at: float
    first_diverged: float
    interval: Interval
    rate: Interval
    verdict: str
    radius: float
    fragile: list[str] = field(default_factory=list)
    spread: float = math.nan

    @property
    def mean(self) -> float:
        return self.interval.value

    @property
    def tracks(self) -> bool:
        return self.verdict == "holds"

    @property
    def undecided(self) -> bool:
        return self.verdict.startswith("undecided")

    @property
    def all_diverged(self) -> bool:
        return self.runs > 0 and self.diverged == self.runs

    @property
    def step_limited(self) -> bool:
        return self.radius >= 1.0 - RADIUS_TOLERANCE


@dataclass
class GainMap:
    """A map's sweep, its command, its window [s] and rms(y_d) over it, and its points."""

    sweep: Sweep
    command: str
    noisy: bool
    horizon: float
    window: tuple[float, float]
    reference_rms: float
    points: dict[tuple[float, float], Point]
    checks: list[str] = field(default_factory=list)  # the commands of the conditioning sweeps
    perturbed: bool = False  # run with --perturb (roundoff copies)
    halved: bool = False  # run again with the plant step, then the sample time, halved

    @property
    def seeds(self) -> int:
        return self.sweep.seeds if self.noisy else 1

    @property
    def bound(self) -> float:
        return FOLLOWS * self.reference_rms

    def point(self, k: float, gamma: float) -> Point:
        return self.points[(float(k), float(gamma))]


def window_overrides(sc: Scenario, short: float, long: bool) -> tuple[tuple[str, ...], tuple]:
    """(the overrides of a map's horizon, its metric window (t0, t1)) — see the module."""
    after = sc.metrics.steady_after
    start = after if after < short else 0.0
    window = () if start == after else ("metrics.steady_after=0",)
    if not long:
        return window, (start, short)
    end = LONG * short
    return (f"simulation.duration={end:g}", *window), (start, end)


def reference_rms(sc: Scenario, t0: float, t1: float, samples: int = 20000) -> float:
    """rms(y_d) over [t0, t1] [m], from the scenario's reference block (its compiled
    `evaluate`) at the midpoints of `samples` equal steps (exact for a sine over whole
    periods)."""
    ref = sc.reference
    evaluate = importlib.import_module(ref.module_name()).evaluate
    p = ref.parameters(sc)
    times = t0 + (np.arange(samples) + 0.5) * (t1 - t0) / samples
    y = np.array([evaluate(p, t)[0] for t in times])
    return float(np.sqrt(np.mean(y * y)))


def aggregate_interval(row, metric: str = METRIC) -> Interval:
    """The t interval of a point's mean from its aggregate row (mean, std, runs − diverged)."""
    n = int(row["runs"]) - int(row["diverged"])
    mean, std = float(row[f"{metric}.mean"]), float(row[f"{metric}.std"])
    if n < 2 or not math.isfinite(std):
        return Interval(n, mean, math.nan, math.nan)
    half = t_quantile(0.975, n - 1) * std / math.sqrt(n)
    return Interval(n, mean, mean - half, mean + half)


def verdict_of(row, bound: float) -> str:
    """ "tracks" from an aggregate row: a diverged seed fails; else the interval judges."""
    if int(row["diverged"]):
        return "fails"
    interval = aggregate_interval(row)
    if math.isnan(interval.value):
        return "fails"
    return str(judge(interval, bound))


def printed(row, bound: float) -> str:
    """What the map prints of an aggregate row, the verdict with it: what must not change in a
    roundoff copy for the point not to be fragile."""
    runs, diverged = int(row["runs"]), int(row["diverged"])
    if runs and diverged == runs:
        t = float(row["diverged_at.mean"])
        return f"div. {t:.0f} s" if abs(t) >= 100 else f"div. {t:.3g} s"
    text = f"{float(row[f'{METRIC}.mean']):.3g}"
    if diverged:
        text += f" ({diverged}/{runs} div.)"
    return f"{text}: {verdict_of(row, bound)}"


def _rows(sweep: Sweep, perturb: float = 0.0) -> dict[tuple[float, float], Any]:
    agg = sweep.aggregates
    if PERTURB in agg:
        agg = agg[agg[PERTURB] == perturb]
    return {(float(a[Y]), float(a[X])): a for _, a in agg.iterrows()}


def gain_map(ctx: Context, noisy: bool, long: bool) -> GainMap:
    """The k × γ map of the paper's example (noisy: paper-noisy.yaml with the report's seeds),
    with its conditioning (see the module)."""
    return ctx.study(f"map-{noisy}-{long}", lambda: _make_map(ctx, noisy, long))


def _make_map(ctx: Context, noisy: bool, long: bool) -> GainMap:
    preset = PRESETS[noisy]
    short = ctx.horizon
    extra, window = window_overrides(ctx.scenario(preset), short, long)
    horizon = window[1]
    key = f"kg-{preset}-{horizon:g}s"
    seeds = ctx.seeds if noisy else 1
    # the copies: every noise-free map, and the short noisy one in a full report; the plant step
    # and sample time halved: the noise-free maps, the long one in a full report only (a quick
    # report, --duration, checks the sections, not the digits: it skips the costliest checks)
    full = ctx.duration is None
    perturb = PERTURB_REL if not noisy or (full and not long) else None
    halve = not noisy and (full or not long)
    sweep, command = ctx.sweep(key, preset, GRIDS, extra, seeds, perturb=perturb)
    sc = ctx.scenario(preset, *extra)
    rms_ref = reference_rms(sc, *window)
    bound = FOLLOWS * rms_ref
    ts = sc.simulation.sample_time
    base = _rows(sweep)
    others: dict[str, dict] = {}
    if perturb is not None:
        others[f"k, γ × (1 + {perturb:g})"] = _rows(sweep, perturb)
        others[f"k, γ × (1 − {perturb:g})"] = _rows(sweep, -perturb)
    checks = []
    if halve:  # the plant step halved, then the sample time halved at that plant step
        every = sc.output.every
        h = ts / sc.simulation.steps_per_sample / 2
        held = (*extra, f"simulation.plant_step={h!r}")
        step, step_cmd = ctx.sweep(f"{key}-plant-step", preset, GRIDS, held)
        slow = (*held, f"simulation.sample_time={ts / 2!r}", f"output.every={2 * every}")
        half, half_cmd = ctx.sweep(f"{key}-half-ts", preset, GRIDS, slow)
        steps, halves = _rows(step), _rows(half)
        others[f"plant step {h * 1e3:g} ms"] = steps
        checks = [step_cmd, half_cmd]
    else:
        steps, halves = {}, {}
    points = {}
    table = sweep.table
    if PERTURB in table:
        table = table[table[PERTURB] == 0.0]
    for (k, g), a in base.items():
        runs = table[(table[Y] == k) & (table[X] == g)]
        ok = runs[runs["status"] != "diverged"]
        div = runs.loc[runs["status"] == "diverged", "diverged_at"]
        interval = mean_interval(ok[METRIC].to_numpy(dtype=float))
        point = Point(
            k,
            g,
            int(a["runs"]),
            int(a["diverged"]),
            float(a["diverged_at.mean"]),
            float(div.min()) if len(div) else math.nan,
            interval,
            wilson(int(a["diverged"]), int(a["runs"])),
            verdict_of(a, bound),
            euler_radius(k, g, ts),
        )
        mine = printed(a, bound)
        compared = [(name, rows.get((k, g))) for name, rows in others.items()]
        for name, row in compared:
            if row is not None and printed(row, bound) != mine:
                point.fragile.append(f"{name}: {printed(row, bound)}")
        if (k, g) in halves and (k, g) in steps:
            a_step, a_half = steps[(k, g)], halves[(k, g)]
            if printed(a_half, bound) != printed(a_step, bound):
                point.fragile.append(
                    f"Ts/2 (plant step held at {ts / sc.simulation.steps_per_sample / 2 * 1e3:g} "
                    f"ms): {printed(a_half, bound)}"
                )
        rows_all = [a, *[r for _, r in compared if r is not None]]
        if (k, g) in halves:
            rows_all.append(halves[(k, g)])
        column = "diverged_at.mean" if point.all_diverged else f"{METRIC}.mean"
        point.spread = relative_spread([float(r[column]) for r in rows_all])
        points[(k, g)] = point
    return GainMap(
        sweep, command, noisy, horizon, window, rms_ref, points, checks, perturb is not None, halve
    )


@dataclass
class Best:
    """The best gains: chosen on the report's seeds, the cells tied with them, and the fresh-seed
    confirmation (each candidate's interval on as many new seeds)."""

    gains: tuple[str, ...]
    reason: str
    chosen: Point | None = None
    tied: list[Point] = field(default_factory=list)
    fresh: dict[tuple[float, float], Interval] = field(default_factory=dict)
    fresh_diverged: dict[tuple[float, float], int] = field(default_factory=dict)
    fresh_command: str = ""
    fresh_seeds: tuple[int, int] = (0, 0)

    @property
    def confirmed(self) -> bool:
        """On the fresh seeds the chosen point has no diverged seed and is tied with the lowest
        fresh mean among the candidates."""
        if self.chosen is None or not self.fresh:
            return False
        key = (self.chosen.k, self.chosen.gamma)
        if self.fresh_diverged.get(key, 1):
            return False
        clean = {k: i for k, i in self.fresh.items() if not self.fresh_diverged.get(k, 1)}
        top = best(clean)
        return top == key or (top is not None and key in tied_with(top, clean))


def best_gains(ctx: Context) -> tuple[tuple[str, ...], str]:
    """The best of the noisy map over the short horizon (`choose`), as the Context takes it."""
    chosen = choose(ctx)
    return chosen.gains, chosen.reason


def choose(ctx: Context) -> Best:
    return ctx.study("best", lambda: _choose(ctx))


def _choose(ctx: Context) -> Best:
    """Among the points of the noisy short map where no seed diverged, the lowest mean
    rms_error_steady over the report's seeds; every point whose interval overlaps its own is
    tied with it; then the chosen point and those tied with it run again on as many fresh seeds."""
    m = gain_map(ctx, noisy=True, long=False)
    candidates = {
        key: p.interval
        for key, p in m.points.items()
        if p.runs and not p.diverged and math.isfinite(p.mean)
    }
    top = best(candidates)
    if top is None:
        return Best(
            GOOD_GAINS,
            "the gains of configs/compare-noisy.yaml: no point of the noisy k × γ map ran "
            "without a diverged seed",
        )
    chosen = m.points[top]
    tied = [m.points[key] for key in tied_with(top, candidates)]
    tied.sort(key=lambda p: p.mean)
    result = Best(
        (f"estimator.k={tick(chosen.k)}", f"estimator.gamma={tick(chosen.gamma)}"),
        f"of the {len(candidates)} points of the noisy k × γ map where no seed diverged over "
        f"{m.horizon:g} s, the one with the lowest mean {METRIC} over its {m.seeds} seeds",
        chosen,
        tied,
    )
    # the fresh seeds: after the map's (noise.seed … noise.seed + n − 1)
    sc = ctx.scenario("paper-noisy")
    first = sc.noise.seed + ctx.seeds
    cells = [chosen, *tied]
    extra, _ = window_overrides(sc, ctx.horizon, False)
    commands = []
    for p in cells:
        grids = [f"estimator.k={tick(p.k)}", f"estimator.gamma={tick(p.gamma)}"]
        fresh, command = ctx.sweep(
            f"best-fresh-k{tick(p.k)}-g{tick(p.gamma)}",
            "paper-noisy",
            grids,
            (*extra, f"noise.seed={first}"),
            ctx.seeds,
        )
        commands.append(command)
        runs = fresh.table
        ok = runs[runs["status"] != "diverged"]
        result.fresh[(p.k, p.gamma)] = mean_interval(ok[METRIC].to_numpy(dtype=float))
        result.fresh_diverged[(p.k, p.gamma)] = int((runs["status"] == "diverged").sum())
    command = commands[0] + (
        f" (and likewise for the {len(commands) - 1} tied points)" if len(commands) > 1 else ""
    )
    result.fresh_command = command
    result.fresh_seeds = (first, first + ctx.seeds - 1)
    return result


def tick(v: float) -> str:
    """A grid value as an override writes it: 10, 0.5, 10000."""
    return str(int(v)) if float(v).is_integer() else f"{v:g}"
