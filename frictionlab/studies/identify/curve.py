"""The Stribeck curve fitted to constant-velocity segments (docs/friction.md):

    F_ss(v) = sgn(v) (fc + (fs − fc) exp(−(v/vs)²)) + σ2 v

over (v_j, F_j) of every segment (frictionlab.studies.identify.segments), by bounded least
squares (fc, fs, σ2 ≥ 0, vs fitted as log10 over [1e-7, 10] m/s). The segments' errors are
independent of one another (each is a mean over its own samples), so the Jacobian std is about
right; `resample` refits on the residuals resampled with replacement (Efron's residual bootstrap)
for an interval that does not lean on the linearisation.
"""

from __future__ import annotations

import math

import numpy as np

from frictionlab.studies.identify.fits import Fit, Parameter, fit
from frictionlab.studies.identify.segments import Segment

PARAMETERS = (
    Parameter("fc", "N", 0.0, 1e6),
    Parameter("fs", "N", 0.0, 1e6),
    Parameter("vs", "m/s", 1e-7, 10.0, log=True),
    Parameter("sigma2", "N s/m", 0.0, 1e9),
)


def steady_force(values: dict[str, float], v: np.ndarray) -> np.ndarray:
    g = values["fc"] + (values["fs"] - values["fc"]) * np.exp(-((v / values["vs"]) ** 2))
    return np.sign(v) * g + values["sigma2"] * v


def start(v: np.ndarray, f: np.ndarray) -> dict[str, float]:
    """A first guess: σ2 and fc from a line through |F| over the faster half of the speeds, fs
    the force at the slowest, vs where the excess over that line falls to 1/e of fs − fc."""
    speed, force = np.abs(v), np.abs(f)
    order = np.argsort(speed)
    fast = order[len(order) // 2 :]
    sigma2, fc = np.polyfit(speed[fast], force[fast], 1) if fast.size > 1 else (0.0, force.mean())
    sigma2, fc = max(float(sigma2), 0.0), max(float(fc), 1e-9)
    fs = max(float(force[order[0]]), fc)
    excess = force - fc - sigma2 * speed
    low = np.flatnonzero(excess[order] < (fs - fc) / math.e)
    vs = float(speed[order][low[0]]) if low.size else float(np.median(speed))
    return {"fc": fc, "fs": fs, "vs": max(vs, 1e-6), "sigma2": sigma2}


def fit_curve(found: list[Segment]) -> Fit:
    v = np.array([s.velocity for s in found])
    f = np.array([s.force for s in found])
    if v.size < len(PARAMETERS) + 1:
        raise ValueError(f"{v.size} constant-velocity segment(s); the curve needs at least 5")
    return fit(
        lambda p: steady_force(p, v) - f,
        PARAMETERS,
        start(v, f),
        scale=max(1e-12, float(np.std(f))),
    )


def resample(found: list[Segment], result: Fit, count: int, seed: int) -> Fit:
    """Add the residual bootstrap's spread to `result` (`count` refits, numpy PCG64(seed))."""
    v = np.array([s.velocity for s in found])
    fitted = steady_force(result.values, v)
    residual = np.array([s.force for s in found]) - fitted
    rng = np.random.Generator(np.random.PCG64(seed))
    samples = []
    for _ in range(count):
        forces = fitted + rng.choice(residual, residual.size, replace=True)

        def misfit(p: dict[str, float], forces: np.ndarray = forces) -> np.ndarray:
            return steady_force(p, v) - forces

        samples.append(fit(misfit, PARAMETERS, result.values).values)
    result.add_spread(samples, f"residual bootstrap over the segments, {count} refits")
    return result
