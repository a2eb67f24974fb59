# yaml-language-server: $schema=schema/scenario.schema.json
# The paper's noisy example (configs/paper-noisy.yaml: Mitsunaga & Matsuo 2008, Sec. 4.3, additive
# N(0, 10⁻⁴) on the measured position, read as std 0.01 m, docs/model.md §5), set up to compare velocity
# estimators. Plant, reference, controller and noise are the paper's; only the estimator differs.
#
# Suggested comparison (each --estimator replaces the estimator section below; 5 noise seeds):
#   frictionlab compare configs/compare-noisy.yaml --seeds 5 \
#     -e true -e adaptive -e adaptive:gamma=1000,k=100 -e adaptive:gamma=1000,k=100,leakage=1 \
#     -e finite-difference -e dirty-derivative:tau=0.5 -e high-gain:epsilon=0.1 \
#     -e kalman:process_noise=0.001 -e levant:lipschitz=1 -e levant:lipschitz=1,order=2
#
# The estimator: the adaptive differential filter with gains measured to track here (docs/model.md §6:
# the published k = 1, γ = 0.5 diverge within seconds). Measured with `frictionlab compare` on this
# scenario (300 s, seed 1 unless said): γ = 100 diverges for every k in 10…200; γ = 200 diverges in
# 4 of 5 seeds at k = 50; γ = 300…3000 track, best near γ = 1000 (rms_error 0.144 m at k = 100,
# 0.165 ± 0.020 m over seeds 1…5, rms_velocity_error 0.049 m/s); γ = 10000 diverges for k ≤ 30.
# Noise-free (configs/paper.yaml) the same gains give rms_error 0.084 m against 0.073 m with the true
# velocity. k = 100 puts the filter's linear part s² + k s + γ at damping k/(2√γ) ≈ 1.6.
name: compare-noisy
description: Mitsunaga & Matsuo 2008, Sec. 4.3, noise N(0, 1e-4) on the measured position, for compare
plant:
  mass: 10.0                     # M = 10 [kg]
  friction:                      # LuGre, Sec. 4.3
    sigma0: 5.0                  # σ0 = 5 [N/m]
    sigma1: 4.47213595499958     # σ1 = 2√5 [N s/m]
    sigma2: 0.01                 # σ2 = 0.01 [N s/m]
    fc: 1.0                      # fc = 1 [N]
    fs: 1.5                      # fs = 1.5 [N]
    vs: 0.1                      # vs = 0.1 [m/s]
  initial: {position: 0.0, velocity: 0.2, bristle: 1.0}   # y(0) = 0, y'(0) = 0.2, z(0) = 1
reference:
  kind: sine                     # y_d = 3 sin(0.02 π t)
  amplitude: 3.0                 # [m]
  frequency: 0.01                # [Hz] = 0.02π rad/s
controller:
  kind: adaptive-lugre           # Canudas de Wit et al., paper eqs. 26-33
  kp: 1.0                        # Kp = 1
  kd: 1.0                        # Kd = 1
  k0: 1.0                        # k0 = 1
  k1: 0.1                        # k1 = 0.1
  adaptation_gain: 50.0          # Γ = 50 I
  fuzzy:
    centers: [-1.0, -0.5, 0.0, 0.5, 1.0]   # v̄_1..5 [m/s]
    widths: 0.5                  # σ_j = 0.5 [m/s]
  initial: {bristle: 0.0, filter: 0.0, weights: 0.0}     # not in the paper: docs/model.md §4 defaults
estimator:
  kind: adaptive                 # the adaptive differential filter, eqs. 9-11
  k: 100.0                       # not the paper's k = 1: measured, see the header
  gamma: 1000.0                  # not the paper's γ = 0.5: measured, see the header
  initial: {theta: 0.0, epsilon: 0.0}   # not in the paper: docs/model.md §3 defaults; ŷ_T(0) = y_m(0)
noise:
  std: 0.01                      # N(0, 10⁻⁴) read as variance 1e-4: std 0.01 m (docs/model.md §5)
  seed: 1                        # --seeds N runs seeds 1 … N
simulation:
  duration: 300.0                # the figures' horizon [0, 300] s
  sample_time: 0.001             # not in the paper: 1 ms, as in configs/paper.yaml
  integrator: rk4
  substeps: 1
  divergence_limit: 1.0e6        # [m]
output:
  every: 10                      # keep every 10th sample (10 ms)
metrics:
  steady_after: 100.0            # [s] the paper's Fig. 2 shows [0, 100] s as the transient
