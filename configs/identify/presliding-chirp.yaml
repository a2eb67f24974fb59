# yaml-language-server: $schema=../schema/scenario.schema.json
# The presliding part of `frictionlab identify` (docs/friction.md): a force chirp of 1 N
# (below fc: the mass stays in presliding) from 1 to 100 Hz over 2 s on the mass at rest, through
# the bristle's resonance √(σ0/M)/2π = 50 Hz; the applied force and the measured position at
# 10 kHz are the record. The amplitude must move the bristle by many encoder steps: with a 1 µm
# encoder, docs/friction-report.md ("What the presliding experiment needs") measures 0.1 … 1 N.
name: identify-presliding-chirp
description: a force chirp in presliding for σ0 and σ1 (frictionlab identify)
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
  kind: force-drive              # u = 1 N sin(2π (f0 t + (f1 − f0) t²/(2T)))
  points: [[0, 0]]
  amplitude: 1.0                 # [N]
  frequency: 1.0                 # f0 [Hz]
  frequency_end: 100.0           # f1 [Hz]
  sweep: 2.0                     # T [s]
estimator: {kind: "true"}
simulation:
  duration: 2.0                  # [s]
  sample_time: 1.0e-4            # the record's 10 kHz
  integrator: rk4
  substeps: 40                   # h = 2.5 µs (a finer step than the fit's replay)
output:
  every: 1
metrics:
  steady_after: 0.0
