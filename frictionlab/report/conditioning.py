"""Whether a claim's noise-free verdict is a property of its setting: the run again with its gains
× (1 ± PERTURB_REL) (the filter's k and γ; the plant's mass for a run without a filter), with the
plant step halved, and with the sample time halved at that plant step. A verdict or printed value
that changes in any of them is *fragile*; the claim table marks the row and says what changed.
(The k × γ maps do the same per cell, frictionlab.report.maps.)
"""

from __future__ import annotations

from collections.abc import Callable

from frictionlab.loop.run import Run
from frictionlab.report.context import Context
from frictionlab.report.maps import PERTURB_REL

Measure = Callable[[Run], str]  # what a row prints of a run, its verdict included


def copies(ctx: Context, name: str, extra: tuple[str, ...]) -> dict[str, tuple[str, ...]]:
    """The overrides of each copy of the run (preset `name` with `extra`), by what it changes."""
    sc = ctx.scenario(name, *extra)
    est = sc.estimator
    if hasattr(est, "k") and hasattr(est, "gamma"):
        values = {"estimator.k": float(est.k), "estimator.gamma": float(est.gamma)}
        label = "k, γ"
    else:
        values = {"plant.mass": sc.plant.mass}
        label = "M"
    out = {}
    for sign, text in ((1.0, "+"), (-1.0, "−")):
        out[f"{label} × (1 {text} {PERTURB_REL:g})"] = (
            *extra,
            *(f"{k}={v * (1.0 + sign * PERTURB_REL)!r}" for k, v in values.items()),
        )
    sim, every = sc.simulation, sc.output.every
    ts = sim.sample_time
    h = ts / sim.steps_per_sample / 2  # the plant step halved, then held at Ts/2
    out[f"plant step {h * 1e3:g} ms"] = (*extra, f"simulation.plant_step={h!r}")
    out[f"Ts/2 (plant step held at {h * 1e3:g} ms)"] = (
        *extra,
        f"simulation.sample_time={ts / 2!r}",
        f"simulation.plant_step={h!r}",
        f"output.every={2 * every}",
    )
    return out


def fragile(ctx: Context, name: str, extra: tuple[str, ...], measure: Measure) -> list[str]:
    """What changes of `measure` ("verdict: printed value") in the copies of the run (empty: not
    fragile): "the verdict …" when the word before the colon changes, "the value …" when only
    the printed value does."""
    base = measure(ctx.run(name, *extra))
    changed = []
    step_label = next(k for k in copies(ctx, name, extra) if k.startswith("plant step"))
    step = None
    for label, overrides in copies(ctx, name, extra).items():
        text = measure(ctx.run(name, *overrides))
        if label == step_label:
            step = text
        reference = step if label.startswith("Ts/2") and step is not None else base
        if text != reference:
            what = "verdict" if text.split(":")[0] != reference.split(":")[0] else "value"
            changed.append(f"the {what} with {label}: {text} (was {reference})")
    return changed
