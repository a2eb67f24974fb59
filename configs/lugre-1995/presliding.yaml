# yaml-language-server: $schema=../schema/scenario.schema.json
# Presliding displacement (Canudas de Wit, Olsson, Åström & Lischinsky, IEEE TAC 40(3), 1995): a
# force below break-away moves a unit mass on the LuGre contact by micrometres, like a spring of
# stiffness σ0, and the displacement is hysteretic. The force as that paper's text is read in a
# public reconstruction of it: ramped up to 1.425 N (0.95 fs), held, ramped down to −1.425 N,
# held, ramped up again (the rate, 0.1425 N/s, and the hold times are that reconstruction's
# choice). docs/friction.md: the verdict's criterion; docs/friction-report.md: the step study.
name: lugre-1995-presliding
description: presliding displacement of a unit mass under a force below break-away (LuGre 1995)
plant:
  mass: 1.0                      # M = 1 [kg]
  friction:                      # the 1995 parameter set
    kind: lugre
    sigma0: 1.0e+5               # σ0 [N/m]
    sigma1: 316.22776601683796   # σ1 = √1e5 [N s/m]
    sigma2: 0.4                  # σ2 [N s/m]
    fc: 1.0                      # fc [N]
    fs: 1.5                      # fs [N]
    vs: 0.001                    # vs [m/s]
  initial: {position: 0.0, velocity: 0.0, bristle: 0.0}   # at rest, the bristles relaxed
controller:
  kind: force-drive              # u(t) through the points, linear between them [s, N]
  points: [[0, 0], [10, 1.425], [15, 1.425], [35, -1.425], [40, -1.425], [60, 1.425], [65, 1.425]]
estimator: {kind: "true"}        # not used by a drive
simulation:
  duration: 65.0                 # [s]
  sample_time: 0.001             # the force is held over 1 ms: 0.14 mN steps
  integrator: rk4
  substeps: 10                   # h = 0.1 ms (docs/friction-report.md: the step study)
output:
  every: 1
metrics:
  steady_after: 0.0
