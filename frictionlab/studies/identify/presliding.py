"""σ0 and σ1 from a force-driven presliding record, by output error (docs/friction.md).

The LuGre plant of mass M with the curve's fc, fs, vs, σ2 (fitted before, held) is driven by the
recorded force — replayed as a force drive, each sample held over its sample time as a digital
drive applies it — from rest at the record's first position, and (σ0, σ1), fitted as log10,
minimise the squared difference of the simulated and the recorded position. A cubic polynomial
of time is projected out of that difference first: LuGre's position has no restoring force, so
a noisy recorded force makes the simulated mass creep (a random walk of micrometres over
seconds) that the fit would otherwise absorb into σ0, σ1.

The residuals of such a fit are strongly correlated (the model filters the input's noise), so the
Jacobian std understates the error. `trials` re-simulates the experiment instead (a parametric
bootstrap): the fitted model's response to the recorded force, read by the record's encoder (its
quantum q, with a random phase) and with a fresh force noise of the record's level added to the
force (σ_n from the fourth difference of the force, std(Δ⁴u)/√70 for white noise on a smooth
force), refitted `count` times; the spread of the refits is the uncertainty quoted.
"""

from __future__ import annotations

import math

import numpy as np

from frictionlab.loop.simulate import Loop, record_matrix
from frictionlab.scenario.loading import validate
from frictionlab.scenario.model import Scenario
from frictionlab.store.force_records import ForceRecord, quantum
from frictionlab.studies.identify.fits import Fit, Parameter, fit

SUBSTEPS = 10  # the replay's plant steps per sample of the record
DECADES = 3.0  # the search spans start × 10^±DECADES


def replay(record: ForceRecord, mass: float, curve: dict[str, float], substeps: int) -> Scenario:
    """The scenario that drives the LuGre plant by the record's force (σ0, σ1 to be set)."""
    points = np.column_stack([record.time - record.time[0], record.force]).tolist()
    data = {
        "name": "identify-replay",
        "plant": {
            "mass": mass,
            "friction": {"kind": "lugre", "sigma0": 1.0, "sigma1": 1.0, **curve},
            "initial": {"position": float(record.position[0]), "velocity": 0.0, "bristle": 0.0},
        },
        "controller": {"kind": "force-drive", "points": points},
        "estimator": {"kind": "true"},
        "simulation": {
            "duration": record.time.size * record.sample_time,
            "sample_time": record.sample_time,
            "substeps": substeps,
        },
        "output": {"every": 1},
        "metrics": {"steady_after": 0.0},
    }
    return validate(data, "identify")


def simulated(base: Scenario, sigma0: float, sigma1: float) -> np.ndarray:
    """The position at every sample of the record, σ0, σ1 set (the compiled loop alone: a `Run`
    would write the scenario, a table of every sample, out as text each time)."""
    friction = base.plant.friction.model_copy(update={"sigma0": sigma0, "sigma1": sigma1})
    plant = base.plant.model_copy(update={"friction": friction})
    loop = Loop(base.model_copy(update={"plant": plant}))
    rec = record_matrix(loop.n, loop.layout.width)
    loop.run(loop.n, rec)
    if loop.status:
        return np.full(loop.n, 1e3)  # diverged: far from any record
    return rec[: loop.n, loop.layout.columns()["position"]].copy()


def drift_basis(t: np.ndarray) -> np.ndarray:
    """An orthonormal basis of the cubic polynomials of t (columns)."""
    s = (t - t.mean()) / max(np.ptp(t), 1e-300)
    q, _ = np.linalg.qr(np.column_stack([s**k for k in range(4)]))
    return q


def start(record: ForceRecord, mass: float) -> dict[str, float]:
    """σ0 from the quasi-static spring of the record's first tenth (y ≈ u/σ0 below the bristle
    mode), σ1 for a damping ratio of 1/2 at that stiffness."""
    n = max(8, record.time.size // 10)
    y = record.position[:n] - record.position[:n].mean()
    u = record.force[:n] - record.force[:n].mean()
    sigma0 = float(u @ y / (y @ y)) if y @ y > 0 else 1.0
    sigma0 = sigma0 if sigma0 > 0 else 1.0
    return {"sigma0": sigma0, "sigma1": math.sqrt(sigma0 * mass)}


def fit_presliding(
    record: ForceRecord,
    mass: float,
    curve: dict[str, float],
    substeps: int = SUBSTEPS,
    guess: dict[str, float] | None = None,
) -> Fit:
    base = replay(record, mass, curve, substeps)
    first = guess or start(record, mass)
    parameters = (
        Parameter(
            "sigma0", "N/m", first["sigma0"] / 10**DECADES, first["sigma0"] * 10**DECADES, True
        ),
        Parameter(
            "sigma1", "N s/m", first["sigma1"] / 10**DECADES, first["sigma1"] * 10**DECADES, True
        ),
    )
    q = drift_basis(record.time)

    def residuals(p: dict[str, float]) -> np.ndarray:
        r = simulated(base, p["sigma0"], p["sigma1"]) - record.position
        return r - q @ (q.T @ r)

    scale = max(float(np.std(record.position)), 1e-15)
    return fit(residuals, parameters, first, scale=scale)


def force_noise(force: np.ndarray) -> float:
    """σ_n of white noise on a smooth force: std(Δ⁴u)/√70 [N]."""
    return float(np.std(np.diff(force, 4)) / math.sqrt(70.0)) if force.size > 8 else 0.0


def encoder_quantum(position: np.ndarray) -> float:
    """q when the position is quantised (≥ 99 % of its steps whole multiples of the smallest), else 0."""
    q = quantum(position)
    if q <= 0:
        return 0.0
    steps = np.abs(np.diff(position)) / q
    whole = np.abs(steps - np.round(steps)) < 1e-6
    return q if whole.mean() >= 0.99 else 0.0


def trials(
    record: ForceRecord,
    mass: float,
    curve: dict[str, float],
    result: Fit,
    count: int,
    seed: int,
    substeps: int = SUBSTEPS,
) -> Fit:
    """Add the spread of `count` re-simulated experiments to `result` (module doc)."""
    base = replay(record, mass, curve, substeps)
    clean = simulated(base, result.values["sigma0"], result.values["sigma1"])
    sigma_n, q = force_noise(record.force), encoder_quantum(record.position)
    rng = np.random.Generator(np.random.PCG64(seed))
    samples = []
    for _ in range(count):
        y = clean
        if q > 0:
            phase = rng.uniform(0.0, q)
            y = q * np.floor((clean + phase) / q + 0.5) - phase
        synthetic = ForceRecord(
            record.path,
            record.time,
            record.force + sigma_n * rng.standard_normal(record.force.size),
            y,
            record.sample_time,
        )
        samples.append(fit_presliding(synthetic, mass, curve, substeps, result.values).values)
    result.add_spread(
        samples,
        f"{count} re-simulated experiments (force noise σ_n = {sigma_n:.3g} N, encoder q = {q:.3g} m)",
    )
    return result
