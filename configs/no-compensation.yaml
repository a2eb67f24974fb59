# yaml-language-server: $schema=schema/scenario.schema.json
# The baseline: the paper's plant, reference and PD gains (Sec. 4.3) with the friction left
# uncompensated and the true velocity, to show what compensation buys. docs/simulation.md: rms_error 0.974035.
# Every number below is printed in the paper unless a comment says otherwise.
name: no-compensation
description: the paper's plant, reference and PD gains with no friction compensation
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
  kind: pd                       # u = M y_d'' + Kd ê + Kp e, no friction compensation
  kp: 1.0                        # Kp = 1, the paper's gain
  kd: 1.0                        # Kd = 1, the paper's gain
estimator:
  kind: "true"                   # the plant's velocity: as in full-state.yaml, so only the compensation differs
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
