"""Each estimator at its best: every estimator's own parameters tuned (frictionlab.studies.tune)
on the same objective and budget, on each preset of TUNED_PRESETS that the configs hold, and
compared at its confirmed value: the best trial re-run at fresh noise seeds (with an interval)
and at its parameters × (1 ± 1e-12).

A comparison of estimators, not of settings: the closed-loop table above compares each at
hand-picked settings. Estimators without parameters (`true`, `finite-difference`) run the
confirmation alone, at the same fresh seeds.
"""

from __future__ import annotations

import math
import shlex
import time

from frictionlab.report.context import Context
from frictionlab.report.markdown import code, num, table
from frictionlab.scenario.model import Scenario
from frictionlab.store.provenance import cpu_model
from frictionlab.studies.tune import tune
from frictionlab.studies.tune.confirm import Confirmation
from frictionlab.studies.tune.objective import describe_value
from frictionlab.studies.tune.run import untuned

# the presets of the comparison, where the configs have them (encoder.yaml: a quantised encoder)
TUNED_PRESETS = ("paper-noisy", "encoder")
TRIALS = 30  # the budget of every estimator: optuna's TPE, trials of --seeds runs each
# the noise seeds of each trial's objective (the search); the verdict is the best trials' mean
# over the report's --seeds fresh seeds, with its interval. A noise-free preset has one run.
TRIAL_SEEDS = 5
QUICK_TRIALS = 5  # the budget of a quick report (--duration): it checks the section, not the gains
METRIC = "rms_error_steady"
# each estimator's own parameters and their ranges (what `tune --param` takes, under estimator.)
SPACES: dict[str, tuple[str, ...]] = {
    "true": (),
    "finite-difference": (),
    "adaptive": ("k=1:1000:log", "gamma=10:1e5:log", "leakage=0:10"),
    "dirty-derivative": ("tau=1e-4:1:log",),
    "high-gain": ("epsilon=1e-4:1:log",),
    "kalman": ("process_noise=1e-6:1e4:log",),
    "kalman-ca": ("process_noise=1e-4:1e8:log",),
    "kalman-cj": ("process_noise=1e-2:1e12:log",),
    "levant": ("lipschitz=1e-3:1e3:log",),
    "levant:order=2": ("lipschitz=1e-3:1e3:log",),
}


def _kind(variant: str) -> tuple[str, ...]:
    """The overrides that set the estimator: `estimator=KIND` and its fixed fields."""
    kind, _, rest = variant.partition(":")
    fixed = [f"estimator.{item}" for item in rest.split(",") if item]
    return (f"estimator={kind}", *fixed)


def _window(ctx: Context, name: str) -> tuple[str, ...]:
    """The whole run as the steady window when the report's horizon ends before the preset's."""
    after = ctx.scenario(name).metrics.steady_after
    return () if after < ctx.horizon else ("metrics.steady_after=0",)


def budget(ctx: Context) -> int:
    return TRIALS if ctx.duration is None else QUICK_TRIALS


def _row(ctx: Context, name: str, variant: str) -> tuple[list[object], Confirmation, float]:
    extra = (*_kind(variant), *_window(ctx, name))
    sc = ctx.scenario(name, *extra)
    params = [f"estimator.{p}" for p in SPACES[variant]]
    trial_seeds, fresh = seed_counts(ctx, sc)
    started = time.perf_counter()
    if params:
        ctx.say(f"  tune {variant} on {name} ({budget(ctx)} trials of {trial_seeds} seeds)")
        slug = variant.replace(":", "-").replace("=", "")
        # named by its seeds and budget too: a kept folder (--keep) of another report's tuning
        # holds studies of other identities, which a study refuses to resume
        study = ctx.scratch / "tune" / f"{name}-{slug}-s{trial_seeds}x{fresh}-t{budget(ctx)}.db"
        result = tune(
            sc,
            params,
            seeds=trial_seeds,
            trials=budget(ctx),
            study=study,
            workers=ctx.workers,
            confirm_seeds=fresh,
        )
        best, shown = result.best, " ".join(result.overrides())
        tuned = describe_value(best.tuned, result.trials[0].runs)
    else:
        ctx.say(f"  confirm {variant} on {name} ({fresh} seeds)")
        best = untuned(sc, seeds=trial_seeds, confirm_seeds=fresh, workers=ctx.workers)
        shown, tuned = "(no parameters)", "—"
    seconds = time.perf_counter() - started
    if best.diverged:
        confirmed = f"{best.diverged}/{best.runs} diverged"
    else:
        iv = best.interval
        confirmed = f"{num(iv.value, 4)} [{num(iv.low, 3)}, {num(iv.high, 3)}]"
    spread = "—" if not params else ("fragile" if best.fragile else f"{best.spread:.1g}")
    cells: list[object] = [
        code(variant),
        code(shown) if params else shown,
        tuned,
        confirmed,
        spread,
        f"{seconds:.0f}",
    ]
    return cells, best, seconds


def _order(best: Confirmation) -> tuple:
    return (best.diverged > 0, best.value if not math.isnan(best.value) else math.inf)


def seed_counts(ctx: Context, sc: Scenario) -> tuple[int, int]:
    """(seeds of each trial, fresh seeds of the confirmation): at most TRIAL_SEEDS and the
    report's seeds for a noisy preset, one each for a noise-free one (its runs are the same at
    every seed)."""
    if not sc.noise.active:
        return 1, 1
    return min(TRIAL_SEEDS, ctx.seeds), ctx.seeds


def section(ctx: Context) -> str:
    presets = [p for p in TUNED_PRESETS if (ctx.configs / f"{p}.yaml").is_file()]
    missing = [p for p in TUNED_PRESETS if p not in presets]
    parts = [
        "### Each estimator at its best",
        f"Every estimator's own parameters tuned by {code('frictionlab tune')} on the same "
        f"objective ({code(METRIC)}, the mean over {min(TRIAL_SEEDS, ctx.seeds)} noise seeds of "
        f"each trial; one run on a noise-free preset) and the same budget ({budget(ctx)} trials, "
        f"optuna's TPE, sampler seed 0), then its best trials confirmed at {ctx.seeds} fresh "
        f"seeds (the tuning's seeds + {ctx.seeds} …; one run when noise-free) and "
        "at their parameters × (1 ± 1e-12); the confirmed value is the mean over the fresh "
        "seeds with its 95 % t interval. Rows in the order of the confirmed value; roundoff "
        "spread: the largest relative change of a run's value at × (1 ± 1e-12) (fragile "
        "above 1e-3, or when one of them diverges). Times on "
        f"{cpu_model()} (a shared machine, under load).",
    ]
    for name in presets:
        sc = ctx.scenario(name)
        rows = []
        for variant in SPACES:
            cells, best, _ = _row(ctx, name, variant)
            rows.append((_order(best), cells))
        rows.sort(key=lambda r: r[0])
        trial_seeds, fresh = seed_counts(ctx, sc)
        command = shlex.join(
            [
                "frictionlab",
                "tune",
                ctx.shown(ctx.preset(name)),
                "estimator=kalman",
                *ctx.overrides(_window(ctx, name)),
                "-p",
                "estimator.process_noise=1e-6:1e4:log",
                "--seeds",
                str(trial_seeds),
                "--trials",
                str(budget(ctx)),
                "--confirm-seeds",
                str(fresh),
            ]
        )
        parts += [
            f"#### {code(ctx.shown(ctx.preset(name)))}: {sc.simulation.duration:g} s, noise "
            f"std {sc.noise.std:g} m",
            f"Each row is, for its estimator and ranges, e.g. {code(command)}.",
            table(
                [
                    "estimator",
                    "tuned parameters",
                    f"best trial: {METRIC} [m]",
                    f"confirmed: {METRIC} [m] (95 %)",
                    "roundoff spread",
                    "time [s]",
                ],
                [cells for _, cells in rows],
                "llrrrr",
            ),
        ]
    if missing:
        parts.append(
            "Not in this configs folder, so not tabulated: "
            + ", ".join(code(f"{p}.yaml") for p in missing)
            + "."
        )
    return "\n\n".join(parts)
