"""The figures of the paper's example in the report: the published gains and the best gains
found, noise-free and noisy side by side.

A section is a function of the Context that returns its markdown (from "## title" on); the
findings beyond the paper are in frictionlab.report.findings and frictionlab.report.robust.
"""

from __future__ import annotations

from frictionlab.figures import run_figure
from frictionlab.report.context import Context
from frictionlab.report.criteria import gains, status
from frictionlab.report.markdown import code


def figures(ctx: Context) -> str:
    """The paper's figures for the published gains and for the best gains found, noise-free and
    noisy side by side."""
    pub = [ctx.run("paper"), ctx.run("paper-noisy")]
    good = [ctx.run("paper", *ctx.good), ctx.run("paper-noisy", *ctx.good)]
    pub_img = ctx.figure("published-gains", run_figure(pub, names=["paper", "paper-noisy"]))
    good_img = ctx.figure("best-gains", run_figure(good, names=["paper", "paper-noisy"]))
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
            f"### The best gains found ({label}): noise-free {status(good[0])}, "
            f"noisy {status(good[1])}",
            f"Chosen from the k × γ maps below (Beyond the paper): {ctx.good_reason}.",
            f"{code(ctx.command('paper', *ctx.good))} and "
            f"{code(ctx.command('paper-noisy', *ctx.good))}:",
            f"![The paper's example with {label}, noise-free and noisy]({good_img})",
        ]
    )
