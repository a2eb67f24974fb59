"""The report's section "When the plant is not the compensator's LuGre": the paper's compensator,
which assumes LuGre with known σ0, σ1, σ2, on the paper's example with each friction model of the
plant (docs/model.md §10), and with a wrong σ0 or a different vs.

The rules, stated here and in the section (none is set from a result):

- Each plant model is built from the paper's LuGre values (the keys it has, docs/model.md §10),
  its friction states starting at rest (plant.initial.bristle = 0 for every row, the LuGre one
  too: the paper's z(0) = 1 m has no meaning for the other models).
- The compensator's nominal σ0, σ1, σ2 are the plant model's LuGre equivalent (the documented
  rule of controller.nominal, frictionlab.model.controllers.nominal), and the paper's σ0 = 5 N/m,
  σ1 = 2√5 N s/m where the model has none (Dahl's σ1; the static models' σ0 and σ1). A σ0
  column multiplies that nominal σ0 (ρ = σ0/σ1 and c follow it); a vs column changes the plant's
  vs with the controller as it was, since vs is not a value the compensator assumes (α(v) is
  learned through the fuzzy weights).
- A cell *tracks* by the claim table's criterion (no divergence, rms_error_steady ≤ FOLLOWS ×
  rms(y_d) over [steady_after, T]); it *helps* when its error is below PD's on the same plant
  (the same gains, no compensation). A mismatch *breaks* the compensator where a cell does not
  track or does not help. Noisy (configs/compare-noisy.yaml, the report's seeds), each verdict is
  judged on the t interval of the mean over the seeds (frictionlab.studies.statistics.judge):
  holds, fails, or undecided when the interval straddles the criterion.
"""

from __future__ import annotations

import json
import math

import numpy as np

from frictionlab.figures.friction import mismatch_figure
from frictionlab.loop.run import Run
from frictionlab.model.registry import FRICTIONS
from frictionlab.report.context import Context
from frictionlab.report.criteria import FOLLOWS
from frictionlab.report.maps import reference_rms
from frictionlab.report.markdown import code, num, table
from frictionlab.studies.lugre1995 import model_override
from frictionlab.studies.statistics import Interval, judge, mean_interval

PLANTS = ("lugre", "elasto-plastic", "gms", "dahl", "stribeck", "karnopp")
SIGMA0 = (0.25, 0.5, 2.0, 4.0)  # × the nominal σ0
VS = (0.1, 10.0)  # × the plant's vs
PAPER = {"sigma0": 5.0, "sigma1": 4.47213595499958}  # the nominal a model without one gets
METRIC = "rms_error_steady"
PRESETS = {False: "full-state", True: "compare-noisy"}
PD = "controller.kind=pd"


def plant(ctx: Context, preset: str, kind: str) -> tuple[str, ...]:
    """The overrides of the plant model `kind`, from the preset's LuGre values, at rest."""
    base = ctx.scenario(preset).plant.friction.model_dump()
    return (model_override(kind, base), "plant.initial.bristle=0")


def plant_vs(ctx: Context, preset: str, kind: str, factor: float) -> tuple[str, ...] | None:
    """The same with the plant's vs × `factor` (None for a model without a vs)."""
    base = ctx.scenario(preset).plant.friction.model_dump()
    if kind == "dahl":
        return None
    return (model_override(kind, {**base, "vs": base["vs"] * factor}), "plant.initial.bristle=0")


def nominal(ctx: Context, preset: str, kind: str, factor: float = 1.0) -> str:
    """controller.nominal of the section's rule, σ0 × `factor`."""
    section = json.loads(plant(ctx, preset, kind)[0].split("=", 1)[1])
    eq = FRICTIONS.get(kind).model_validate(section).lugre_equivalent()
    values = {k: PAPER[k] if eq[k] is None else float(eq[k] or 0.0) for k in ("sigma0", "sigma1")}
    values["sigma0"] *= factor
    return "controller.nominal=" + json.dumps(values)


def seeds(ctx: Context, noisy: bool) -> list[tuple[str, ...]]:
    return [(f"noise.seed={1 + i}",) for i in range(ctx.seeds)] if noisy else [()]


def cell(ctx: Context, preset: str, noisy: bool, extra: tuple[str, ...]) -> Interval:
    """The mean rms_error_steady over the seeds (NaN where a seed diverged)."""
    runs: list[Run] = [ctx.run(preset, *extra, *s) for s in seeds(ctx, noisy)]
    if any(r.diverged for r in runs):
        return Interval(len(runs), math.nan, math.nan, math.nan)
    return mean_interval(r.metrics[METRIC] for r in runs)


def columns() -> list[str]:
    return ["matched"] + [f"σ0 × {f:g}" for f in SIGMA0] + [f"plant vs × {f:g}" for f in VS]


def grid(ctx: Context, noisy: bool) -> tuple[dict, dict]:
    """(cells, PD): (model, column) → Interval of the compensator's error, and PD's on the same
    plant."""
    preset = PRESETS[noisy]
    cells, pd = {}, {}
    for kind in PLANTS:
        for col, factor in [("matched", 1.0), *((f"σ0 × {f:g}", f) for f in SIGMA0)]:
            extra = (*plant(ctx, preset, kind), nominal(ctx, preset, kind, factor))
            cells[(kind, col)] = cell(ctx, preset, noisy, extra)
        pd[(kind, "matched")] = cell(ctx, preset, noisy, (*plant(ctx, preset, kind), PD))
        for f in VS:
            col = f"plant vs × {f:g}"
            changed = plant_vs(ctx, preset, kind, f)
            if changed is None:
                continue
            cells[(kind, col)] = cell(ctx, preset, noisy, (*changed, nominal(ctx, preset, kind)))
            pd[(kind, col)] = cell(ctx, preset, noisy, (*changed, PD))
    for key in list(cells):
        pd.setdefault(key, pd[(key[0], "matched")])
    return cells, pd


def verdicts(c: Interval, p: Interval, bound: float) -> tuple[str, str]:
    """(tracks, helps) as holds / fails / undecided at n seeds ("fails" for a divergence)."""
    if not math.isfinite(c.value):
        return "fails", "fails"
    tracks = judge(c, bound, below=True)
    helps = judge(c, p.value, below=True) if math.isfinite(p.value) else judge(c, math.inf)
    return str(tracks), str(helps)


def section(ctx: Context) -> str:
    cols = columns()
    free = ctx.scenario(PRESETS[False])
    window = f"[{free.metrics.steady_after:g}, {free.simulation.duration:g}] s"
    parts = [
        "## When the plant is not the compensator's LuGre",
        "The paper's compensator assumes LuGre with known σ0, σ1, σ2. Here it runs the paper's "
        "example on each friction model of the plant (docs/model.md §10, built from the paper's "
        "LuGre values, friction states from rest), with its nominal σ0, σ1, σ2 the plant "
        "model's LuGre equivalent (the rule of `controller.nominal`; the paper's σ0 = 5 N/m, "
        "σ1 = 2√5 N s/m where the model has none), then with that σ0 multiplied (a wrong σ0) "
        "and with the plant's vs changed (vs is not a value the compensator assumes: it learns "
        f"α(v)). {METRIC} [m] over {window}; a cell *tracks* when it does not diverge and "
        f"its error is ≤ {FOLLOWS:.0%} of rms(y_d) (the claim table's criterion), and *helps* "
        "when its error is below PD's with the same gains on the same plant; a mismatch "
        "*breaks* the compensator where it does not track or does not help (frictionlab."
        "report.mismatch).",
    ]
    for noisy in (False, True):
        preset = PRESETS[noisy]
        sc = ctx.scenario(preset)
        t0, t1 = sc.metrics.steady_after, sc.simulation.duration
        if t1 <= t0:
            t0 = 0.0
        bound = FOLLOWS * reference_rms(sc, t0, t1)
        cells, pd = grid(ctx, noisy)
        body, broken = [], []
        values = np.full((len(PLANTS), len(cols)), np.nan)
        for i, kind in enumerate(PLANTS):
            row: list[object] = [code(kind)]
            for j, col in enumerate(cols):
                if (kind, col) not in cells:
                    row.append("— (no vs)")
                    continue
                c, p = cells[(kind, col)], pd[(kind, col)]
                values[i, j] = c.value
                tracks, helps = verdicts(c, p, bound)
                shown = (
                    "diverged"
                    if not math.isfinite(c.value)
                    else (num(c.value) if c.n == 1 else c.text(".3g"))
                )
                mark = (
                    ""
                    if tracks == helps == "holds"
                    else " ✗"
                    if "fails" in (tracks, helps)
                    else " ?"
                )
                row.append(f"{shown}{mark}")
                if mark:
                    broken.append(f"{code(kind)} {col} (tracks: {tracks}, helps: {helps})")
            pdm = pd[(kind, "matched")]
            row.append(num(pdm.value) if pdm.n == 1 else pdm.text(".3g"))
            body.append(row)
        est = sc.estimator.model_dump()
        gains = ", ".join(f"{k} = {est[k]:g}" for k in ("k", "gamma") if k in est)
        what = (
            f"noisy ({code(ctx.shown(ctx.preset(preset)))}: the {est['kind']} filter {gains}, "
            f"noise std {sc.noise.std:g} m, {ctx.seeds} seeds: mean [95 % t interval])"
            if noisy
            else f"noise-free, the true velocity ({code(ctx.shown(ctx.preset(preset)))})"
        )
        img = ctx.figure(
            f"mismatch-{'noisy' if noisy else 'free'}",
            mismatch_figure(PLANTS, cols, values, f"{METRIC} [m], {what.split(' (')[0]}", bound),
        )
        parts += [
            f"### {what[0].upper() + what[1:]}",
            f"Bound for *tracks*: {num(bound)} m. ✗: breaks (does not track, or no better than "
            "PD); ?: undecided at the seeds run.",
            table(
                ["plant model"] + cols + ["PD, matched plant"], body, "l" + "r" * (len(cols) + 1)
            ),
            f"![{METRIC} of each plant model under each mismatch]({img})",
            "Breaks: " + ("; ".join(broken) if broken else "none") + ".",
        ]
        worst = []
        for i, kind in enumerate(PLANTS):
            base = values[i, 0]
            if not math.isfinite(base):
                continue
            ratios = {
                cols[j]: values[i, j] / base
                for j in range(1, len(cols))
                if math.isfinite(values[i, j])
            }
            if ratios:
                col = max(ratios, key=lambda c: ratios[c])
                worst.append(f"{code(kind)}: {col} ({ratios[col]:.2g}× its matched error)")
        parts.append("The most harmful column per plant: " + "; ".join(worst) + ".")
    parts.append(
        "Commands: each cell is "
        + code(
            ctx.command(
                PRESETS[False],
                *plant(ctx, PRESETS[False], "gms"),
                nominal(ctx, PRESETS[False], "gms", 2.0),
            )
        )
        + " with its model and factor (noisy: the seeds by --set noise.seed=…)."
    )
    return "\n\n".join(parts)
