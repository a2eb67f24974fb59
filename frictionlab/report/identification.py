"""The friction report's section "Identification": `frictionlab identify` on its own simulated
experiments (configs/identify/) with the 1995 parameter set, noise-free, with a 1 µm encoder,
with force noise and with both; how honest each uncertainty is; what the experiments need; and
what the LuGre fit makes of the other plant models.

The rules, stated here and in the section: a case *recovers* the set when every parameter is
within its tolerance (TOLERANCE: 1 % noise-free, as the issue asks; 0.1 % with the 1 µm encoder
alone; 1 % with 0.01 N of force noise), judged over the report's seeds on the t interval of the
mean |error| where the case is noisy. An uncertainty is *honest* when the spread of the errors
over the seeds is within a factor HONEST of it.
"""

from __future__ import annotations

import math

import numpy as np

from frictionlab.figures.friction import recovery_figure
from frictionlab.report.context import Context
from frictionlab.report.markdown import code, num, table
from frictionlab.store.force_records import ForceRecord, record_of, with_force_noise
from frictionlab.studies.identify import ORDER, Identification, identify
from frictionlab.studies.lugre1995 import model_override
from frictionlab.studies.statistics import judge, mean_interval

STEPS, CHIRP = "identify/velocity-steps", "identify/presliding-chirp"
ENCODER = "sensor.quantization.resolution=1e-6"  # a 1 µm encoder, rounding
FORCE_NOISE = 0.01  # [N]
CASES = {  # name → (encoder, force noise [N])
    "noise-free": (False, 0.0),
    "1 µm encoder": (True, 0.0),
    "0.01 N force noise": (False, FORCE_NOISE),
    "1 µm + 0.01 N": (True, FORCE_NOISE),
}
TOLERANCE = {
    "noise-free": 0.01,
    "1 µm encoder": 0.001,
    "0.01 N force noise": 0.01,
    "1 µm + 0.01 N": 0.01,
}
HONEST = 2.0
TRIALS = 20
AMPLITUDES = (0.1, 0.3, 1.0)  # [N] of the chirp, with the 1 µm encoder


def records(ctx: Context, *extra: str) -> tuple[ForceRecord, ForceRecord]:
    return record_of(ctx.run(STEPS, *extra)), record_of(ctx.run(CHIRP, *extra))


def truth(ctx: Context) -> dict[str, float]:
    f = ctx.scenario(STEPS).plant.friction
    return {k: float(getattr(f, k)) for k in ORDER}


def errors(result: Identification, true: dict[str, float]) -> dict[str, float]:
    return {k: result.values[k] / true[k] - 1.0 for k in ORDER}


def stds(result: Identification, kind: str) -> dict[str, float]:
    """The relative std each fit quotes: `jacobian` or the refits' `spread`."""
    out = {}
    for f in result.fits:
        source = f.jacobian_std if kind == "jacobian" else f.spread
        out.update({k: source.get(k, math.nan) / f.values[k] for k in f.values})
    return out


def section(ctx: Context) -> str:
    true = truth(ctx)
    mass = ctx.scenario(STEPS).plant.mass
    n = max(2, ctx.seeds)
    rows, figure_cases, honesty = [], {}, []
    for case, (encoder, noise) in CASES.items():
        extra = (ENCODER,) if encoder else ()
        steps, chirp = records(ctx, *extra)
        seeds = range(1, n + 1) if noise else [1]
        per_seed = []
        first: Identification | None = None
        for s in seeds:
            a = with_force_noise(steps, noise, 2 * s) if noise else steps
            b = with_force_noise(chirp, noise, 2 * s + 1) if noise else chirp
            trials = TRIALS if (s == 1 and (encoder or noise)) else 0
            result = identify(a, b, mass=mass, trials=trials, seed=s)
            per_seed.append(errors(result, true))
            first = first or result
        assert first is not None
        tol = TOLERANCE[case]
        cells: list[object] = [case]
        verdict_words = []
        for k in ORDER:
            values = [e[k] for e in per_seed]
            interval = mean_interval(abs(v) for v in values)
            if len(values) == 1:
                cells.append(f"{values[0]:+.1e}")
            else:
                mean = float(np.mean(values))
                sd = float(np.std(values, ddof=1))
                cells.append(f"{mean:+.1e} ± {sd:.1e}")
            verdict_words.append(judge(interval, tol, below=True).word)
        word = (
            "holds"
            if all(w == "holds" for w in verdict_words)
            else ("fails" if "fails" in verdict_words else f"undecided at {len(per_seed)} seeds")
        )
        cells.append(f"{100 * tol:g} %: **{word}**")
        rows.append(cells)
        figure_cases[case] = {k: float(np.mean([abs(e[k]) for e in per_seed])) for k in ORDER}
        if len(per_seed) > 1:
            jac, spread = stds(first, "jacobian"), stds(first, "spread")
            for k in ORDER:
                truth_spread = float(np.std([e[k] for e in per_seed], ddof=1))
                honesty.append(
                    [
                        case,
                        k,
                        f"{truth_spread:.2e}",
                        f"{jac[k]:.2e} ({truth_spread / jac[k]:.2g}×)",
                        f"{spread[k]:.2e} ({truth_spread / spread[k]:.2g}×)"
                        if math.isfinite(spread.get(k, math.nan))
                        else "—",
                    ]
                )
    img = ctx.figure("identify-recovery", recovery_figure(figure_cases, TOLERANCE))

    design = []
    for amplitude in AMPLITUDES:
        steps, chirp = records(ctx, ENCODER)
        small = record_of(ctx.run(CHIRP, ENCODER, f"controller.amplitude={amplitude!r}"))
        result = identify(steps, small, mass=mass, trials=0)
        e = errors(result, true)
        design.append([f"{amplitude:g} N", f"{e['sigma0']:+.2e}", f"{e['sigma1']:+.2e}"])

    base = ctx.scenario(STEPS).plant.friction.model_dump()
    others = []
    for kind in ("elasto-plastic", "gms", "dahl"):
        over = model_override(kind, base)
        steps, chirp = records(ctx, over)
        result = identify(steps, chirp, mass=mass, trials=0)
        eq = ctx.scenario(CHIRP, over).plant.friction.lugre_equivalent()
        fitted = result.values
        others.append(
            [
                code(kind),
                *(f"{fitted[k]:.4g}" for k in ORDER),
                num(eq["sigma0"] or math.nan, 4),
                f"{result.presliding.residual_rms if result.presliding else math.nan:.2g} m",
            ]
        )

    cmd = [
        ctx.command(STEPS, ENCODER) + " --out steps.h5",
        ctx.command(CHIRP, ENCODER) + " --out chirp.h5",
        "frictionlab identify steps.h5 chirp.h5 --out plant.yaml",
    ]
    return "\n\n".join(
        [
            "## Identification",
            "`frictionlab identify` (docs/friction.md) on its own simulated experiments with the "
            "1995 set: the Stribeck curve from the constant-velocity segments of "
            f"{code(ctx.shown(ctx.preset(STEPS)))} (13 speeds, 0.1 … 300 mm/s, at 1 kHz), σ0 and "
            f"σ1 by output error from {code(ctx.shown(ctx.preset(CHIRP)))} (a 1 N chirp, 1 → 100 "
            "Hz, at 10 kHz). Relative error of each parameter; with force noise, the mean ± std "
            f"over {n} seeds (noise on the recorded force of both records). A case recovers the "
            "set when every |error| is within its tolerance (over the seeds: the t interval of "
            "the mean |error| below it).",
            "<br>".join(code(c) for c in cmd),
            table(["case", *ORDER, "tolerance: verdict"], rows, "l" + "r" * len(ORDER) + "l"),
            f"![relative error of each identified parameter]({img})",
            "### How honest the uncertainty is",
            f"The spread of the errors over the {n} seeds against the std each method quotes for "
            f"seed 1: the Jacobian's (cov = s² (JᵀJ)⁻¹) and the refits' ({TRIALS} re-simulated "
            "presliding experiments, a residual bootstrap of the curve); in brackets the spread "
            f"over that std (honest within {HONEST:g}×: between {1 / HONEST:g} and {HONEST:g}).",
            table(
                ["case", "parameter", "spread over seeds", "Jacobian std", "refits' std"],
                honesty,
                "llrrr",
            ),
            "### What the presliding experiment needs",
            "σ0 and σ1 from the chirp at smaller amplitudes with the 1 µm encoder (the curve from "
            "the same velocity steps): the bristle must move by many encoder steps.",
            table(["chirp amplitude", "σ0 error", "σ1 error"], design, "lrr"),
            "### LuGre fitted to other plant models",
            "The same experiments on the elasto-plastic, GMS and Dahl plants (built from the 1995 "
            "set), fitted as LuGre: the curve's part is shared where the model has it, the "
            "presliding part is the LuGre that fits best (its residual beside it); the last but "
            "one column is the plant model's own LuGre equivalent σ0.",
            table(
                ["plant", *ORDER, "model's σ0", "residual rms"],
                others,
                "l" + "r" * (len(ORDER) + 2),
            ),
        ]
    )
