"""Lyapunov functions of a run, as signals: the adaptive filter's V1 (Lemma 1, Sec. 2) and the
compensator's V2 (reconstructed from eqs. 20, 24, 25), computed from the recorded samples.

**V1.** Lemma 1's function, with the OCR's third term read as ε̃_T² (the text defines ε̃_T right
after it and differentiates it):

    V1 = ½ (e_T² + θ̃_T²/γ + ε̃_T²),   θ̃_T = θ̂_T − θ_T0,   ε̃_T = ε̂_T − ε_T0,

for any constants with |θ_T(t) − θ_T0| ≤ ε_T0 (θ_T = y', "θ_T0 an unknown constant, ε_T0 a known
constant"); the proof gives V1' = −k e_T² − e_T ε_T − ε_T0 |e_T| ≤ −k e_T². The filter's forward
Euler step (`adaptive`, leakage = deadzone = 0) makes this, by algebra alone, the sampled identity

    V1_{j+1} − V1_j = Ts D_j + ½ Ts² (r_j² + (γ + 1) e_j²),   r_j = (e_{j+1} − e_j)/Ts,
    D_j = −k e_j² − e_j (v̄_j − θ_T0) − ε_T0 |e_j|  ≤  −k e_j²   if |v̄_j − θ_T0| ≤ ε_T0,

with v̄_j = (y_m,j+1 − y_m,j)/Ts the step mean of the measured derivative, which is what the Euler
step sees (noise-free: the mean of y' over the step). So the sampled V1 is *non-increasing within
the identity's tolerance* ½ Ts² (r_j² + (γ + 1) e_j²) — forward Euler's second-order excess — and
that, not "e_T settles", is what the lemma says of a run. Its consequences, checked too:
ε̂_T ≤ ε_T0 + √(2 V1(0)) and k Σ e_j² Ts ≤ V1(0) + Σ tolerance (e_T ∈ L2).

The constants are free within the hypothesis: `measured_bounds` takes the tightest from the step
means of y_m (noise-free: the hypothesis holds by construction; under noise the step means are
difference quotients of the noise and V1 becomes vacuous), `velocity_bounds` from the plant's true
velocity, which the simulation knows (under noise the hypothesis then fails for the signal the
filter differentiates, and V1 may rise: the lemma says nothing there).

**V2.** The paper prints no Lyapunov function for the compensator. With z̃ = z − ẑ (eq. 19, the
plant's true bristle), k̃ = k* − k̂ for reference weights k*, and x = (e, e_f*) with
e_f* = z̃ − (M/σ1) ė − ((Kd − Mρ)/σ1) e, eq. 24 (M ë + Kd ė + Kp e = σ1 z̃' + σ0 z̃) is
x' = A x + B z̃, e = C x, with A = [[−(Kd − Mρ)/M, −σ1/M], [cρ, −ρ]], B = (σ1/M, 0), C = (1, 0).
Eqs. 20 and 25 give (½ z̃² + k1/(2γ_k) |k̃|²)' = −(α|v| + k0) z̃² − k1 e z̃ − z̃ ε_f(v)|v| ẑ with
ε_f = α − k*ᵀζ. A storage W = xᵀ P x with W' = e z̃ + δ z̃² − δ (z̃ − K x)², δ = k0/k1, exists iff
Re G(jω) + δ ≥ 0 (KYP lemma; G(s) = (σ1 s + σ0)/(M s² + Kd s + Kp)): P solves
AᵀP + PA + (1/δ)(PB − Cᵀ/2)(BᵀP − C/2) = 0 and K = (BᵀP − C/2)/δ. Then

    V2 = ½ z̃² + (k1/(2γ_k)) |k* − k̂|² + k1 xᵀ P x,
    V2' = −α(v)|v| z̃² − k0 (z̃ − K x)² − z̃ ε_f(v)|v| ẑ        (the full-state loop),

non-increasing where the expansion is exact, and otherwise increasing only through its error
ε_f. In the position-only loop ẑ, e_f and k̂ are driven by v̂ instead of v, and V2' gains terms in
ε = v̂ − v that the bound does not hold: `compensator` returns ΔV2/Ts against the bound's step mean,
so that the samples where the filter error breaks V2 show.
"""

from __future__ import annotations

import importlib
import math
from dataclasses import dataclass

import numpy as np

from frictionlab.loop.run import Run
from frictionlab.studies.basis import alpha, zeta

ROUNDING = 16 * np.finfo(float).eps  # relative rounding allowed on V1 between two samples


def _every_sample(run: Run) -> None:
    if run.scenario.output.every != 1:
        raise ValueError(
            f"{run.scenario.name}: a Lyapunov function's increments need every sample "
            f"(output.every = 1, not {run.scenario.output.every})"
        )


def measured_bounds(run: Run) -> tuple[float, float]:
    """(θ_T0, ε_T0): the centre and half-range of the step means (y_m,j+1 − y_m,j)/Ts [m/s]."""
    _every_sample(run)
    return step_bounds(run.signals["position_measured"], run.scenario.simulation.sample_time)


def velocity_bounds(run: Run) -> tuple[float, float]:
    """(θ_T0, ε_T0) from the plant's true velocity at the samples [m/s]."""
    v = run.signals["velocity"]
    lo, hi = float(v.min()), float(v.max())
    return 0.5 * (hi + lo), 0.5 * (hi - lo)


@dataclass(frozen=True)
class FilterLyapunov:
    """V1 of a run at every sample and its increments against the sampled identity.

    `value` V1_j; `increase` V1_{j+1} − V1_j; `tolerance` ½ Ts² (r_j² + (γ+1) e_j²) plus rounding;
    `decrease` Ts D_j; `residual` the identity's residual increase − decrease − Ts² term."""

    theta0: float
    eps0: float
    value: np.ndarray
    increase: np.ndarray
    tolerance: np.ndarray
    decrease: np.ndarray
    residual: np.ndarray
    k: float
    ts: float
    filter_error: np.ndarray
    epsilon: np.ndarray

    @property
    def rises(self) -> int:
        """Samples where V1 increased at all."""
        return int(np.sum(self.increase > 0))

    @property
    def beyond(self) -> np.ndarray:
        """Samples where V1 increased by more than the identity's tolerance."""
        return self.increase > self.tolerance

    @property
    def non_increasing(self) -> bool:
        return not bool(self.beyond.any())

    @property
    def l2_budget(self) -> tuple[float, float]:
        """(k Σ e_j² Ts, V1(0) + Σ tolerance): e_T ∈ L2 is the first below the second."""
        e = self.filter_error[:-1]
        return float(self.k * np.sum(e * e) * self.ts), float(
            self.value[0] + np.sum(self.tolerance)
        )

    @property
    def epsilon_bound(self) -> tuple[float, float]:
        """(max ε̂_T, ε_T0 + √(2 V1(0))): Lemma 1's bound on the switching gain."""
        return float(np.max(self.epsilon)), self.eps0 + math.sqrt(2.0 * self.value[0])


def filter_function(run: Run, theta0: float, eps0: float) -> FilterLyapunov:
    """V1 of the adaptive filter's run (forward Euler, the paper's law) for the constants
    θ_T0, ε_T0 (see the module)."""
    _every_sample(run)
    est = run.scenario.estimator
    kind = getattr(est, "kind", "")
    if kind != "adaptive" or est.leakage or est.deadzone or est.discretisation != "euler":  # type: ignore[attr-defined]
        raise ValueError(
            "Lemma 1's V1 is the paper's filter's: estimator adaptive, forward Euler, "
            "leakage = deadzone = 0"
        )
    s = run.signals
    return filter_samples(
        s["estimator/filter_error"],
        s["estimator/theta"],
        s["estimator/epsilon"],
        s["position_measured"],
        float(est.k),  # type: ignore[attr-defined]
        float(est.gamma),  # type: ignore[attr-defined]
        run.scenario.simulation.sample_time,
        theta0,
        eps0,
    )


def step_bounds(ym: np.ndarray, ts: float) -> tuple[float, float]:
    """(θ_T0, ε_T0): the centre and half-range of the step means (y_m,j+1 − y_m,j)/Ts [m/s]."""
    vbar = np.diff(ym) / ts
    lo, hi = float(vbar.min()), float(vbar.max())
    return 0.5 * (hi + lo), 0.5 * (hi - lo)


def filter_samples(e, theta, eps, ym, k, gamma, ts, theta0, eps0) -> FilterLyapunov:
    """V1 from the filter's samples e_T, θ̂_T, ε̂_T (before each update) and the measurements
    y_m at every sample (a closed-loop run's record, or an open-loop estimate's internals)."""
    value = 0.5 * (e * e + (theta - theta0) ** 2 / gamma + (eps - eps0) ** 2)
    increase = np.diff(value)
    r = np.diff(e) / ts
    e0 = e[:-1]
    second = 0.5 * ts * ts * (r * r + (gamma + 1.0) * e0 * e0)
    vbar = np.diff(ym) / ts
    decrease = ts * (-k * e0 * e0 - e0 * (vbar - theta0) - eps0 * np.abs(e0))
    scale = np.maximum(value[:-1], value[1:])
    return FilterLyapunov(
        theta0,
        eps0,
        value,
        increase,
        second + ROUNDING * scale,
        decrease,
        increase - decrease - second,
        k,
        ts,
        e,
        eps,
    )


@dataclass(frozen=True)
class Storage:
    """The compensator's linear part for V2: A, B, P, K (see the module) and the gains."""

    a: np.ndarray
    b: np.ndarray
    p: np.ndarray
    k: np.ndarray
    mass: float
    sigma1: float
    kd: float
    rho: float
    k0: float
    k1: float
    gain: float


def storage(scenario) -> Storage:
    """A, B of eq. 24 in x = (e, e_f*) and the KYP storage P for δ = k0/k1 (a ValueError where
    Re G(jω) + δ ≥ 0 fails and no positive P exists)."""
    from scipy.linalg import solve_continuous_are  # deferred: scipy.linalg, for this study only

    ctl = scenario.controller
    m, s0, s1, _ = ctl.nominal.resolve(scenario.plant)
    rho = s0 / s1
    c = (ctl.kp - rho * ctl.kd + m * rho * rho) / s0
    a = np.array([[-(ctl.kd - m * rho) / m, -s1 / m], [c * rho, -rho]])
    b = np.array([[s1 / m], [0.0]])
    cc = np.array([[1.0, 0.0]])
    delta = ctl.k0 / ctl.k1
    p = solve_continuous_are(a, b, np.zeros((2, 2)), np.array([[-delta]]), s=-cc.T / 2)
    if np.min(np.linalg.eigvalsh(0.5 * (p + p.T))) <= 0:
        raise ValueError("no positive storage: Re G(jω) + k0/k1 ≥ 0 fails (KYP lemma)")
    k = ((b.T @ p - cc / 2) / delta).ravel()
    return Storage(a, b.ravel(), p, k, m, s1, ctl.kd, rho, ctl.k0, ctl.k1, ctl.adaptation_gain)


@dataclass(frozen=True)
class CompensatorLyapunov:
    """V2 at every sample, its rate ΔV2/Ts and the full-state bound's step mean, the terms' scale
    (|α|v|z̃²| + k0 (z̃ − Kx)² + |z̃ ε_f |v| ẑ|), and the approximation-error term z̃ ε_f |v| ẑ."""

    time: np.ndarray
    value: np.ndarray
    rate: np.ndarray
    bound: np.ndarray
    scale: np.ndarray
    approximation: np.ndarray

    def beyond(self, relative: float = 0.1) -> np.ndarray:
        """Samples where V2 rose faster than the bound allows, by more than `relative` × the
        terms' scale (beyond the O(Ts) residue of comparing a sampled rate with a step mean)."""
        return self.rate - self.bound > relative * self.scale

    @property
    def excess(self) -> np.ndarray:
        """∫₀ᵗ max(0, V2' − bound) dt at each sample: how much V2 has risen beyond what the
        full-state analysis allows (the full-state loop: the sampling's O(Ts) residue only)."""
        dt = np.diff(self.time, append=self.time[-1] + (self.time[-1] - self.time[-2]))
        rise = np.maximum(self.rate - self.bound, 0.0) * dt
        with np.errstate(invalid="ignore"):  # a diverging run: inf − inf from the blow-up on
            return np.cumsum(np.where(np.isfinite(rise), rise, np.inf))


def compensator(run: Run, weights: np.ndarray, part: Storage | None = None) -> CompensatorLyapunov:
    """V2 of a run of the adaptive LuGre compensator for the reference weights k* (see the
    module), from the plant's true z, v and the recorded ẑ, k̂."""
    _every_sample(run)
    sc = run.scenario
    part = part or storage(sc)
    s = run.signals
    z_tilde = s["bristle"] - s["bristle_estimate"]
    e = s["position_ref"] - s["position"]
    e_dot = s["velocity_ref"] - s["velocity"]
    ef = (
        z_tilde
        - (part.mass / part.sigma1) * e_dot
        - ((part.kd - part.mass * part.rho) / part.sigma1) * e
    )
    x = np.column_stack([e, ef])
    k_tilde = weights[None, :] - s["weights"]
    value = (
        0.5 * z_tilde**2
        + part.k1 / (2.0 * part.gain) * np.sum(k_tilde**2, axis=1)
        + part.k1 * np.einsum("ti,ij,tj->t", x, part.p, x)
    )
    v = s["velocity"]
    a = alpha(sc, v)
    eps_f = a - zeta(sc, v) @ weights
    approximation = z_tilde * eps_f * np.abs(v) * s["bristle_estimate"]
    dissipation = a * np.abs(v) * z_tilde**2 + part.k0 * (z_tilde - x @ part.k) ** 2
    bound = -dissipation - approximation
    ts = sc.simulation.sample_time
    return CompensatorLyapunov(
        s["time"][:-1],
        value,
        np.diff(value) / ts,
        0.5 * (bound[:-1] + bound[1:]),
        0.5 * (dissipation + np.abs(approximation))[:-1]
        + 0.5 * (dissipation + np.abs(approximation))[1:],
        approximation,
    )


def consistent_filter(scenario) -> float:
    """e_f(0) that makes eq. 17's z̃ equal z − ẑ at t = 0 (the full-state loop; the lab's default
    e_f(0) = 0 leaves them apart by that much times e^{−ρt}): z̃(0) − (M/σ1) ė(0) − ((Kd − Mρ)/σ1) e(0)."""
    ref = scenario.reference
    evaluate = importlib.import_module(ref.module_name()).evaluate
    yd, yd1, _ = evaluate(ref.parameters(scenario), 0.0)
    ctl, init = scenario.controller, scenario.plant.initial
    m, s0, s1, _ = ctl.nominal.resolve(scenario.plant)
    rho = s0 / s1
    z_tilde = init.bristle - ctl.initial.bristle
    return float(
        z_tilde
        - (m / s1) * (yd1 - init.velocity)
        - ((ctl.kd - m * rho) / s1) * (yd - init.position)
    )
