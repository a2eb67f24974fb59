"""Bounded nonlinear least squares with the uncertainty of its estimates (docs/friction.md).

`fit` minimises ½ Σ r(θ)² with scipy.optimize.least_squares (trust-region reflective, bounds) and
gives each parameter's Jacobian standard deviation, from cov = s² (JᵀJ)⁻¹ with s² = Σ r²/(m − n)
(m residuals, n parameters), mapped through the parametrisation (a parameter fitted as log10 x has
std ln(10) x std(log10 x), the delta method). That std is honest when the residuals are
independent and the model is right; a fit whose residuals are correlated (an output-error fit of
a dynamic model driven by a noisy input) understates it, and `Fit.spread` — the std of refits on
resampled or re-simulated data (frictionlab.studies.identify.curve, .presliding) — is the one to
quote.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from frictionlab.studies.statistics import LEVEL


@dataclass(frozen=True)
class Parameter:
    """A fitted parameter: its name, unit, bounds, and whether it is fitted as log10 (a scale
    parameter: positive, over decades)."""

    name: str
    unit: str
    low: float
    high: float
    log: bool = False

    def to_fit(self, x: float) -> float:
        return math.log10(x) if self.log else x

    def from_fit(self, u: float) -> float:
        return 10.0**u if self.log else u


@dataclass
class Fit:
    """Fitted values, their Jacobian std, and (once refitted on resampled data) the spread of
    the refits: std and the central LEVEL interval, per parameter."""

    parameters: tuple[Parameter, ...]
    values: dict[str, float]
    jacobian_std: dict[str, float]
    residual_rms: float
    points: int
    spread: dict[str, float] = field(default_factory=dict)
    interval: dict[str, tuple[float, float]] = field(default_factory=dict)
    refits: int = 0
    method: str = ""  # how the spread was made

    def add_spread(self, samples: Sequence[dict[str, float]], method: str) -> None:
        """The std and the central LEVEL percentile interval of each parameter over `samples`."""
        self.refits, self.method = len(samples), method
        tail = 100 * (1 - LEVEL) / 2
        for p in self.parameters:
            values = np.array([s[p.name] for s in samples if math.isfinite(s[p.name])])
            if values.size < 2:
                continue
            self.spread[p.name] = float(np.std(values, ddof=1))
            self.interval[p.name] = (
                float(np.percentile(values, tail)),
                float(np.percentile(values, 100 - tail)),
            )


def fit(
    residuals: Callable[[dict[str, float]], np.ndarray],
    parameters: Sequence[Parameter],
    start: dict[str, float],
    *,
    scale: float = 1.0,
) -> Fit:
    """The least-squares fit of `residuals(values)` over `parameters` from `start` (clipped into
    the bounds); `scale` the typical size of a residual (the Jacobian's finite steps are relative
    to the parameters, this only sets the tolerances)."""
    from scipy.optimize import least_squares  # deferred: scipy.optimize takes ~0.5 s to import

    parameters = tuple(parameters)
    low = np.array([p.to_fit(p.low) if not (p.log and p.low <= 0) else -np.inf for p in parameters])
    high = np.array([p.to_fit(p.high) for p in parameters])
    u0 = np.array([p.to_fit(start[p.name]) for p in parameters])
    u0 = np.clip(u0, low + 1e-9 * (high - low), high - 1e-9 * (high - low))

    def named(u: np.ndarray) -> dict[str, float]:
        return {p.name: p.from_fit(x) for p, x in zip(parameters, u, strict=True)}

    result = least_squares(
        lambda u: residuals(named(u)) / scale,
        u0,
        bounds=(low, high),
        x_scale="jac",
        ftol=1e-15,
        xtol=1e-15,
        gtol=1e-15,
        max_nfev=200 * len(parameters),
    )
    r = result.fun * scale
    m, n = r.size, len(parameters)
    values = named(result.x)
    s2 = float(r @ r) / max(1, m - n)
    jac = result.jac * scale
    try:
        cov = s2 * np.linalg.inv(jac.T @ jac)
        std_u = np.sqrt(np.clip(np.diag(cov), 0, None))
    except np.linalg.LinAlgError:
        std_u = np.full(n, np.inf)
    std = {
        p.name: float(std_u[i] * (math.log(10) * values[p.name] if p.log else 1.0))
        for i, p in enumerate(parameters)
    }
    return Fit(parameters, values, std, float(np.sqrt(np.mean(r * r))), m)
