"""The adaptive filter's discretisations: the forward-Euler stability region, and the exact step
(`discretisation: exact`) against the closed-form transition, a fine integration of the continuous
filter, and its stability for every k, γ > 0 (docs/model.md §3)."""

import math

import numpy as np
import pytest
import scipy.linalg
from numba import njit

from frictionlab.model.estimators import adaptive
from frictionlab.model.estimators.adaptive import euler_radius, euler_stable
from frictionlab.model.estimators.adaptive_exact import transition
from tests.test_estimators import make, open_loop


def system(k, gamma):
    return np.array([[-k, 1.0], [-gamma, 0.0]])


def van_loan(k, gamma, ts):
    """(Φ, g) from scipy's expm of [[A, e1], [0, 0]] ts, an independent computation."""
    m = np.zeros((3, 3))
    m[:2, :2], m[0, 2] = system(k, gamma), 1.0
    e = scipy.linalg.expm(m * ts)
    return e[:2, :2], e[:2, 2]


def log_uniform(rng, lo, hi, n):
    return 10.0 ** rng.uniform(math.log10(lo), math.log10(hi), n)


def test_transition_matches_expm_across_damping():
    """Over- and underdamped, small and large steps: the closed form and scipy agree."""
    for k, gamma, ts in [
        (300.0, 1000.0, 1e-3),  # overdamped, |q| < 1 (series)
        (1.0, 0.5, 1e-3),  # underdamped, series
        (1.0, 1e4, 1e-3),  # underdamped, series (q = −10)
        (1e4, 1.0, 1e-2),  # strongly overdamped: λ_f Ts = −100
        (0.1, 1e6, 1e-2),  # q ≤ −1: cos/sin
        (2.0, 1.0, 0.7),  # critically damped
    ]:
        p11, p12, p21, p22, g1, g2 = transition(k, gamma, ts)
        phi, g = van_loan(k, gamma, ts)
        np.testing.assert_allclose([[p11, p12], [p21, p22]], phi, rtol=1e-11, atol=1e-14)
        np.testing.assert_allclose([g1, g2], g, rtol=1e-10, atol=1e-16)


@pytest.mark.parametrize("eta", [0.0, 1e-15, -1e-15, 1e-9, -1e-9])
def test_transition_at_critical_damping_is_the_analytic_form(eta):
    """k² = 4γ: N = A + (k/2) I is nilpotent, e^{A t} = e^{−kt/2} [[1 − kt/2, t], [−γ t, 1 + kt/2]];
    within 1e-9 of it the closed form stays continuous (no 0/0 of the two-eigenvalue formula)."""
    k, ts = 40.0, 2e-3
    gamma = k * k / 4.0 * (1.0 + eta)
    p11, p12, p21, p22, _, _ = transition(k, gamma, ts)
    h, decay = k / 2.0, math.exp(-k * ts / 2.0)
    exact = decay * np.array([[1 - h * ts, ts], [-gamma * ts, 1 + h * ts]])
    np.testing.assert_allclose([[p11, p12], [p21, p22]], exact, rtol=1e-8 * max(1, abs(eta) * 1e9))


def test_exact_step_is_stable_for_every_gain_and_step():
    """eig Φ = e^{λ Ts} with Re λ < 0 for every k, γ > 0: over random (k, γ, Ts) spanning ten and
    more decades the spectral radius is below 1 and equals e^{max Re λ · Ts}."""
    rng = np.random.default_rng(3)
    n = 2000
    for k, gamma, ts in zip(
        log_uniform(rng, 1e-3, 1e5, n), log_uniform(rng, 1e-3, 1e9, n), log_uniform(rng, 1e-5, 1, n)
    ):
        p11, p12, p21, p22, _, _ = transition(k, gamma, ts)
        radius = max(abs(np.linalg.eigvals(np.array([[p11, p12], [p21, p22]]))))
        expected = math.exp(max(np.linalg.eigvals(system(k, gamma)).real) * ts)
        assert radius < 1.0 or expected > 1.0 - 1e-12, (k, gamma, ts)
        assert radius == pytest.approx(expected, rel=1e-7, abs=1e-12), (k, gamma, ts)


def test_euler_region_is_the_spectral_radius_of_the_step():
    """γTs < k < 2/Ts + γTs/2 ⇔ ρ(I + Ts A) < 1, against numpy's eigenvalues."""
    rng = np.random.default_rng(4)
    n = 4000
    disagree = 0
    for k, gamma, ts in zip(
        log_uniform(rng, 1e-2, 1e5, n), log_uniform(rng, 1e-2, 1e9, n), log_uniform(rng, 1e-5, 1, n)
    ):
        rho = max(abs(np.linalg.eigvals(np.eye(2) + ts * system(k, gamma))))
        assert euler_radius(k, gamma, ts) == pytest.approx(rho, rel=1e-9)
        if abs(rho - 1.0) > 1e-9:
            disagree += euler_stable(k, gamma, ts) != (rho < 1.0)
    assert disagree == 0
    # the map's boundary cells at Ts = 1 ms: γTs = k is the unit circle
    assert euler_radius(1.0, 1000.0, 1e-3) == pytest.approx(1.0, abs=1e-12)
    assert not euler_stable(1.0, 3000.0, 1e-3) and euler_stable(1.0, 3000.0, 1e-4)
    assert euler_stable(300.0, 1000.0, 1e-3)


def test_euler_linear_part_diverges_outside_and_exact_does_not():
    """The filter on y = 3 sin(0.02πt) at k = 1, γ = 10⁴, Ts = 1 ms (ρ = 1.0045): Euler runs
    away within seconds; the exact step follows y' (error of the filter's own lag)."""
    ts = 1e-3
    t = np.arange(int(20 / ts)) * ts
    y, v = 3 * np.sin(0.02 * np.pi * t), 0.06 * np.pi * np.cos(0.02 * np.pi * t)
    gains = {"kind": "adaptive", "k": 1.0, "gamma": 1e4}
    euler, _ = open_loop(gains, y, ts)
    exact, _ = open_loop({**gains, "discretisation": "exact"}, y, ts)
    assert not np.all(np.abs(euler) < 1e3)  # grows by ρ^N = 1.0045^20000
    late = t > 10
    assert np.max(np.abs(exact[late] - v[late])) < 0.01 * np.max(np.abs(v))


def test_exact_step_follows_a_ramp_exactly():
    """A ramp is linear between samples, so the first-order hold is exact: started on it
    (ŷ = y, θ̂ = v), e_T stays 0 and θ̂_T = v to rounding, at any Ts — also where Euler is unstable."""
    for ts in (1e-3, 0.05):
        y = 0.3 * np.arange(2000) * ts - 1.0
        settings = {"kind": "adaptive", "k": 1.0, "gamma": 1e4, "discretisation": "exact"}
        vhat, internals = open_loop({**settings, "initial": {"theta": 0.3}}, y, ts)
        np.testing.assert_allclose(vhat, 0.3, rtol=1e-12)
        assert np.max(np.abs(internals[:, 2])) < 1e-12


@njit(cache=True)
def continuous_filter(k, gamma, amplitude, omega, h, n, every):
    """The continuous filter (eqs. 9–10) by forward Euler at a step h ≪ Ts on the analytic
    y = A sin ωt, the relay at every step: the reference solution, θ̂ at every `every`-th step."""
    y_hat, theta, eps = 0.0, 0.0, 0.0
    out = np.empty(n // every)
    for i in range(n):
        if i % every == 0:
            out[i // every] = theta
        e = y_hat - amplitude * np.sin(omega * i * h)
        y_hat += h * (-k * e + theta - eps * np.sign(e))
        theta -= h * gamma * e
        eps += h * abs(e)
    return out


def test_exact_step_converges_to_the_continuous_filter():
    """k = 300, γ = 1000 on y = 3 sin(0.02πt) + 0.05 sin(πt) is hard on the relay; a simpler sine
    here, against the continuous filter integrated at h = Ts/1000: at Ts = 1 ms the exact step is
    within 1e-6 m/s of it over 2–20 s, more than 100 times closer than the Euler step, and both
    errors shrink as Ts does (Euler's in proportion: first order)."""
    k, gamma, amplitude, omega = 300.0, 1000.0, 0.1, 2.0
    errors = {}
    for ts in (1e-3, 2.5e-4):
        n = round(20 / ts)
        t = np.arange(n) * ts
        y = amplitude * np.sin(omega * t)
        reference = continuous_filter(k, gamma, amplitude, omega, ts / 1000, n * 1000, 1000)
        late = t >= 2
        for scheme in ("euler", "exact"):
            settings = {"kind": "adaptive", "k": k, "gamma": gamma, "discretisation": scheme}
            # both read θ̂ at t_j: Euler its recursion's θ̂_j, exact θ̂ after the step to t_j
            vhat, _ = open_loop(settings, y, ts)
            errors[scheme, ts] = float(np.sqrt(np.mean((vhat - reference)[late] ** 2)))
    assert errors["exact", 1e-3] < 1e-6
    assert errors["exact", 1e-3] < errors["euler", 1e-3] / 100
    assert errors["euler", 2.5e-4] == pytest.approx(errors["euler", 1e-3] / 4, rel=0.2)
    assert errors["exact", 2.5e-4] < errors["exact", 1e-3]


def test_exact_relay_slides_without_chattering_and_keeps_the_total_variation():
    """Implicit relay: e_T = 0 exactly at the samples while the filter slides, which it can only
    while |θ̂_T − y'| ≤ ε̂_T (the continuous sliding condition, here with the step mean of y');
    e_T changes sign a few times where Euler's chatters thousands of times; and
    ε̂_T − ε̂_T(0) = TV(θ̂_T)/γ at every sample (the identity of ε̂' = |e_T| = |θ̂'|/γ)."""
    ts = 1e-3
    t = np.arange(int(60 / ts)) * ts
    y = 0.2 * t + 0.1 * np.sin(t)
    gamma = 0.5
    _, internals = open_loop({"kind": "adaptive", "discretisation": "exact"}, y, ts)
    theta, eps, e = internals.T
    tv = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(theta)))])
    np.testing.assert_allclose(eps, tv / gamma, rtol=1e-12, atol=1e-15)
    late = t > 50
    sliding = late & (e == 0.0)
    assert sliding.sum() > 0.8 * late.sum()
    vbar = np.diff(y, prepend=y[0]) / ts  # the step mean the sample's step saw
    assert np.all(np.abs(theta - vbar)[sliding] <= eps[sliding] * (1 + 1e-9))
    assert np.sum(np.diff(np.sign(e[late])) != 0) < 20
    euler = open_loop({"kind": "adaptive"}, y, ts)[1][:, 2]
    assert np.sum(np.diff(np.sign(euler[late])) != 0) > 1000  # Euler chatters there


def test_exact_is_refused_for_another_sample_time():
    est, scenario = make({"kind": "adaptive", "discretisation": "exact"}, 1e-3, 10)
    p = est.parameters(scenario)
    s, out = np.array(est.initial_state(scenario)), np.zeros(3)
    adaptive.init(p, s, 0.0)
    assert math.isnan(adaptive.update(p, s, 0.0, 0.0, 2e-3, out))


@pytest.mark.parametrize("k, ts", [(1.0, 1e-3), (300.0, 1e-3), (300.0, 1e-4)])
def test_euler_relay_chatters_and_pumps_the_switching_gain(k, ts):
    """On a constant signal the sampled relay has the period-2 orbit e_T = ±Ts ε̂/(2 − kTs), so
    ε̂' = |e_T| makes ε̂ grow exponentially at Ts/(2 − kTs) per second — a pure discretisation
    effect (0 as Ts → 0), which the exact step does not have (it slides on e_T = 0)."""
    n = round(40 / ts)
    y = np.full(n, 0.5)
    initial = {"epsilon": 1e-3, "theta": 1e-4}  # θ̂ off y' = 0, within ε̂: the relay holds it
    settings = {"kind": "adaptive", "k": k, "gamma": 1000.0, "initial": initial}
    _, internals = open_loop(settings, y, ts)
    t = np.arange(n) * ts
    late = t > 10
    rate = np.polyfit(t[late], np.log(internals[late, 1]), 1)[0]
    assert rate == pytest.approx(ts / (2 - k * ts), rel=0.01)
    _, exact = open_loop({**settings, "discretisation": "exact"}, y, ts)
    assert np.all(exact[late, 1] == exact[-1, 1]) and np.all(exact[late, 2] == 0.0)
