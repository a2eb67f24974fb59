"""The validation experiments of the LuGre model (Canudas de Wit, Olsson, Åström & Lischinsky,
"A new model for control of systems with friction", IEEE TAC 40(3), 1995), run on any friction
model of the plant, measured and judged (docs/friction.md).

Each experiment is a preset in configs/lugre-1995/ and a measure of its run:

- `presliding`: a force ramped to 0.95 fs and back on a unit mass. The tangent stiffness on the
  virgin branch (the slope du/dy of a cubic fit of y against u over 0.02 ≤ u ≤ 0.12 N, where the
  fit's intercept takes the ramp's constant lag), the largest |y|, and what stays after unloading.
  Holds when the stiffness is within STIFFNESS_TOL of σ0 and |y| stays below PRESLIDING × fs/σ0:
  a spring of stiffness σ0, not sliding.
- `frictional_lag`: the contact moved at 1.5 + cos(ωt) mm/s. Over the last whole period, the
  loop's area ∮F dv (the shoelace formula; > 0 when the loop in the (v, F) plane runs
  clockwise, F above on the way up) and its width at the mean velocity
  (F while accelerating − F while decelerating, each interpolated at that velocity). Holds when
  the areas strictly increase over the frequencies asked, each is more than LOOP of its bounding
  box (a loop, not round-off) and every width is positive (F higher while the velocity rises:
  the friction lags it).
- `breakaway`: a force ramped at a rate γ on a mass at rest. The break-away force is the largest
  friction force before |v| first exceeds SLIDING = 10 vs (the force at which it slides). Holds when
  it strictly falls from each rate asked to the next.
- `stick_slip`: a spring of k_s pulled at v_p. A stick phase is a stretch of at least STICK_TIME
  with |v| < STICK_SPEED = vs/10; counted over the last half of the run, with the period (between slip onsets)
  and the spring force at break-away. Holds when the mass sticks at the preset's v_p and a critical
  pull velocity exists above which it does not (found by bisection, `critical_velocity`).

The speeds are those of the 1995 set's vs = 1 mm/s for every model (Dahl has no vs). Every
measure reads a run's recorded signals (output.every = 1 where a measure needs every
sample); `Runner` makes the runs, so that the report can keep and cite them.
"""

from __future__ import annotations

import itertools
import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from frictionlab.loop.run import Run
from frictionlab.model.registry import FRICTIONS

PRESETS = {
    "presliding": "lugre-1995/presliding",
    "frictional_lag": "lugre-1995/frictional-lag",
    "breakaway": "lugre-1995/breakaway",
    "stick_slip": "lugre-1995/stick-slip",
}
STIFFNESS_TOL = 0.02  # the tangent stiffness within 2 % of σ0
PRESLIDING = 10.0  # |y| < 10 fs/σ0: still presliding (the bristle's reach is about fs/σ0)
VIRGIN = (0.02, 0.12)  # the force range of the stiffness fit [N]
# the speeds that tell sliding from sticking, those of the 1995 set's vs = 1 mm/s, for every model
SLIDING = 0.01  # |v| > 10 vs = 10 mm/s: sliding [m/s]
STICK_SPEED = 1e-4  # |v| < vs/10 = 0.1 mm/s: stuck [m/s]
STICK_TIME = 0.02  # [s] a stick phase lasts at least this long
LOOP = 1e-6  # a lag loop's area over its bounding box's: above a memoryless curve's (< 1e-9)
OMEGAS = (1.0, 10.0, 25.0)  # [rad/s], the frequencies of the 1995 figure
RATES = (1.0, 2.0, 5.0, 10.0, 20.0, 50.0)  # [N/s], the range of the 1995 figure
WIDE_RATES = (0.1, 0.3, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 300.0, 1000.0)

Runner = Callable[..., Run]  # (preset, *overrides) → a run (frictionlab.report.context.Context.run)


@dataclass
class Verdict:
    """A claim of the 1995 paper, the criterion it is judged by, what was measured, the word."""

    claim: str
    criterion: str
    measured: str
    holds: bool
    numbers: dict = field(default_factory=dict)

    @property
    def word(self) -> str:
        return "holds" if self.holds else "fails"


def friction_values(run: Run) -> dict[str, float]:
    """σ0 [N/m] (the model's LuGre equivalent; NaN when it has none) and fs [N] (fc for Dahl) of
    the run's plant."""
    f = run.scenario.plant.friction
    sigma0 = f.lugre_equivalent()["sigma0"]
    return {
        "sigma0": math.nan if sigma0 is None else float(sigma0),
        "fs": float(getattr(f, "fs", getattr(f, "fc", math.nan))),
    }


def model_override(kind: str, friction: dict, **extra) -> str:
    """`plant.friction=…` for the model `kind` with the keys it takes of the LuGre section
    `friction` (the same σ0, σ1, σ2, fc, fs, vs where it has them), and `extra`."""
    model = FRICTIONS.get(kind)
    values = {k: v for k, v in friction.items() if k in model.model_fields and k != "kind"}
    return "plant.friction=" + json.dumps({"kind": kind, **values, **extra})


# --- presliding --------------------------------------------------------------------------------


@dataclass
class Presliding:
    stiffness: float  # tangent du/dy on the virgin branch [N/m]
    reach: float  # the largest |y| [m]
    peak_force: float  # the largest |u| [N]
    secant: float  # peak force / y at the first peak [N/m]
    residue: float  # y after the first unloading to u = 0, over y at the first peak [-]


def presliding(run: Run) -> Presliding:
    s = run.signals
    _t, y, u = s["time"], s["position"], s["control"]
    first_peak = int(np.argmax(u))  # the end of the first ramp
    virgin = (u[: first_peak + 1] >= VIRGIN[0]) & (u[: first_peak + 1] <= VIRGIN[1])
    if virgin.sum() < 8:
        nan = math.nan
        return Presliding(nan, float(np.max(np.abs(y))), float(np.max(np.abs(u))), nan, nan)
    uu, yy = u[: first_peak + 1][virgin], y[: first_peak + 1][virgin]
    # y = c + u/k + b u² + d u³: the slope at u → 0 of the virgin branch
    coefficients = np.polyfit(uu, yy, 3)
    stiffness = 1.0 / coefficients[-2]
    drops = np.nonzero(u[first_peak:] < u[first_peak])[0]
    end_hold = first_peak + (int(drops[0]) if drops.size else u.size - first_peak)
    y_peak = float(np.max(y[:end_hold]))
    unloaded = np.nonzero(u[end_hold:] <= 0.0)[0]
    residue = (
        float(y[end_hold + unloaded[0]] / y_peak) if unloaded.size and y_peak > 0 else math.nan
    )
    return Presliding(
        float(stiffness),
        float(np.max(np.abs(y))),
        float(np.max(np.abs(u))),
        float(u[first_peak] / y_peak) if y_peak > 0 else math.nan,
        residue,
    )


def presliding_verdict(run: Run) -> Verdict:
    m, v = presliding(run), friction_values(run)
    ratio = m.stiffness / v["sigma0"]
    bound = PRESLIDING * v["fs"] / v["sigma0"]
    holds = bool(abs(ratio - 1.0) <= STIFFNESS_TOL and m.reach < bound)
    return Verdict(
        "a force below break-away gives a spring-like displacement, of stiffness σ0",
        f"tangent stiffness within {100 * STIFFNESS_TOL:g} % of σ0 and |y| < "
        f"{PRESLIDING:g} fs/σ0 = {1e6 * bound:.3g} µm under ±{m.peak_force:.4g} N",
        f"stiffness {m.stiffness:.6g} N/m ({100 * (ratio - 1):+.2f} % of σ0); |y| ≤ "
        f"{1e6 * m.reach:.3g} µm; secant {m.secant / v['sigma0']:.3g} σ0 at the peak; "
        f"{100 * m.residue:.0f} % of the peak displacement stays after unloading",
        holds,
        {"stiffness": m.stiffness, "reach": m.reach, "secant": m.secant, "residue": m.residue},
    )


# --- frictional lag ----------------------------------------------------------------------------


def lag_overrides(omega: float) -> tuple[str, ...]:
    """The frictional-lag preset at ω [rad/s]."""
    return (f"controller.frequency={omega / (2 * math.pi)!r}",)


@dataclass
class Loop:
    omega: float
    area: float  # ∮ F dv over the last period [N m/s], > 0 clockwise in (v, F)
    width: float  # F(accelerating) − F(decelerating) at the mean velocity [N]
    velocity: np.ndarray  # the last period
    force: np.ndarray
    box: float = math.nan  # (max F − min F)(max v − min v) over the period [N m/s]


def lag_loop(run: Run, omega: float) -> Loop:
    s = run.signals
    t, v, f = s["time"], s["velocity"], s["friction"]
    period = 2 * math.pi / omega
    last = t >= t[-1] - period
    vv, ff = v[last], f[last]
    area = 0.5 * float(np.sum(vv * np.roll(ff, -1) - np.roll(vv, -1) * ff))
    mean = 0.5 * (vv.max() + vv.min())
    box = float((ff.max() - ff.min()) * (vv.max() - vv.min()))
    return Loop(omega, -area, crossing(vv, ff, mean, 1) - crossing(vv, ff, mean, -1), vv, ff, box)


def crossing(v: np.ndarray, f: np.ndarray, level: float, direction: int) -> float:
    """F where v first crosses `level` rising (direction 1) or falling (−1), interpolated
    linearly between the two samples around it (the nearest sample's F would carry the curve's
    slope times a sample's change of v: a width even for a memoryless curve). NaN if it does
    not."""
    d = direction * (v - level)
    i = np.nonzero((d[:-1] < 0) & (d[1:] >= 0))[0]
    if i.size == 0:
        return math.nan
    j = int(i[0])
    w = (level - v[j]) / (v[j + 1] - v[j])
    return float(f[j] + w * (f[j + 1] - f[j]))


def lag_verdict(loops: Sequence[Loop]) -> Verdict:
    areas = [lp.area for lp in loops]
    widths = [lp.width for lp in loops]
    widening = all(b > a for a, b in itertools.pairwise(areas))
    # a loop, not round-off: its area a fraction LOOP of its bounding box
    loops_open = all(lp.area > LOOP * lp.box for lp in loops)
    holds = bool(widening and loops_open and all(w > 0 for w in widths))
    return Verdict(
        "the friction force lags the velocity: a hysteresis loop that widens with the frequency",
        "the loop's area ∮F dv strictly increases over ω = "
        + ", ".join(f"{lp.omega:g}" for lp in loops)
        + f" rad/s, each encloses more than {LOOP:g} of its (v, F) bounding box, and F is "
        "higher while the velocity rises than while it falls",
        "areas "
        + ", ".join(f"{a:.3g}" for a in areas)
        + " N m/s; widths at the mean velocity "
        + ", ".join(f"{w:.3g}" for w in widths)
        + " N",
        holds,
        {"areas": areas, "widths": widths},
    )


# --- varying break-away ------------------------------------------------------------------------


def ramp_overrides(rate: float, fs: float = 1.5) -> tuple[str, ...]:
    """The break-away preset at γ [N/s]: the ramp, and a run long enough to break away (twice
    fs/γ, at least 0.05 s)."""
    duration = max(0.05, 2.0 * fs / rate)
    points = [[0.0, 0.0], [duration, rate * duration]]
    return (f"controller.points={json.dumps(points)}", f"simulation.duration={duration!r}")


def breakaway_force(run: Run) -> float:
    """The largest friction force before |v| first exceeds SLIDING [N] (NaN if it never
    slides)."""
    s = run.signals
    v, f = s["velocity"], s["friction"]
    sliding = np.nonzero(np.abs(v) > SLIDING)[0]
    if sliding.size == 0:
        return math.nan
    return float(np.max(f[: sliding[0] + 1]))


def breakaway_verdict(rates: Sequence[float], forces: Sequence[float]) -> Verdict:
    falls = all(b < a for a, b in itertools.pairwise(forces))
    holds = bool(falls and all(math.isfinite(f) for f in forces))
    return Verdict(
        "the break-away force falls as the rate of the applied force rises",
        "the break-away force strictly falls from each rate to the next over γ = "
        + ", ".join(f"{r:g}" for r in rates)
        + " N/s",
        ", ".join(f"{f:.4g} N at {r:g} N/s" for r, f in zip(rates, forces, strict=True)),
        holds,
        {"rates": list(rates), "forces": list(forces)},
    )


# --- stick-slip --------------------------------------------------------------------------------


def pull_overrides(velocity: float, duration: float | None = None) -> tuple[str, ...]:
    out = (f"controller.velocity={velocity!r}",)
    return out + ((f"simulation.duration={duration!r}",) if duration else ())


@dataclass
class StickSlip:
    sticks: int  # stick phases in the last half of the run
    period: float  # [s] mean time between slip onsets there (NaN with fewer than two)
    break_force: float  # [N] mean spring force at the slip onsets there
    peak_velocity: float  # [m/s] the largest v there


def stick_slip(run: Run) -> StickSlip:
    s = run.signals
    t, v, u = s["time"], s["velocity"], s["control"]
    late = t >= 0.5 * t[-1]
    stuck = (np.abs(v) < STICK_SPEED) & late
    edges = np.diff(np.concatenate([[0], stuck.astype(np.int8), [0]]))
    starts, ends = np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0]
    dt = t[1] - t[0] if t.size > 1 else math.nan
    keep = (ends - starts) * dt >= STICK_TIME
    starts, ends = starts[keep], ends[keep]
    onsets = ends[ends < t.size]  # where each stick phase ends: the slip begins
    period = float(np.mean(np.diff(t[onsets]))) if onsets.size > 1 else math.nan
    force = float(np.mean(u[onsets - 1])) if onsets.size else math.nan
    return StickSlip(int(starts.size), period, force, float(np.max(v[late])))


def sticks(run: Run) -> bool:
    return stick_slip(run).sticks > 0


def critical_velocity(
    run_at: Callable[[float], Run], low: float, high: float, rel: float = 0.01
) -> tuple[float, float]:
    """(low, high) bracketing the pull velocity above which the mass no longer sticks (within
    `rel`): `low` sticks, `high` does not (a ValueError if they do not)."""
    if not sticks(run_at(low)) or sticks(run_at(high)):
        raise ValueError(f"no stick-slip boundary between {low:g} and {high:g} m/s")
    while high - low > rel * low:
        mid = math.sqrt(low * high)
        if sticks(run_at(mid)):
            low = mid
        else:
            high = mid
    return low, high


def stick_slip_verdict(
    run: Run, bracket: tuple[float, float], checks: dict[float, bool]
) -> Verdict:
    m = stick_slip(run)
    pull = float(getattr(run.scenario.controller, "velocity", math.nan))
    crit = math.sqrt(bracket[0] * bracket[1])
    holds = bool(m.sticks > 0 and all(checks[f] == (f < 1.0) for f in checks))
    shown = ", ".join(f"{'sticks' if checks[f] else 'slides'} at {f:g} v_crit" for f in checks)
    return Verdict(
        "a mass pulled through a spring sticks and slips, and slides steadily above a critical "
        "pull velocity",
        f"stick phases (|v| < {1e3 * STICK_SPEED:g} mm/s for ≥ {1e3 * STICK_TIME:g} ms) in the second "
        f"half of the run at v_p = {pull:g} m/s, and a v_crit found by bisection with sticking "
        "below it and none above",
        f"{m.sticks} stick phases at {pull:g} m/s (period {m.period:.4g} s, break-away spring "
        f"force {m.break_force:.4g} N, v up to {m.peak_velocity:.3g} m/s); v_crit = {crit:.4g} "
        f"m/s (bracket {bracket[0]:.4g} … {bracket[1]:.4g}); {shown}",
        holds,
        {"sticks": m.sticks, "period": m.period, "v_crit": crit, "bracket": bracket},
    )


# --- steps -------------------------------------------------------------------------------------


def step_overrides(integrator: str, step: float, sample_time: float) -> tuple[str, ...]:
    """A preset run with `integrator` at the plant step h = `step` (substeps = Ts / h)."""
    substeps = max(1, round(sample_time / step))
    return (f"simulation.integrator={integrator}", f"simulation.substeps={substeps}")


def changes(values: Sequence[float]) -> list[float]:
    """|q(h/2) − q(h)| / |q(h/2)| for consecutive halvings of the step."""
    return [abs(b - a) / abs(b) if b else math.nan for a, b in itertools.pairwise(values)]
