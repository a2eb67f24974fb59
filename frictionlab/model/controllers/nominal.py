"""The plant values a controller assumes (docs/model.md §4: M, σ0, σ1, σ2 are known to it), and
its PD gains from a bandwidth and a damping ratio (docs/model.md §4, "Gains for another plant").

A value left out (null) is the plant's: its mass, and the σ0, σ1, σ2 of the LuGre model its
friction model stands for (`Friction.lugre_equivalent`, docs/model.md §10: LuGre's own; the
elasto-plastic model's σ0, σ1, σ2; GMS's total element stiffness Σ k_i, its micro-damping σ1 and
σ2; Dahl's σ0 and σ2; the static models' σ2). Where the plant's model has no such value (σ1 of
Dahl, σ0 and σ1 of the static models) the scenario must give it: `missing` names it.

With the friction compensated, the tracking error obeys M e'' + Kd e' + Kp e = 0 (paper eq. 24's
left side): a second-order system of natural frequency ω = √(Kp/M) and damping ratio
ζ = Kd / (2 √(Kp M)). Choosing ω and ζ for the axis gives

    Kp = M ω²,   Kd = 2 ζ M ω

so that gains scale with the mass: the paper's Kp = Kd = 1 on M = 10 kg is ω = 0.316 rad/s,
ζ = 0.158; the same ω and ζ on a 50 kg axis are Kp = 5, Kd = 5.
"""

import math

from pydantic import Field

from frictionlab.model.component import Section

LUGRE = ("sigma0", "sigma1", "sigma2")


class NominalMass(Section):
    """The mass a controller assumes; omitted: the plant's (no mismatch)."""

    mass: float | None = Field(None, gt=0, description="M [kg]; null: the plant's")


class Nominal(NominalMass):
    """Nominal plant values; each omitted one is the plant's (no mismatch), as the module says."""

    sigma0: float | None = Field(None, gt=0, description="σ0 [N/m]; null: the plant's")
    sigma1: float | None = Field(None, gt=0, description="σ1 [N s/m]; null: the plant's")
    sigma2: float | None = Field(None, ge=0, description="σ2 [N s/m]; null: the plant's")

    def missing(self, plant) -> list[str]:
        """The nominal values left out that the plant's friction model has no value for."""
        equivalent = plant.friction.lugre_equivalent()
        return [k for k in LUGRE if getattr(self, k) is None and equivalent[k] is None]

    def resolve(self, plant) -> tuple[float, float, float, float]:
        """(M, σ0, σ1, σ2) the controller uses."""
        equivalent = plant.friction.lugre_equivalent()
        values = [
            getattr(self, k) if getattr(self, k) is not None else equivalent[k] for k in LUGRE
        ]
        if any(v is None for v in values):
            raise ValueError(f"controller.nominal: give {', '.join(self.missing(plant))}")
        mass = plant.mass if self.mass is None else self.mass
        return (mass, float(values[0]), float(values[1]), float(values[2]))


GAINS_HELP = {
    "bandwidth": "closed-loop bandwidth ω [rad/s] of the error dynamics M e'' + Kd e' + Kp e = 0: "
    "when given, sets Kp = M ω², Kd = 2 ζ M ω (M: the nominal mass) in place of kp and kd; null: "
    "kp and kd as given",
    "damping": "damping ratio ζ of the error dynamics, with bandwidth [1]",
}


DAMPING = 1.0  # ζ by default: critically damped


def check_gains(block) -> None:
    """A damping other than the default takes a bandwidth (which, when given, sets kp and kd: a
    preset's kp and kd are then not used, and `frictionlab validate` says so). By its value, not
    by whether it was written: a resolved scenario, read back, writes every field."""
    if block.bandwidth is None and block.damping != DAMPING:
        raise ValueError("damping needs bandwidth (it sets kd = 2 ζ M ω with it)")


def pd_gains(block, mass: float) -> tuple[float, float]:
    """(Kp [N/m], Kd [N s/m]) of a controller block on a plant of nominal `mass` [kg]."""
    if block.bandwidth is None:
        return block.kp, block.kd
    w = block.bandwidth
    return mass * w * w, 2.0 * block.damping * mass * w


def bandwidth_of(kp: float, kd: float, mass: float) -> tuple[float, float]:
    """(ω [rad/s], ζ) of the error dynamics with gains Kp, Kd on `mass`: the inverse of pd_gains."""
    w = math.sqrt(kp / mass)
    return w, kd / (2.0 * math.sqrt(kp * mass))
