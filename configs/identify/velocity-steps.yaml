# yaml-language-server: $schema=../schema/scenario.schema.json
# The Stribeck part of `frictionlab identify` (docs/friction.md): the contact moved at constant
# velocities, 0.1 … 300 mm/s, alternating in sign, each held for 1 mm of travel or 1 s, whichever
# is longer; the friction force (`control`, what the velocity drive applies) and the measured
# position at 1 kHz are the record. The speeds sample the Stribeck drop below a few vs and the
# viscous slope above: without the speeds below a few vs, fs and vs are not determined; without
# those well above it, σ2 is not. The 1995 parameter set; any plant with --set plant.friction=….
name: identify-velocity-steps
description: constant-velocity segments for the Stribeck curve (frictionlab identify)
plant:
  mass: 1.0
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
  kind: velocity-drive           # v(t): steps, each point (t [s], v [m/s]), a repeated time a step
  points: [
    [0, 0.0001],
    [10, 0.0001],
    [10, -0.0002],
    [15, -0.0002],
    [15, 0.0004],
    [17.5, 0.0004],
    [17.5, -0.0007],
    [18.9286, -0.0007],
    [18.9286, 0.001],
    [19.9286, 0.001],
    [19.9286, -0.0014],
    [20.9286, -0.0014],
    [20.9286, 0.002],
    [21.9286, 0.002],
    [21.9286, -0.003],
    [22.9286, -0.003],
    [22.9286, 0.005],
    [23.9286, 0.005],
    [23.9286, -0.01],
    [24.9286, -0.01],
    [24.9286, 0.03],
    [25.9286, 0.03],
    [25.9286, -0.1],
    [26.9286, -0.1],
    [26.9286, 0.3],
    [27.9286, 0.3]
  ]
estimator: {kind: "true"}
simulation:
  duration: 27.9286                 # [s]
  sample_time: 0.001             # the record's 1 kHz
  integrator: rk4
  substeps: 50                   # h = 20 µs: the bristle relaxes at 3e4 1/s at 0.3 m/s
output:
  every: 1
metrics:
  steady_after: 0.0
