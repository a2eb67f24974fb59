# yaml-language-server: $schema=schema/scenario.schema.json
# The example of Mitsunaga & Matsuo 2008, Sec. 4.3, noise-free, as read in docs/model.md.
# Every number below is printed in the paper unless a comment says otherwise.
name: paper
description: Mitsunaga & Matsuo 2008, Sec. 4.3, noise-free, published gains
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
  k: 1.0                         # k = 1
  gamma: 0.5                     # γ = 0.5
  initial: {theta: 0.0, epsilon: 0.0}   # not in the paper: docs/model.md §3 defaults; ŷ_T(0) = y_m(0)
noise:
  std: 0.0                       # noise-free case
  seed: 1
simulation:
  duration: 300.0                # the figures' horizon [0, 300] s
  sample_time: 0.001             # not in the paper: 1 ms, fine against every time constant here
  integrator: rk4
  substeps: 1
  divergence_limit: 1.0e6        # [m]
output:
  every: 10                      # keep every 10th sample (10 ms)
metrics:
  steady_after: 100.0            # [s] the paper's Fig. 2 shows [0, 100] s as the transient
