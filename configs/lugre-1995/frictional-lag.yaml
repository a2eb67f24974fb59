# yaml-language-server: $schema=../schema/scenario.schema.json
# Frictional lag (Canudas de Wit et al. 1995): the contact is moved at a velocity oscillating
# about a positive value, and the friction force, plotted against the velocity, runs round a
# hysteresis loop that widens with the frequency. The velocity v = 1.5 + cos(ωt) mm/s (between
# 0.5 and 2.5 mm/s: no reversal, across the Stribeck drop) is the choice of a public
# reconstruction of that paper (the paper's own amplitude is not verified here); ω = 25 rad/s
# here, the report runs 1, 10 and 25 rad/s (--set controller.frequency=ω/2π).
name: lugre-1995-frictional-lag
description: the friction force against an oscillating velocity (LuGre 1995, frictional lag)
plant:
  mass: 1.0                      # M = 1 [kg] (a velocity drive: the mass plays no part)
  friction:
    kind: lugre
    sigma0: 1.0e+5
    sigma1: 316.22776601683796
    sigma2: 0.4
    fc: 1.0
    fs: 1.5
    vs: 0.001
  initial: {position: 0.0, velocity: 0.0, bristle: 0.0}
controller:
  kind: velocity-drive           # v(t) = 1.5 mm/s + 1 mm/s cos(ω t)
  points: [[0, 0.0015]]          # [s, m/s]
  amplitude: 0.001               # [m/s]
  frequency: 3.978873577297384   # ω/2π [Hz], ω = 25 rad/s
  phase: 1.5707963267948966      # π/2: a cosine
estimator: {kind: "true"}
simulation:
  duration: 32.0                 # [s]: five periods at ω = 1 rad/s
  sample_time: 0.0001            # v held over 0.1 ms
  integrator: rk4
  substeps: 1                    # h = 0.1 ms (docs/friction-report.md: the step study)
output:
  every: 1
metrics:
  steady_after: 0.0
