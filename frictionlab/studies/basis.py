"""The fuzzy basis approximation of α (Sec. 3, eqs. 13–15): how well a scenario's fuzzy sets can
represent α(v) = σ0/g(v), with which weights, and which directions of k̂ a run excites.

The paper assumes "the approximation error is … bounded and sufficiently small" without a number.
What can be computed:

- `best_fit`: the least-squares weights k of α(v) ≈ kᵀζ(v) over |v| ≤ V (points evenly spaced),
  the largest and rms error, and the condition number σ_max/σ_min of the regressor [ζ(v_i)]: how
  much a small error in k (or in the data) is amplified in the fit;
- `excitation`: the Gram matrix G = Σ φ φᵀ Ts of the update law's regressor φ = ζ(v̂)|v̂|ẑ along a
  run (eqs. 25, 33: k̂' = −(Γ/k1) φ z̃): its eigenvalues say how strongly the run drives each
  direction of k̂, its eigenvectors which directions;
- `trajectory_weights`: the weights that fit the term α(v)|v|z of eq. 20 along a run best, in the
  directions the run excites (Gram eigenvalue ≥ `floor` × the largest), 0 in the others — the
  "true" k that a Lyapunov function of the compensator can use (frictionlab.studies.lyapunov).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from frictionlab.loop.run import Run
from frictionlab.model.friction.lugre import LuGre
from frictionlab.model.fuzzy import evaluate
from frictionlab.scenario.model import Scenario


def alpha(scenario: Scenario, v: np.ndarray) -> np.ndarray:
    """α(v) = σ0/g(v) of the scenario's plant [1/m], g(v) = fc + (fs − fc) exp(−(v/vs)²) as
    frictionlab.model.lugre.stribeck has it: of a LuGre plant, the model the compensator assumes."""
    f = scenario.plant.friction
    if not isinstance(f, LuGre):
        raise ValueError(f"α = σ0/g(v) is LuGre's; the plant's friction model is {f.kind_key!r}")
    v = np.atleast_1d(np.asarray(v, dtype=float))
    return f.sigma0 / (f.fc + (f.fs - f.fc) * np.exp(-((v / f.vs) ** 2)))


def zeta(scenario: Scenario, v: np.ndarray) -> np.ndarray:
    """ζ(v) of the controller's fuzzy sets, shape (len(v), n)."""
    fuzzy = scenario.controller.fuzzy  # type: ignore[attr-defined]
    return evaluate(v, fuzzy.centers, fuzzy.width_array())


@dataclass(frozen=True)
class Fit:
    """A least-squares fit of α over |v| ≤ speed: weights [1/m], errors [1/m] and where the
    largest is, the regressor's condition number, and α's range there."""

    speed: float
    weights: np.ndarray
    max_error: float
    at: float
    rms_error: float
    condition: float
    alpha_low: float
    alpha_high: float


def best_fit(scenario: Scenario, speed: float, points: int = 4001) -> Fit:
    """The least-squares fit of α(v) ≈ kᵀζ(v) at `points` evenly spaced v in [−speed, speed]."""
    v = np.linspace(-speed, speed, points)
    a, z = alpha(scenario, v), zeta(scenario, v)
    k, *_ = np.linalg.lstsq(z, a, rcond=None)
    err = z @ k - a
    i = int(np.argmax(np.abs(err)))
    s = np.linalg.svd(z, compute_uv=False)
    return Fit(
        speed,
        k,
        float(abs(err[i])),
        float(v[i]),
        float(np.sqrt(np.mean(err * err))),
        float(s[0] / s[-1]),
        float(a.min()),
        float(a.max()),
    )


@dataclass(frozen=True)
class Excitation:
    """The Gram matrix of φ = ζ(v̂)|v̂|ẑ over a window: eigenvalues (descending) and eigenvectors
    (columns), and their ratio largest/smallest."""

    eigenvalues: np.ndarray
    directions: np.ndarray

    @property
    def condition(self) -> float:
        return float(self.eigenvalues[0] / self.eigenvalues[-1])


def regressor(run: Run, velocity: str = "velocity_estimate", bristle: str = "bristle_estimate"):
    """φ = ζ(v)|v|ẑ at every recorded sample, shape (rows, n)."""
    s = run.signals
    v = s[velocity]
    return zeta(run.scenario, v) * (np.abs(v) * s[bristle])[:, None]


def excitation(run: Run, mask: np.ndarray) -> Excitation:
    """The Gram matrix Σ φ φᵀ Δt over the recorded rows of `mask` (Δt: the recorded spacing)."""
    phi = regressor(run)[mask]
    dt = run.scenario.simulation.sample_time * run.scenario.output.every
    values, vectors = np.linalg.eigh(phi.T @ phi * dt)
    order = np.argsort(values)[::-1]
    return Excitation(values[order], vectors[:, order])


def trajectory_weights(run: Run, mask: np.ndarray, floor: float = 1e-6) -> np.ndarray:
    """k* minimising Σ (α(v)|v|z − k*ᵀζ(v)|v|z)² over the rows of `mask` (the true v and z of the
    plant: eq. 20's term), restricted to the eigen-directions of the Gram matrix of ζ(v)|v|z with
    eigenvalue ≥ floor × the largest (the others: 0)."""
    s = run.signals
    v, z = s["velocity"][mask], s["bristle"][mask]
    weight = np.abs(v) * z
    phi = zeta(run.scenario, v) * weight[:, None]
    target = alpha(run.scenario, v) * weight
    values, vectors = np.linalg.eigh(phi.T @ phi)
    keep = values >= floor * values.max()
    basis = vectors[:, keep]
    coefficients, *_ = np.linalg.lstsq(phi @ basis, target, rcond=None)
    return basis @ coefficients
