"""Lyapunov functions as signals (frictionlab.studies.lyapunov) and the basis fit
(frictionlab.studies.basis): V1's sampled identity, its decrease noise-free, the storage of V2
and its rate against the full-state bound, the least-squares fit of α."""

import math

import numpy as np
import pytest
from conftest import CONFIGS

from frictionlab.loop.simulate import simulate
from frictionlab.store.scenarios import load_scenario
from frictionlab.studies import basis, lyapunov

EVERY = "output.every=1"
GOOD = ("estimator.k=300", "estimator.gamma=1000")


def run(preset, *extra):
    return simulate(load_scenario(CONFIGS / f"{preset}.yaml", [EVERY, *extra]))


def test_v1_sampled_identity_holds_to_rounding_and_v1_does_not_rise():
    """ΔV1 = Ts D_j + ½Ts²(r² + (γ+1)e²) exactly (by algebra of the Euler step); noise-free
    with θ_T0, ε_T0 from the step means, V1 never rises beyond the Ts² term, the increases that
    remain are that term's, and the lemma's bounds hold: ε̂_T ≤ ε_T0 + √(2V1(0)), k Σe²Ts ≤ V1(0)."""
    r = run("paper", "simulation.duration=30", *GOOD)
    theta0, eps0 = lyapunov.measured_bounds(r)
    f = lyapunov.filter_function(r, theta0, eps0)
    assert np.max(np.abs(f.residual)) <= 1e-12 * np.max(f.value)
    assert f.non_increasing and f.rises > 0  # rises exist, all within Forward Euler's excess
    assert np.all(f.decrease <= -f.k * f.ts * r.signals["estimator/filter_error"][:-1] ** 2 + 1e-18)
    budget, bound = f.l2_budget
    assert 0 < budget <= bound
    eps_max, eps_bound = f.epsilon_bound
    assert eps_max <= eps_bound
    assert f.value[-1] < f.value[0]


def test_v1_with_a_wrong_constant_or_under_noise():
    """ε_T0 below the half-range breaks the hypothesis and V1 rises beyond its tolerance; under
    noise, with the true velocity's range, the filter's input has no bounded derivative and V1
    rises beyond it too (Lemma 1 says nothing there)."""
    r = run("paper", "simulation.duration=30", *GOOD)
    theta0, eps0 = lyapunov.measured_bounds(r)
    assert not lyapunov.filter_function(r, theta0, 0.5 * eps0).non_increasing
    noisy = run("paper-noisy", "simulation.duration=30", *GOOD)
    f = lyapunov.filter_function(noisy, *lyapunov.velocity_bounds(noisy))
    assert f.beyond.mean() > 0.01
    with pytest.raises(ValueError, match="every sample"):
        lyapunov.filter_function(
            simulate(load_scenario(CONFIGS / "paper.yaml", ["simulation.duration=1"])), 0, 1
        )


def test_the_storage_solves_the_kyp_riccati_equation():
    """AᵀP + PA + (1/δ)(PB − Cᵀ/2)(BᵀP − C/2) = 0 with P > 0, δ = k0/k1; A's eigenvalues are the
    roots of M s² + Kd s + Kp (eq. 24's left-hand side) — for the paper, 10 s² + s + 1."""
    sc = load_scenario(CONFIGS / "full-state.yaml")
    st = lyapunov.storage(sc)
    b, c = st.b[:, None], np.array([[1.0, 0.0]])
    delta = st.k0 / st.k1
    lhs = st.a.T @ st.p + st.p @ st.a + (st.p @ b - c.T / 2) @ (b.T @ st.p - c / 2) / delta
    assert np.max(np.abs(lhs)) < 1e-12
    assert np.all(np.linalg.eigvalsh(st.p) > 0)
    np.testing.assert_allclose(sorted(np.linalg.eigvals(st.a), key=np.imag),
                               sorted(np.roots([10.0, 1.0, 1.0]), key=np.imag), rtol=1e-12)  # fmt: skip


def test_v2_follows_its_full_state_bound_and_the_filter_error_breaks_it():
    """Full state with the consistent e_f(0): x = (e, e_f*) obeys eq. 24 (e_f*' = −ρ e_f* + cρ e
    to O(Ts)), and V2' stays at its bound −α|v|z̃² − k0(z̃ − Kx)² − z̃ε_f|v|ẑ: over 60 s the
    excess above it is below 1 % of V2's drop. With the filter (k = 300, γ = 1000) V2 rises beyond
    the bound by more than V2's own drop."""
    sc = load_scenario(CONFIGS / "full-state.yaml")
    consistent = f"controller.initial.filter={lyapunov.consistent_filter(sc)!r}"
    assert lyapunov.consistent_filter(sc) == pytest.approx(
        1 + (10 / 2 / math.sqrt(5)) * 0.0115, rel=1e-3
    )
    fs = run("full-state", "simulation.duration=60", consistent)
    st = lyapunov.storage(sc)
    s = fs.signals
    e, e_dot = s["position_ref"] - s["position"], s["velocity_ref"] - s["velocity"]
    z_tilde = s["bristle"] - s["bristle_estimate"]
    ef = z_tilde - st.mass / st.sigma1 * e_dot - (st.kd - st.mass * st.rho) / st.sigma1 * e
    c = st.a[1, 0] / st.rho
    slope = np.diff(ef) / 1e-3 - (-st.rho * ef[:-1] + c * st.rho * e[:-1])
    assert (
        np.quantile(np.abs(slope), 0.99)
        < 1e-3 * np.quantile(np.abs(np.diff(ef) / 1e-3), 0.99) + 1e-4
    )
    weights = basis.trajectory_weights(fs, s["time"] >= 0)
    v2 = lyapunov.compensator(fs, weights, st)
    drop = v2.value[0] - v2.value[-1]
    assert drop > 0 and v2.excess[-1] < 0.01 * drop
    po = run("paper", "simulation.duration=60", consistent, *GOOD)
    broken = lyapunov.compensator(po, weights, st)
    assert broken.excess[-1] > drop


def test_best_fit_of_alpha_on_the_paper_sets():
    """Over |v| ≤ 3·0.02π = 0.1885 m/s the five sets fit α = σ0/g(v) within a few % of α, with
    weights of order 1e3 1/m alternating in sign (cond ~1e4); a constant cannot do better than half
    α's range, (α(0.1885) − α(0))/2, and the sets sum to 1, so equal weights are that constant."""
    sc = load_scenario(CONFIGS / "full-state.yaml")
    fit = basis.best_fit(sc, 0.06 * math.pi)
    assert fit.alpha_low == pytest.approx(5 / 1.5) and fit.max_error < 0.05 * fit.alpha_low
    assert np.max(np.abs(fit.weights)) > 500 and np.all(np.diff(np.sign(fit.weights)) != 0)
    assert 1e3 < fit.condition < 1e6
    np.testing.assert_allclose(basis.zeta(sc, np.array([-0.3, 0.0, 2.0])).sum(axis=1), 1.0)
    assert fit.max_error < (fit.alpha_high - fit.alpha_low) / 2
