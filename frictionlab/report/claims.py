"""The claim table: each claim of the paper in its own words, where it stands, our numbers, the
commands, the criterion and a computed verdict; the paper's account of its reference [3]; and,
counted apart, the lab's additions — tests of what the paper does not claim.

The rows are in frictionlab.report.lemma (Lemma 1), fast (fast time-varying signals),
approximation (the fuzzy basis), tracking (the closed loop, the figures, robustness, [3], the
loop's boundedness) and lyapunov (the compensator's V2); the criteria in
frictionlab.report.criteria, the quotes in frictionlab.report.paper.
"""

from __future__ import annotations

from frictionlab.report import approximation, fast, lemma, lyapunov, tracking
from frictionlab.report.context import Context
from frictionlab.report.criteria import CITED, LAB, PAPER, Claim, gains
from frictionlab.report.markdown import code, table

FRAGILE = "†"


def claims(ctx: Context) -> list[Claim]:
    """Every row, in the paper's order, then [3]'s, then the lab's additions."""
    return [
        lemma.decrease(ctx),
        lemma.sliding(ctx),
        lemma.bounded(ctx),
        fast.claim(ctx),
        approximation.claim(ctx),
        tracking.compensates(ctx),
        tracking.output(ctx, noisy=False),
        tracking.output(ctx, noisy=True),
        tracking.velocity(ctx),
        tracking.control(ctx),
        tracking.friction(ctx),
        tracking.robust(ctx),
        tracking.cited(ctx),
        tracking.bounded_loop(ctx),
        lemma.noisy(ctx),
        lyapunov.claim(ctx),
    ]


def _row(i: int, c: Claim) -> list[object]:
    verdict = c.verdict
    if c.fragile:
        verdict += f" {FRAGILE} fragile: " + "; ".join(c.fragile)
    return [
        i,
        c.claim,
        c.measured,
        "<br>".join(code(x) for x in c.commands),
        c.criterion,
        verdict,
    ]


def _count(rows: list[Claim]) -> tuple[int, int, int, int]:
    held = sum(c.verdict.startswith("**holds**") for c in rows)
    only = sum(c.verdict.startswith("**fails**") and "holds only" in c.verdict for c in rows)
    undecided = sum(c.verdict.startswith("**undecided") for c in rows)
    fragile = sum(any(f.startswith("the verdict") for f in c.fragile) for c in rows)
    return held, only, undecided, fragile


def section(ctx: Context) -> str:
    """## The paper's claims: its own, [3]'s as it reports it, then the lab's additions."""
    rows = claims(ctx)
    own = [c for c in rows if c.whose in (PAPER, CITED)]
    lab = [c for c in rows if c.whose == LAB]
    head = ["#", "the paper's words (where)", "measured", "commands", "criterion", "verdict"]
    held, only, undecided, fragile = _count([c for c in own if c.whose == PAPER])
    values = sum(bool(c.fragile) for c in rows) - fragile
    papers = sum(c.whose == PAPER for c in own)
    lab_held, lab_only, _, _ = _count(lab)
    numbered = list(enumerate(rows, 1))
    return "\n\n".join(
        [
            "## The paper's claims",
            f"{held} of the paper's {papers} claims hold as the paper states them; {only} more "
            f"hold only with other filter gains or without noise; {undecided} are undecided at "
            f"{ctx.seeds} seeds. {FRAGILE} marks a row whose verdict ({fragile} rows) or printed "
            f"value ({values} more) changes when the gains are multiplied by 1 ± 1e-12, with the "
            "plant step halved, or with the sample time halved at that plant step; the mark says "
            "what changed. Row "
            f"{len(own)} is the paper's account of its reference [3]. Each row quotes the paper; "
            "its numbers come from the runs of its commands (on the results file's samples, "
            f"every {ctx.run('paper').scenario.output.every}th, unless a command says "
            "`output.every=1`); the verdict is computed from them against the criterion beside "
            "it, one constant of the report's code for every run (frictionlab/report/"
            "criteria.py). A noisy verdict is over the noise seeds 1…"
            f"{ctx.seeds}: `holds` or `fails` when the 95 % t interval of the mean lies on one "
            "side of the criterion, `undecided at n seeds` when it straddles it; a divergence "
            "seen in any seed is a failure, with its rate's Wilson interval. A claim that fails "
            f"with the published gains is tried with {gains(ctx.good)} ({ctx.good_reason}).",
            table(head, [_row(i, c) for i, c in numbered if c.whose != LAB], "rlllll"),
            "### The lab's additions",
            f"Tests of what the paper does not claim, counted apart: {lab_held} of {len(lab)} "
            f"hold, {lab_only} more only with other gains.",
            table(
                ["#", "the lab's statement", "measured", "commands", "criterion", "verdict"],
                [_row(i, c) for i, c in numbered if c.whose == LAB],
                "rlllll",
            ),
        ]
    )
