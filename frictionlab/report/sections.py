"""The report's sections beside the claims: the figures, and what the lab finds beyond the paper.

A section is a function of the Context that returns its markdown (from "## title" on). Part B of
the report (the k × γ maps, 300 s against 3000 s, leakage and dead zone) adds functions here and
to frictionlab.report.SECTIONS.
"""

from __future__ import annotations

from frictionlab.figures import run_figure
from frictionlab.metrics import UNITS
from frictionlab.report.claims import gains, status
from frictionlab.report.context import Context
from frictionlab.report.markdown import code, num, table

# filter gains tried (README, "What the paper's example shows"), noise-free and noisy
GAINS = ((1, 1000), (10, 1000), (100, 1000), (100, 10000), (1, 10000))
GAIN_COLUMNS = ("rms_error", "rms_error_steady", "rms_velocity_error", "control_variation")


def figures(ctx: Context) -> str:
    """The paper's figures for the published gains and for the good gains, noise-free and noisy
    side by side."""
    pub = [ctx.run("paper"), ctx.run("paper-noisy")]
    good = [ctx.run("paper", *ctx.good), ctx.run("paper-noisy", *ctx.good)]
    pub_img = ctx.figure("published-gains", run_figure(pub, names=["paper", "paper-noisy"]))
    good_img = ctx.figure("good-gains", run_figure(good, names=["paper", "paper-noisy"]))
    label = gains(ctx.good)
    return "\n\n".join(
        [
            "## Figures of the paper's example",
            "The paper's figures (output and reference, velocity and its estimate, control, "
            "friction and its estimate, with the adaptive weights and the filter's internals), "
            "noise-free on the left, noisy on the right.",
            f"### Published filter gains: noise-free {status(pub[0])}, noisy {status(pub[1])}",
            f"{code(ctx.command('paper'))} and {code(ctx.command('paper-noisy'))}, then "
            f"{code('frictionlab plot RUN.h5 RUN.h5')}:",
            f"![The paper's example with the published gains, noise-free and noisy]({pub_img})",
            f"### The report's other filter gains ({label}): noise-free {status(good[0])}, "
            f"noisy {status(good[1])}",
            f"{code(ctx.command('paper', *ctx.good))} and "
            f"{code(ctx.command('paper-noisy', *ctx.good))}:",
            f"![The paper's example with {label}, noise-free and noisy]({good_img})",
        ]
    )


def filter_gains(ctx: Context) -> str:
    """A table of filter gains, noise-free and noisy (part B replaces it by the k × γ maps)."""
    rows = []
    for preset in ("paper", "paper-noisy"):
        for k, gamma in GAINS:
            run = ctx.run(preset, f"estimator.k={k}", f"estimator.gamma={gamma}")
            cells = [num(run.metrics[c]) if not run.diverged else "—" for c in GAIN_COLUMNS]
            rows.append(
                [k, gamma, f"{run.scenario.noise.std:g}", status(run), *cells],
            )
    head = ["k [1/s]", "γ [1/s²]", "noise std [m]", "status"] + [
        f"{c} [{UNITS[c]}]" for c in GAIN_COLUMNS
    ]
    example = ctx.command("paper-noisy", "estimator.k=K", "estimator.gamma=G")
    return "\n\n".join(
        [
            "## Beyond the paper",
            "### Filter gains",
            "The paper's example with other filter gains, noise-free and noisy (metrics over every "
            "sample; a diverged run's are left out). Each row is "
            f"{code(example)} (or `paper.yaml` noise-free).",
            table(head, rows, "rrrl" + "r" * len(GAIN_COLUMNS)),
        ]
    )
