"""An open-loop force drive: u(t) = w(t), a prescribed force [N] (docs/model.md §11).

w is a profile (frictionlab.model.controllers.profile): a piecewise-linear table (ramps, holds,
steps) plus a sine or a chirp, sampled at t_k and held over the sample like every controller's
output. The measurement plays no part. The presliding and break-away experiments of Canudas de
Wit et al. (1995) are force drives (configs/lugre-1995/).
"""

from typing import Literal

import numpy as np
from numba import njit

from frictionlab.model.component import Controller, Signal
from frictionlab.model.controllers.profile import Profile, evaluate
from frictionlab.model.registry import CONTROLLERS


def drive_signals(what: str) -> tuple[Signal, ...]:
    """A drive's record: no compensation (F̂ = ẑ = 0, no weights), as the `pd` controller's."""
    return (
        Signal("friction_estimate", "N", f"F̂, the compensated friction ({what}: 0)"),
        Signal("bristle_estimate", "m", f"ẑ, the estimated bristle deflection ({what}: 0)"),
        Signal("weights", "1/m", f"k̂, the adapted fuzzy weights ({what}: none)", 0, "basis"),
    )


@CONTROLLERS.register
class ForceDrive(Controller, Profile):
    summary = "open loop: a prescribed force u(t), a table of ramps and steps plus a sine/chirp"

    kind: Literal["force-drive"] = "force-drive"

    def parameters(self, scenario) -> np.ndarray:
        return self.vector(scenario.simulation.duration)

    def signals(self):
        return drive_signals("a force drive")


@njit(cache=True)
def update(p, s, t, yd, yd1, yd2, ym, vhat, ts, out):
    out[0] = 0.0
    out[1] = 0.0
    return evaluate(p, 0, t)
