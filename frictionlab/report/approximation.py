"""The claim that the fuzzy basis approximation error is "bounded and sufficiently small" (Sec.
3): the best least-squares fit of α with the paper's sets over the velocities the reference
visits (and wider), the weights it needs and its conditioning, against what a run excites
(frictionlab.studies.basis)."""

from __future__ import annotations

import math

import numpy as np

from frictionlab.report.context import Context
from frictionlab.report.criteria import FOLLOWS, Claim, gains, judged
from frictionlab.report.markdown import code, num, pct, table
from frictionlab.report.paper import BASIS
from frictionlab.studies import basis

WIDER = (0.5, 1.0, 2.0)  # [m/s]: ranges the sets' centres (up to ±1 m/s) span
EXCITED = 1e-6  # a direction is excited when its Gram eigenvalue is ≥ this × the largest


def _speed(ctx: Context) -> float:
    ref = ctx.scenario("paper").reference
    return float(ref.amplitude) * 2 * math.pi * float(ref.frequency)  # type: ignore[attr-defined]


def claim(ctx: Context) -> Claim:
    sc = ctx.scenario("full-state")
    speed = _speed(ctx)
    fit = basis.best_fit(sc, speed)
    wider = [basis.best_fit(sc, v) for v in WIDER]
    run = ctx.run("paper", *ctx.good)
    mask, where = judged(run)
    gram = basis.excitation(run, mask)
    excited = int(np.sum(gram.eigenvalues >= EXCITED * gram.eigenvalues[0]))
    learned = run.signals["weights"][-1]
    v = np.array([-speed, 0.0, speed])
    alpha = basis.alpha(sc, v)
    alpha_hat = basis.zeta(sc, v) @ learned
    ok = fit.max_error <= FOLLOWS * fit.alpha_low
    measured = (
        f"best least-squares fit over |v| ≤ {num(speed)} m/s (the reference's speed): max error "
        f"{num(fit.max_error)} 1/m ({pct(fit.max_error / fit.alpha_low)} of min α = "
        f"{num(fit.alpha_low)}), rms {num(fit.rms_error)}, with weights "
        f"({', '.join(num(w, 4) for w in fit.weights)}) 1/m and condition number "
        f"{num(fit.condition)}; over |v| ≤ "
        + ", ".join(f"{v:g}" for v in WIDER)
        + " m/s: max error "
        + ", ".join(num(w.max_error) for w in wider)
        + f" 1/m. Along the run with {gains(ctx.good)} ({where}) the update law's regressor "
        f"ζ(v̂)|v̂|ẑ excites {excited} of {gram.eigenvalues.size} directions of k̂ (Gram "
        f"eigenvalues ≥ {EXCITED:g} × the largest; condition number {num(gram.condition)}); k̂ "
        f"ends at ({', '.join(num(w) for w in learned)}) 1/m: α̂ = "
        + ", ".join(num(a) for a in alpha_hat)
        + " against α = "
        + ", ".join(num(a) for a in alpha)
        + f" at v = −{num(speed)}, 0, {num(speed)} m/s"
    )
    verdict = (
        "**holds** as an approximation; but it needs weights of "
        f"{num(float(np.max(np.abs(fit.weights))), 2)} 1/m alternating in sign, which the run "
        f"cannot identify ({excited} of {gram.eigenvalues.size} directions excited)"
        if ok
        else "**fails**"
    )
    return Claim(
        BASIS.cell(),
        measured,
        [ctx.command("paper", *ctx.good)],
        f"sufficiently small: the best fit's max error over the velocities the reference visits ≤ "
        f"{pct(FOLLOWS)} of min α (bounded it is by construction: ζ and α are bounded)",
        verdict,
    )


def section(ctx: Context) -> str:
    """### The fuzzy basis: the fits and what a run excites."""
    sc = ctx.scenario("full-state")
    speed = _speed(ctx)
    fits = [basis.best_fit(sc, v) for v in (speed, *WIDER)]
    rows = [
        [
            f"{f.speed:.4g}",
            f"{f.alpha_low:.3g}–{f.alpha_high:.3g}",
            num(f.max_error),
            f"{f.at:+.3g}",
            num(f.rms_error),
            ", ".join(f"{w:.4g}" for w in f.weights),
            num(f.condition),
        ]
        for f in fits
    ]
    run = ctx.run("paper", *ctx.good)
    mask, where = judged(run)
    gram = basis.excitation(run, mask)
    centres = sc.controller.fuzzy.centers  # type: ignore[attr-defined]
    direction_rows = [
        [str(i + 1), f"{value:.3g}", ", ".join(f"{x:+.2f}" for x in gram.directions[:, i])]
        for i, value in enumerate(gram.eigenvalues)
    ]
    return "\n\n".join(
        [
            "### The fuzzy basis approximation",
            f"α(v) = σ0/g(v) against its least-squares fit kᵀζ(v) with the paper's five sets "
            f"(centres {', '.join(f'{c:g}' for c in centres)} m/s, width "
            f"{sc.controller.fuzzy.widths} m/s) at 4001 points of [−V, V]; the condition number "  # type: ignore[attr-defined]
            "is that of the 4001 × 5 regressor (frictionlab.studies.basis.best_fit).",
            table(
                [
                    "V [m/s]",
                    "α there [1/m]",
                    "max error [1/m]",
                    "at v [m/s]",
                    "rms error",
                    "weights k [1/m]",
                    "condition",
                ],
                rows,
                "rrrrrlr",
            ),
            f"The Gram matrix Σ φφᵀ Δt of the update law's regressor φ = ζ(v̂)|v̂|ẑ along "
            f"{code(ctx.command('paper', *ctx.good))} over {where}: its eigenvalues (how strongly "
            "the reference drives each direction of k̂) and eigenvectors (components on the sets "
            "in the order of their centres):",
            table(["#", "eigenvalue", "direction"], direction_rows, "rrl"),
        ]
    )
