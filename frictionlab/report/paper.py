"""The paper's words that the claim table tests, quoted with where they stand.

Quotes are from the paper's text as published (IJCCC III(1), 2008, pp. 80–89), symbols written as
the report writes them; [sic: …] marks the paper's own slips, read as docs/model.md reads them.
Each claim is the paper's own (`PAPER`), the paper's account of its reference [3] (`CITED`), or,
in the claim table's second part, the lab's addition (not quoted: the paper does not say it).
"""

from __future__ import annotations

from dataclasses import dataclass

from frictionlab.report.criteria import CITED, PAPER


@dataclass(frozen=True)
class Quote:
    words: str
    where: str
    whose: str = PAPER
    note: str = ""  # how the paper's words become a test (when it is not plain)

    def cell(self) -> str:
        head = f"“{self.words}” ({self.where})"
        return f"{head}<br>{self.note}" if self.note else head


LEMMA = Quote(
    "Lemma 1. Consider the error system (6). The parameter update laws guarantee the stability of "
    "the origin of the error system as follows: e_T(t) → 0 (t → ∞).",
    "Sec. 2, Lemma 1, proved by V1 = ½(e_T² + θ̃_T²/γ + ε̃_T²) with V1' ≤ −k e_T² ≤ 0",
)
LEMMA_PART_2 = Quote(
    "Moreover, if lim_{t→∞} ė_T(t) = 0, then lim_{t→∞} θ̃_Tε(t) = 0, where θ̃_Tε(t) = "
    "θ̂_T(t) − θ_T(t).",
    "Sec. 2, Lemma 1",
    note="θ_T = y' for f(y) = y (eqs. 9–11): once e_T stops moving, v̂ = θ̂_T is y'",
)
LEMMA_BOUNDED = Quote(
    "Hence, we have e_T ∈ L2 ∩ L∞, θ̃_T ∈ L∞, ε̃_T ∈ L∞.",
    "Sec. 2, proof of Lemma 1",
    note="bounded, with the bound the proof gives: ε̂_T ≤ ε_T0 + √(2 V1(0)) (not: settled)",
)
FAST = Quote(
    "Their estimator causes the estimation error in the case of fast time-varying signals. In "
    "this paper, we present another adaptive differential filter applicable to fast time-varying "
    "signals.",
    "Sec. 2, of Park et al. [11] and of the paper's filter",
    note="[11]'s equations could not be found; the comparison is with the filter's own linear "
    "part, the adaptive observer without the switching term",
)
BASIS = Quote(
    "The approximation error is assumed to be bounded and sufficiently small.",
    "Sec. 3, after eqs. 13–15",
)
COMPENSATES = Quote(
    "Secondly, the dynamic friction force is compensated by a fuzzy adaptive controller with "
    "position measurements.",
    "Abstract; Sec. 4.2",
    note="compensated: better than the same loop without compensation (PD, the same estimator)",
)
OUTPUT = Quote(
    "Figure 1 shows the outputs y(solid line) and its desired references y_d(dotted line) in the "
    "time range [0, 300] in both cases.",
    "Sec. 4.3, Figs. 1–2",
    note="offered as the demonstration of the abstract's “a simulation result … is demonstrated”: "
    "read as y tracks y_d",
)
VELOCITY = Quote(
    "Figure 3 shows the velocities ẏ(solid line) and its estimates ŷ [sic: v̂] by the adaptive "
    "differential filter (dotted line) in both cases.",
    "Sec. 4.3, Fig. 3",
    note="read as v̂ follows v",
)
INPUT = Quote(
    "Figure 4 shows the inputs u in both cases.",
    "Sec. 4.3, Fig. 4",
    note="part of “from these figures … robust”: the noisy u comparable to the noise-free one",
)
FRICTION = Quote(
    "Figure 5 shows the friction force(solid line) and its estimate(dotted line).",
    "Sec. 4.3, Fig. 5",
    note="read as F̂ follows F",
)
ROBUST = Quote(
    "From these figures, the proposed friction compensator is robust against the additive noise.",
    "Sec. 4.3; again in Sec. 1 and Sec. 5",
)
NOISE = Quote(
    "The simulation is carried out in the noise free case and in the case where the output y_d "
    "with the additive noise N(0, 10^{-4}).",
    "Sec. 4.3",
)
CITED_3 = Quote(
    "Canudas de Wit et al.[3] designed an observer-based adaptive friction compensation scheme "
    "for systems with generalized position/velocity static characteristics based on full stats "
    "[sic: states] measurement. The proposed controller guarantees the global asymptotic "
    "stability of the tracking error while preserving boundedness of all the internal signals.",
    "Sec. 1, of [3]: C. Canudas de Wit and S. S. Ge, CDC 1997; reviewed in Sec. 4.1",
    whose=CITED,
    note="the full-state law of Sec. 4.1 (the true velocity)",
)
