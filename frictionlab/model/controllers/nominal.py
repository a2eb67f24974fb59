"""The plant values a controller assumes (docs/model.md §4: M, σ0, σ1, σ2 are known to it).

A value left out (null) is the plant's: its mass, and the σ0, σ1, σ2 of the LuGre model its
friction model stands for (`Friction.lugre_equivalent`, docs/model.md §10: LuGre's own; the
elasto-plastic model's σ0, σ1, σ2; GMS's total element stiffness Σ k_i, its micro-damping σ1 and
σ2; Dahl's σ0 and σ2; the static models' σ2). Where the plant's model has no such value (σ1 of
Dahl, σ0 and σ1 of the static models) the scenario must give it: `missing` names it.
"""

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
