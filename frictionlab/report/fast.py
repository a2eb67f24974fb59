"""The claim that the filter is "applicable to fast time-varying signals" (Sec. 2), open loop.

The paper argues against Park et al.'s adaptive differential filter [11], whose equations could
not be found: the test compares the paper's filter with its own linear part — the same observer
without the switching term −ε̂_T sgn(e_T), an adaptive observer of the kind the paper improves on
(frictionlab's `high-gain` with α1/ε = k, α2/ε² = γ is that observer, integrated exactly) — and,
as references, with the finite difference and Levant's differentiator tuned to each signal
(L = the signal's own max|y''|).

The signals: the paper's y_d = 3 sin(0.02πt) and faster sines with the same velocity amplitude
3·0.02π m/s, sampled at the paper example's Ts, noise-free (the claim is about the signal's speed;
under noise every differentiator trades lag for noise, the maps show it in the loop). Each record
lasts FAST_PERIODS periods (at least FAST_MIN_DURATION); the error is over its second half.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import yaml

from frictionlab.openloop.estimate import estimate
from frictionlab.openloop.sources import signal_source
from frictionlab.report.context import Context
from frictionlab.report.criteria import FOLLOWS, Claim, gains
from frictionlab.report.markdown import code, pct, table
from frictionlab.report.paper import FAST

FREQUENCIES = (0.01, 0.03, 0.1, 0.3, 1.0, 3.0)  # [Hz]; 0.01 Hz is the paper's y_d
FAST_PERIODS = 10
FAST_MIN_DURATION = 60.0  # [s]


@dataclass
class FastResult:
    columns: list[tuple[str, str]]  # (label, estimator spec)
    errors: dict[tuple[str, float], float]  # (label, f) → rms(v̂ − y')/rms(y') over the 2nd half
    specs: dict[float, dict]  # f → the signal spec


def _variants(ctx: Context) -> list[tuple[str, str]]:
    est = ctx.scenario("paper").estimator
    sets = [("published", float(est.k), float(est.gamma))]  # type: ignore[attr-defined]
    values = dict(o.removeprefix("estimator.").split("=", 1) for o in ctx.good)
    sets.append((gains(ctx.good), float(values["k"]), float(values["gamma"])))
    out = [("finite difference", "finite-difference")]
    for label, k, g in sets:
        out.append((f"filter, {label}", f"adaptive:k={k:g},gamma={g:g}"))
        out.append(
            (
                f"its linear part, {label}",
                f"high-gain:epsilon={1 / k!r},alpha1=1,alpha2={g / k**2!r}",
            )
        )
    return out


def run(ctx: Context) -> FastResult:
    return ctx.study("fast", lambda: _run(ctx))


def _run(ctx: Context) -> FastResult:
    ts = ctx.scenario("paper").simulation.sample_time
    ref = ctx.scenario("paper").reference
    speed = float(ref.amplitude) * 2 * math.pi * float(ref.frequency)  # type: ignore[attr-defined]
    columns = _variants(ctx)
    errors: dict[tuple[str, float], float] = {}
    specs = {}
    folder = ctx.scratch / "fast-signals"
    folder.mkdir(parents=True, exist_ok=True)
    for f in FREQUENCIES:
        duration = max(FAST_MIN_DURATION, FAST_PERIODS / f)
        if ctx.duration is not None:
            duration = min(duration, max(ctx.duration, 2 * ts * 10))
        spec = {
            "name": f"sine-{f:g}hz",
            "kind": "sine",
            "amplitude": speed / (2 * math.pi * f),
            "frequency": f,
            "sample_time": ts,
            "duration": duration,
        }
        specs[f] = spec
        path = folder / f"sine-{f:g}hz.yaml"
        path.write_text(yaml.safe_dump(spec, sort_keys=False))
        levant = f"levant:lipschitz={speed * 2 * math.pi * f!r}"
        variants = [v for _, v in columns] + [levant]
        result = estimate(signal_source(path), variants, skip=duration / 2)
        rms_v = speed / math.sqrt(2)
        for (label, _), e in zip([*columns, ("Levant, L = max|y''|", levant)], result.estimates):
            errors[(label, f)] = e.metrics["rms_error"] / rms_v
    columns.append(("Levant, L = max|y''|", "levant:lipschitz=max|y''|"))
    return FastResult(columns, errors, specs)


def reach(result: FastResult, label: str) -> float:
    """The highest frequency up to which `label` follows y' (every lower one too); 0: none."""
    top = 0.0
    for f in FREQUENCIES:
        if result.errors.get((label, f), math.inf) <= FOLLOWS:
            top = f
        else:
            break
    return top


def claim(ctx: Context) -> Claim:
    result = run(ctx)
    sets = ["published", gains(ctx.good)]
    parts, verdicts = [], []
    for s in sets:
        mine, linear = reach(result, f"filter, {s}"), reach(result, f"its linear part, {s}")
        verdicts.append(mine > linear)
        worse = [
            f
            for f in FREQUENCIES
            if result.errors[(f"filter, {s}", f)] > result.errors[(f"its linear part, {s}", f)]
        ]
        parts.append(
            f"{s}: the filter follows y' up to {_hz(mine)}, its linear part up to {_hz(linear)}; "
            f"the filter's error exceeds its linear part's at {len(worse)} of "
            f"{len(FREQUENCIES)} frequencies"
        )
    fd = reach(result, "finite difference")
    lev = reach(result, "Levant, L = max|y''|")
    measured = (
        "; ".join(parts)
        + f". For reference, noise-free: the finite difference follows up to {_hz(fd)}, Levant's "
        f"differentiator (L = max|y''|) up to {_hz(lev)} (table in Beyond the paper)"
    )
    if all(verdicts):
        verdict = "**holds**"
    elif any(verdicts):
        verdict = (
            "**fails** with "
            + (sets[0] if not verdicts[0] else sets[1])
            + "; holds with the other gains"
        )
    else:
        verdict = (
            "**fails**: the switching term does not extend the frequencies the filter follows; "
            "its range is its linear part's (bandwidth √γ)"
        )
    return Claim(
        FAST.cell(),
        measured,
        ["frictionlab estimate SINE.yaml -e " + " -e ".join(v for _, v in result.columns[:-1])],
        f"the highest test frequency at which the filter follows y' (rms(v̂ − y') ≤ {pct(FOLLOWS)} "
        "of rms(y') over the record's second half) is above its linear part's, with the published "
        "and with the best gains",
        verdict,
    )


def _hz(f: float) -> str:
    return f"{f:g} Hz" if f > 0 else "none of the frequencies"


def section(ctx: Context) -> str:
    """### Fast time-varying signals: the table behind the claim."""
    result = run(ctx)
    head = ["f [Hz]", "amplitude [m]"] + [label for label, _ in result.columns]
    rows = []
    for f in FREQUENCIES:
        cells = [f"{f:g}", f"{result.specs[f]['amplitude']:.3g}"]
        for label, _ in result.columns:
            e = result.errors.get((label, f), math.nan)
            text = pct(e)
            cells.append(f"**{text}**" if e <= FOLLOWS else text)
        rows.append(cells)
    spec = result.specs[FREQUENCIES[0]]
    return "\n\n".join(
        [
            "### Fast time-varying signals (open loop)",
            "The filter alone on sines of rising frequency with the velocity amplitude of the "
            f"paper's y_d ({spec['amplitude'] * 2 * math.pi * FREQUENCIES[0]:.4g} m/s), sampled at "
            f"{spec['sample_time'] * 1e3:g} ms, noise-free, {FAST_PERIODS} periods (at least "
            f"{FAST_MIN_DURATION:g} s) each: rms(v̂ − y')/rms(y') over the second half (bold: "
            f"≤ {pct(FOLLOWS)}). Park et al.'s filter [11] could not be found; the filter's linear "
            "part (no switching term, the same k and γ) stands for the adaptive observer it "
            "improves on. Each signal is a signal spec `kind: sine, amplitude: A, frequency: f, "
            f"sample_time: {spec['sample_time']:g}, duration: D`, run with "
            + code("frictionlab estimate SINE.yaml -e …")
            + " and the estimators of the columns: "
            + ", ".join(code(v) for _, v in result.columns)
            + ".",
            table(head, rows, "rr" + "r" * len(result.columns)),
        ]
    )
