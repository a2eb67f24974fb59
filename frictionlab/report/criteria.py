"""The criteria of the claim table (frictionlab.report.claims), and the helpers that apply them.

Every verdict is computed from the numbers against the criterion printed beside it; the criteria
are the constants below, the same for every run and every gain (none is set from a result). A
verdict over noise seeds is `holds`, `fails` or `undecided at n seeds` (frictionlab.studies.
statistics): the t interval of the mean (95 %) on one side of the criterion, on the other, or
across it; a divergence seen in any seed is a failure of "the loop tracks" (it is a fact, and its
rate is given with its Wilson interval).

- "tracks" / "follows": the run does not diverge, and rms(x̂ − x) ≤ FOLLOWS × rms(x) over the
  judged window (t ≥ metrics.steady_after, the paper's 100 s transient left out, when the horizon
  is longer; else the whole horizon), on the recorded samples;
- Lemma 1, e_T → 0: what the lemma says of a run — V1 non-increasing at every sample within the
  sampled identity's tolerance (frictionlab.studies.lyapunov), noise-free; no free threshold;
- Lemma 1, θ̂_T → θ_T once e_T → 0: over the samples where the filter slides, rms(θ̂_T − y') ≤
  FOLLOWS × rms(y');
- Lemma 1, bounded: ε̂_T ≤ ε_T0 + √(2 V1(0)), the lemma's own bound;
- fast time-varying signals: the highest test frequency at which the filter follows y' (FOLLOWS)
  is above its linear part's (the adaptive observer without the switching term);
- the approximation error "sufficiently small": the least-squares fit's largest error over the
  velocities the reference visits ≤ FOLLOWS × min α;
- compensation: rms_error_steady with the compensator below that of PD with the same estimator
  (over seeds: Welch's interval of the difference below 0);
- robust: the noisy rms_error_steady ≤ ROBUST × the noise-free one, and Fig. 4's control input
  no more chattering than CHATTER × the noise-free control variation. Both factors are this
  report's reading of words the paper leaves unquantified; each row prints the measured ratio with
  its interval, so that the reader can apply another;
- the closed loop bounded (the lab's addition): no divergence, and max|x| over the second half of
  the run ≤ GROWING × its max over the first half, for each of y, u, F̂, ẑ and k̂;
- [3]'s asymptotic stability, cited: rms(y_d − y) over the last tenth of the long horizon ≤
  DECAY × over [steady_after, 2 steady_after].

A claim that fails with the published gains is tried again with the report's good gains
(Context.good): "holds only with …" when it holds there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from frictionlab.loop.run import Run
from frictionlab.report import measures
from frictionlab.report.context import Context
from frictionlab.report.markdown import pct
from frictionlab.studies.statistics import Interval, judge, mean_interval, wilson

FOLLOWS = 0.10
ROBUST = 2.0  # noisy error ≤ this × the noise-free one: "robust" read as "comparable"
CHATTER = 10.0  # noisy control variation ≤ this × the noise-free one (Fig. 4)
DECAY = 0.10
GROWING = 1.5
BOUNDED = ("position", "control", "friction_estimate", "bristle_estimate", "weights")
LEMMA_SIGNAL = "sine"  # the open-loop record the filter's sliding is shown on (configs/signals/)
PAPER, CITED, LAB = "paper", "cited", "lab"  # whose claim a row tests


@dataclass
class Claim:
    claim: str  # the paper's words (or the lab's statement), and where
    measured: str  # our numbers
    commands: list[str]
    criterion: str
    verdict: str
    whose: str = PAPER
    fragile: list[str] = field(default_factory=list)  # what changed in the roundoff copies


def gains(overrides: tuple[str, ...]) -> str:
    """`k = 100, γ = 1000` of estimator overrides."""
    names = {"gamma": "γ"}
    parts = []
    for o in overrides:
        key, value = o.split("=", 1)
        key = key.removeprefix("estimator.")
        parts.append(f"{names.get(key, key)} = {value}")
    return ", ".join(parts)


def status(run: Run) -> str:
    return f"diverged at t = {run.diverged_at:.4g} s" if run.diverged else "ok"


def judged(run: Run) -> tuple[np.ndarray, str]:
    """The rows a claim is judged on and how the report says it."""
    start = run.scenario.metrics.steady_after
    mask, used = measures.window(run, start)
    if used > 0:
        return mask, f"t ≥ {used:g} s"
    return mask, f"the whole {run.scenario.simulation.duration:g} s"


def follows(
    run: Run, estimate: str, truth: str, of: str = "", symbol: str = ""
) -> tuple[bool, str]:
    """(holds, "rms(symbol) = r % of rms(of) over window") of the FOLLOWS criterion; a diverged
    run fails ("diverged at …")."""
    if run.diverged:
        return False, status(run)
    mask, where = judged(run)
    rel = measures.relative_error(run, estimate, truth, mask)
    head = f"rms({symbol}) = " if symbol else ""
    return bool(rel <= FOLLOWS), f"{head}{pct(rel)} of rms({of or truth}) over {where}"


def relative(run: Run, estimate: str, truth: str) -> float:
    """rms(estimate − truth)/rms(truth) over the judged window; NaN for a diverged run."""
    if run.diverged:
        return math.nan
    return measures.relative_error(run, estimate, truth, judged(run)[0])


@dataclass(frozen=True)
class OverSeeds:
    """A measure over n seeds: the values of the runs that did not diverge, their t interval,
    the diverged count with its Wilson interval, and the verdict against `criterion` (below)."""

    values: list[float]
    runs: int
    diverged: int
    interval: Interval
    rate: Interval
    verdict: str

    def text(self, unit: str = "", percent: bool = False) -> str:
        """`7.5 % [6.9, 8.1] (n = 20)` or with the divergences first."""
        parts = []
        if self.diverged:
            parts.append(
                f"{self.diverged} of {self.runs} seeds diverged (rate {_pct(self.rate.value)}, "
                f"Wilson 95 % [{_pct(self.rate.low)}, {_pct(self.rate.high)}])"
            )
        if self.interval.n:
            i = self.interval
            if percent:
                parts.append(
                    f"{_pct(i.value)} [{_pct(i.low)}, {_pct(i.high)}] (n = {i.n}, 95 %)"
                    if i.n > 1
                    else f"{_pct(i.value)} (n = 1)"
                )
            else:
                parts.append(i.text(".3g", unit))
        return "; ".join(parts)


def _pct(x: float) -> str:
    """A share to 3 significant digits (an interval's bounds must show where they differ)."""
    return f"{100 * x:.3g} %" if math.isfinite(x) else "—"


def over_seeds(
    values: list[float], diverged: int, criterion: float, below: bool = True
) -> OverSeeds:
    """The verdict of "the measure is below `criterion`" over seeds: a diverged seed fails it;
    otherwise the t interval judges (frictionlab.studies.statistics.judge)."""
    runs = len(values) + diverged
    interval = mean_interval(values)
    rate = wilson(diverged, runs)
    verdict = "fails" if diverged else str(judge(interval, criterion, below))
    return OverSeeds(values, runs, diverged, interval, rate, verdict)


def with_good(
    ctx: Context, preset: str, ok: bool, found: str, good_ok: bool, good_found: str
) -> str:
    if ok:
        return "**holds**"
    label = gains(ctx.good)
    if good_ok:
        return f"**fails** ({found}); holds only with the best gains found ({label}: {good_found})"
    return f"**fails** ({found}); fails also with {label} ({good_found})"


def bold(verdict: str) -> str:
    """A statistics verdict as the table writes it: **holds**, **fails**, **undecided at n seeds**."""
    return f"**{verdict}**"
