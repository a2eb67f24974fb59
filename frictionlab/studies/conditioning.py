"""Conditioning: which results of a sweep are properties of its points, and which are chance.

A sweep run with `--perturb REL` (frictionlab.studies.sweep.grid.perturbation) holds each point
three times: as it is (perturb = 0) and as two copies with its real-valued grid values multiplied
by 1 + REL and 1 − REL. At REL = 1e-12 the copies are the point to within the rounding of its own
parameters, so a result that differs between them is not a property of the point: the loop there
amplifies roundoff (it is chaotic, or it sits on a threshold such as a divergence limit), and the
value printed of it is one draw among others.

A point is *fragile* when what is printed of it changes between the point and its copies: its
status, or its value as printed (`printed`, three significant digits by default). Its *spread* is
the largest relative difference between the copies' values (the metric, or the divergence time of
a point that diverged), so that a reader sees how much the printed digits are worth.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from frictionlab.studies.sweep.grid import PERTURB
from frictionlab.studies.sweep.load import Sweep


def printed_value(row: Any, metric: str) -> str:
    """What a table prints of a point's aggregate `row`: `k/n diverged at 2.37 s` with its mean
    divergence time to 3 digits, or the metric's mean to 3 significant digits (and the count of
    diverged seeds when some did)."""
    runs, diverged = int(row["runs"]), int(row["diverged"])
    if runs and diverged == runs:
        return f"{diverged}/{runs} diverged at {row['diverged_at.mean']:.3g} s"
    text = f"{row[f'{metric}.mean']:.3g}"
    return f"{text} ({diverged}/{runs} diverged)" if diverged else text


@dataclass(frozen=True)
class Conditioning:
    """One point and its copies: the point's grid values, what is printed of the point and of
    each copy, and the spread of the underlying numbers (NaN when there is nothing to compare)."""

    values: dict[str, Any]
    printed: str
    copies: tuple[str, ...]
    spread: float

    @property
    def fragile(self) -> bool:
        return any(c != self.printed for c in self.copies)


def relative_spread(values: Sequence[float]) -> float:
    """(max − min) / |the first value| of the finite values (the first is the point's)."""
    finite = [v for v in values if math.isfinite(v)]
    if len(finite) < 2 or not math.isfinite(values[0]) or values[0] == 0:
        return math.nan
    return (max(finite) - min(finite)) / abs(values[0])


def conditioning(
    sweep: Sweep,
    metric: str,
    printed: Callable[[Any, str], str] = printed_value,
) -> list[Conditioning]:
    """Per point of a sweep run with --perturb: the point against its copies (see the module).
    A sweep without the perturb axis is a ValueError."""
    if not any(a.path == PERTURB for a in sweep.axes):
        raise ValueError(f"{sweep.path}: not a sweep with --perturb")
    agg = sweep.aggregates
    others = [a.path for a in sweep.axes if a.path != PERTURB]
    out = []
    for key, group in agg.groupby(others, sort=False) if others else [((), agg)]:
        key = key if isinstance(key, tuple) else (key,)
        base = group[group[PERTURB] == 0.0]
        if base.empty:
            continue
        point = base.iloc[0]
        copies = [row for _, row in group.iterrows() if row[PERTURB] != 0.0]
        everyone = [point, *copies]
        all_diverged = all(int(r["runs"]) and r["diverged"] == r["runs"] for r in everyone)
        column = "diverged_at.mean" if all_diverged else f"{metric}.mean"
        out.append(
            Conditioning(
                dict(zip(others, key)),
                printed(point, metric),
                tuple(printed(r, metric) for r in copies),
                relative_spread([float(r[column]) for r in everyone]),
            )
        )
    return out
