"""Velocity estimators: v̂_k from the measured positions y_m,0 … y_m,k (docs/simulation.md step 3).

Continuous-time estimators are discretised by forward Euler at the sample time: the output at t_k
is read from the state at t_k, then the state advances one step using y_m,k. Exceptions, each
documented in its module: discrete filters whose output uses y_m,k (finite-difference,
dirty-derivative, kalman), high-gain, integrated exactly over the held sample, and adaptive with
`discretisation: exact`, integrated exactly over a first-order hold and read after the step
(adaptive_exact, a helper of adaptive, registers no block). docs/estimators.md
lists them all and says how to write one.
"""

from frictionlab.model.registry import ESTIMATORS

ESTIMATORS.add_package(__name__, __path__)  # its modules register their blocks, imported as needed
