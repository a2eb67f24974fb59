# yaml-language-server: $schema=../schema/scenario.schema.json
# Stick-slip (Canudas de Wit et al. 1995): a unit mass pulled through a spring of 2 N/m whose far
# end moves at 0.1 m/s sticks and slips periodically; above a critical pull velocity it slides
# steadily (docs/friction-report.md measures it). k_s and v_p are the values a public reconstruction of
# that paper uses. The fastest dynamics of the whole suite: sliding at 0.37 m/s the bristle
# relaxes at σ0 |v|/g ≈ 4e4 1/s, so an explicit step must stay below about 5e-5 s.
name: lugre-1995-stick-slip
description: stick-slip of a unit mass pulled through a spring at 0.1 m/s (LuGre 1995)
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
  kind: spring-pull              # u = k_s (v_p t − y)
  stiffness: 2.0                 # k_s [N/m]
  velocity: 0.1                  # v_p [m/s]
estimator: {kind: "true"}
simulation:
  duration: 60.0                 # [s]: about nine stick-slip periods
  sample_time: 1.0e-4            # the spring force is held over 0.1 ms
  integrator: rk4
  substeps: 10                   # h = 10 µs (docs/friction-report.md: the step study)
output:
  every: 10                      # a row per ms
metrics:
  steady_after: 0.0
