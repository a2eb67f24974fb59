"""Velocity estimators: v̂_k from the measured positions y_m,0 … y_m,k (simulation.md step 3).

Continuous-time estimators are discretised by forward Euler at the sample time: the output at t_k
is read from the state at t_k, then the state advances one step using y_m,k.
"""

from frictionlab.estimators import adaptive, finite_difference, true  # noqa: F401  (registers them)
