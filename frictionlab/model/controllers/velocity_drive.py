"""An open-loop velocity drive: the contact slides at v(t) = w(t), a prescribed velocity [m/s],
and the friction force is the output (docs/model.md §11).

The drive moves the contact kinematically, as an infinitely stiff velocity-controlled rig with a
force sensor would: over each sample the velocity is held at w(t_k) (v' = 0), the position and
the friction model's states follow it, and the mass plays no part (frictionlab.model.plant
`kinematic`). The record's `control` u_k is then the force the drive applies, F(t_k) = `friction`,
and `velocity` is w(t_k). w is a profile (frictionlab.model.controllers.profile). A force on the
mass has no meaning here: a scenario with an actuator or a load is refused, and so is a friction
model that needs the applied force (karnopp). The frictional-lag experiment of Canudas de Wit et
al. (1995) and the Stribeck part of `frictionlab identify` are velocity drives.
"""

from typing import Literal

import numpy as np
from numba import njit

from frictionlab.model.component import Controller
from frictionlab.model.controllers.force_drive import drive_signals
from frictionlab.model.controllers.profile import Profile, evaluate
from frictionlab.model.registry import CONTROLLERS


@CONTROLLERS.register
class VelocityDrive(Controller, Profile):
    summary = "open loop: the contact moved at a prescribed velocity v(t); friction the output"
    plant_input = "velocity"

    kind: Literal["velocity-drive"] = "velocity-drive"

    def parameters(self, scenario) -> np.ndarray:
        return self.vector(scenario.simulation.duration)

    def signals(self):
        return drive_signals("a velocity drive")

    def check(self, scenario) -> str | None:
        for chain in ("actuator", "disturbance"):
            if getattr(scenario, chain):
                return (
                    f"{chain}: a velocity drive moves the contact kinematically; it has no force "
                    f"for the {chain} to act on (remove it, or drive the force)"
                )
        return None


@njit(cache=True)
def update(p, s, t, yd, yd1, yd2, ym, vhat, ts, out):
    out[0] = 0.0
    out[1] = 0.0
    return evaluate(p, 0, t)
