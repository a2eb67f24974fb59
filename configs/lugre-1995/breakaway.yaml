# yaml-language-server: $schema=../schema/scenario.schema.json
# Varying break-away force (Canudas de Wit et al. 1995): a force ramped up at a rate γ on a unit
# mass at rest; the friction force at which the mass breaks away (the largest friction force
# before it slides) falls as γ rises. γ = 10 N/s here; the report runs the rates of a public
# reconstruction of that paper's figure, 1 … 50 N/s, and beyond (--set of the second point).
name: lugre-1995-breakaway
description: break-away force under a force ramped at 10 N/s (LuGre 1995, varying break-away)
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
  kind: force-drive              # u = γ t
  points: [[0, 0], [1, 10]]      # [s, N]: γ = 10 N/s (held at 10 N after 1 s)
estimator: {kind: "true"}
simulation:
  duration: 0.5                  # [s]: the mass slides from about 0.13 s on
  sample_time: 1.0e-5            # the force steps 0.1 mN per sample
  integrator: rk4
  substeps: 1                    # h = 10 µs (docs/friction-report.md: the step study)
output:
  every: 1
metrics:
  steady_after: 0.0
