"""The scenario: every input of a run, as pydantic models (docs/scenario.md).

Unknown keys are errors; every number has its unit and bounds. The `reference`, `controller` and
`estimator` sections are chosen by `kind` from their registries, and the `sensor`, `actuator` and
`disturbance` chains are mappings of stages from theirs (frictionlab.scenario.chains), so a newly
registered block is a valid section with no edit here.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import Field, field_validator, model_validator
from pydantic_core import core_schema

from frictionlab.base.errors import UserError
from frictionlab.base.formatting import clip
from frictionlab.model import (  # noqa: F401  (registries)
    actuators,
    controllers,
    disturbances,
    estimators,
    friction,
    integrators,
    record,
    references,
    sensors,
)
from frictionlab.model.component import (
    Component,
    Controller,
    Estimator,
    Friction,
    Reference,
    Section,
)
from frictionlab.model.record import Layout
from frictionlab.model.registry import (
    ACTUATORS,
    CONTROLLERS,
    ESTIMATORS,
    FRICTIONS,
    INTEGRATORS,
    LOADS,
    REFERENCES,
    SENSORS,
    Registry,
)
from frictionlab.scenario.chains import Chain, StagesOf


class KindOf:
    """The type of a section chosen from `registry` by its `kind` key (the `default` kind when
    it has none): `estimator: Annotated[Estimator, KindOf(ESTIMATORS, "adaptive")]`. A newly
    registered block is a valid section with no edit here."""

    def __init__(self, registry: Registry, default: str):
        self.registry, self.default = registry, default

    def model_for(self, data: Any) -> type[Component] | None:
        """The model of the section `data`, or None when its kind is not registered."""
        kind = data.get("kind", self.default) if isinstance(data, dict) else self.default
        kind = "true" if kind is True else kind
        return self.registry.get(kind) if kind in self.registry else None

    def validate(self, value: Any) -> Component:
        if isinstance(value, Component):
            return value
        if not isinstance(value, dict):
            raise ValueError(f"expected a mapping with a 'kind' key (got {clip(repr(value))})")
        kind = value.get("kind", self.default)
        if kind is True:  # YAML reads an unquoted `true` as a boolean; the only key it can mean
            kind = "true"
            value = {**value, "kind": kind}
        try:
            model = self.registry.get(kind)
        except UserError as err:
            raise ValueError(f"kind: {err}") from None
        return model.model_validate(value)

    def __get_pydantic_core_schema__(self, source: Any, handler: Any) -> core_schema.CoreSchema:
        return core_schema.no_info_plain_validator_function(self.validate)

    def __get_pydantic_json_schema__(self, schema: Any, handler: Any) -> dict[str, Any]:
        """The registered kinds (plugins included) when the schema is made, discriminated on
        `kind`: `if` the section names a kind (or names none: the default's), `then` it is that
        kind's section. An editor then reports the bad key of the kind written ("'gamma' is not
        allowed"), not "not valid under any of the given schemas" of a plain union."""
        kinds = sorted(self.registry)
        branches = []
        for kind, model in sorted(self.registry.items()):
            named: dict[str, Any] = {"properties": {"kind": {"const": kind}}, "required": ["kind"]}
            if kind == self.default:  # the default also when no kind is written
                named = {"anyOf": [named, {"not": {"required": ["kind"]}}]}
            branches.append({"if": named, "then": handler(model.__pydantic_core_schema__)})
        return {"type": "object", "properties": {"kind": {"enum": kinds}}, "allOf": branches}


class PlantInitial(Section):
    position: float = Field(0.0, description="y(0) [m]")
    velocity: float = Field(0.2, description="y'(0) [m/s]")
    bristle: float = Field(
        1.0, description="z(0) [m], the friction model's initial deflection (docs/model.md §10)"
    )


class Plant(Section):
    """A mass on a friction contact (paper eq. 12), LuGre unless `friction.kind` says otherwise."""

    mass: float = Field(10.0, gt=0, description="M [kg]")
    friction: Annotated[Friction, KindOf(FRICTIONS, "lugre")] = Field(
        default_factory=lambda: FRICTIONS.get("lugre")()
    )
    initial: PlantInitial = PlantInitial()


class Noise(Section):
    """Additive white Gaussian noise n_k, i.i.d. N(0, σ²) per sample (docs/simulation.md step 2):
    on the measured position (`on: measurement`, the paper's reading) or on the reference the
    controller is given (`on: reference`: y_d + n_k, its derivatives left exact). σ is `std`, or
    `density`/√Ts: a density [m √s] keeps the noise's power spectral density (σ² Ts) when the
    sample time changes, where a std keeps the per-sample variance."""

    std: float = Field(0.0, ge=0, description="noise standard deviation per sample [m]")
    density: float | None = Field(
        None, ge=0, description="noise density σ·√Ts [m √s] (= m/√Hz); instead of std"
    )
    seed: int = Field(1, ge=0, description="seed of numpy's PCG64 generator")
    on: Literal["measurement", "reference"] = Field(
        "measurement", description="what the noise is added to: y_m, or the controller's y_d"
    )

    @model_validator(mode="after")
    def _std_or_density(self):
        if self.density is not None and self.std != 0.0:
            raise ValueError(f"density: give noise.std ({self.std:g} m) or noise.density, not both")
        return self

    def std_at(self, sample_time: float) -> float:
        """σ [m] per sample at the sample time Ts [s]: std, or density/√Ts."""
        return self.std if self.density is None else self.density / math.sqrt(sample_time)

    @property
    def active(self) -> bool:
        """Whether there is noise (and so its seed matters)."""
        return self.std > 0.0 or bool(self.density)


# Sizes a run may have: beyond them a typo (a duration in ms, a sample time in s) would run or
# write for hours before anything is said. Memory is not what limits them: a run's results file
# is written block by block (frictionlab.loop.simulate.stream), and the in-memory `simulate` checks
# its own limit (simulate.MAX_MEMORY_RECORD).
MAX_SAMPLES = 100_000_000  # N = duration / Ts: 28 h at 1 kHz
MAX_PLANT_STEPS = 1_000_000_000  # N × substeps: minutes of loop
MAX_RECORD_BYTES = 64 * 2**30  # the recorded signals before compression: rows × columns × 8 B


def sample_ratio(duration: float, sample_time: float) -> float:
    """duration / sample_time, the number of samples before rounding; a ValueError ("duration: …")
    beyond MAX_SAMPLES (also where the quotient overflows to inf)."""
    ratio = duration / sample_time
    if not ratio < MAX_SAMPLES + 0.5:
        raise ValueError(
            f"duration: {duration:g} s at sample_time {sample_time:g} s is {ratio:.3g} "
            f"samples, more than {MAX_SAMPLES:,}; check the units"
        )
    return ratio


def _registered_integrators(schema: dict[str, Any]) -> None:
    schema["enum"] = sorted(INTEGRATORS)  # the JSON Schema lists the keys known when it is made


class Simulation(Section):
    duration: float = Field(300.0, gt=0, le=1e9, description="horizon [s]")
    sample_time: float = Field(0.001, gt=0, description="controller sample time Ts [s]")
    integrator: str = Field(
        "rk4",
        description="plant integrator (registry key)",
        json_schema_extra=_registered_integrators,
    )
    substeps: int = Field(1, ge=1, le=10_000, description="plant steps per sample")
    plant_step: float | None = Field(
        None,
        gt=0,
        description="the plant's largest integration step h [s], instead of substeps: "
        "substeps = ceil(Ts / plant_step), held when sample_time changes",
    )
    divergence_limit: float = Field(1.0e6, gt=0, description="|y| beyond this stops the run [m]")

    @field_validator("integrator")
    @classmethod
    def _registered(cls, key):
        if key not in INTEGRATORS:
            raise ValueError(INTEGRATORS.unknown_message(key))
        return key

    @model_validator(mode="after")
    def _samples_in_range(self):
        ratio = sample_ratio(self.duration, self.sample_time)
        if round(ratio) < 1:
            raise ValueError(f"duration: must be at least one sample_time ({self.sample_time} s)")
        if self.plant_step is not None and self.substeps != 1:
            raise ValueError(
                f"plant_step: give simulation.substeps ({self.substeps}) or "
                "simulation.plant_step, not both"
            )
        if self.plant_step is not None and self.sample_time / self.plant_step > 10_000.5:
            raise ValueError(
                f"plant_step: {self.plant_step:g} s is more than 10,000 steps per sample_time "
                f"{self.sample_time:g} s"
            )
        if round(ratio) * self.steps_per_sample > MAX_PLANT_STEPS:
            raise ValueError(
                f"substeps: {round(ratio):,} samples × {self.steps_per_sample} substeps is more "
                f"than {MAX_PLANT_STEPS:,} plant steps"
            )
        return self

    @property
    def samples(self) -> int:
        """N = round(duration / Ts)."""
        return round(self.duration / self.sample_time)

    @property
    def steps_per_sample(self) -> int:
        """The plant's steps per sample: `substeps`, or ⌈Ts / plant_step⌉ (a ratio within 1e-9 of
        a whole number is that number), so that h = Ts / steps ≤ plant_step."""
        if self.plant_step is None:
            return self.substeps
        ratio = self.sample_time / self.plant_step
        return max(1, math.ceil(ratio * (1.0 - 1e-9)))


class Output(Section):
    every: int = Field(
        10, ge=1, le=MAX_SAMPLES, description="keep every n-th sample in the results file"
    )


class Metrics(Section):
    steady_after: float = Field(100.0, ge=0, description="start of the rms_error_steady window [s]")


class Scenario(Section):
    """A whole run: plant, reference, controller, estimator, noise, the sensor, actuator and
    disturbance chains, simulation, output, metrics."""

    name: str = Field(
        "scenario", pattern=r"^[A-Za-z0-9][A-Za-z0-9._-]*$", description="names the output file"
    )
    description: str = ""
    plant: Plant = Plant()
    reference: Annotated[Reference, KindOf(REFERENCES, "sine")] = Field(
        default_factory=lambda: REFERENCES.get("sine")()
    )
    controller: Annotated[Controller, KindOf(CONTROLLERS, "adaptive-lugre")] = Field(
        default_factory=lambda: CONTROLLERS.get("adaptive-lugre")()
    )
    estimator: Annotated[Estimator, KindOf(ESTIMATORS, "adaptive")] = Field(
        default_factory=lambda: ESTIMATORS.get("adaptive")()
    )
    noise: Noise = Noise()
    sensor: Annotated[Chain, StagesOf(SENSORS, "sensor")] = Field(
        default_factory=lambda: Chain("sensor")
    )
    actuator: Annotated[Chain, StagesOf(ACTUATORS, "actuator")] = Field(
        default_factory=lambda: Chain("actuator")
    )
    disturbance: Annotated[Chain, StagesOf(LOADS, "disturbance")] = Field(
        default_factory=lambda: Chain("disturbance")
    )
    simulation: Simulation = Simulation()
    output: Output = Output()
    metrics: Metrics = Metrics()

    def layout(self) -> Layout:
        """The columns a run of this scenario records (frictionlab.model.record): the rig's
        signals only for the chains it has (`applied_force` with an actuator, `load_force` with
        a disturbance), so that a scenario without them records what it always did."""
        rig = tuple(s for family, s in record.RIG_SIGNALS.items() if getattr(self, family))
        return record.layout(self.estimator.internals(), self.controller.signals(), rig)

    def chains(self) -> dict[str, Chain]:
        """The chain sections by family, in the loop's order."""
        return {"sensor": self.sensor, "actuator": self.actuator, "disturbance": self.disturbance}

    def measurement_std(self) -> float:
        """σ of the measured position's noise per sample [m] (noise.std or density/√Ts; 0 when
        the noise is on the reference)."""
        if self.noise.on != "measurement":
            return 0.0
        return self.noise.std_at(self.simulation.sample_time)

    def measurement_variance(self) -> float:
        """The variance of y_m − y as additive white noise would have it [m²]: σ² of the noise
        plus what the sensor's stages add (a quantiser's q²/12); what an estimator that needs a
        noise level is told."""
        return self.measurement_std() ** 2 + sum(s.variance() for s in self.sensor)

    @model_validator(mode="after")
    def _blocks_fit_the_run(self):
        """Each block's own check against the whole scenario (a table that covers the run)."""
        blocks = [self.plant.friction, self.reference, self.estimator, self.controller]
        blocks += [s for chain in self.chains().values() for s in chain]
        for block in blocks:
            problem = block.check(self)
            if problem:
                raise ValueError(problem)
        return self

    @model_validator(mode="after")
    def _signals_are_named(self):
        """The channels a block records (a plugin's too) are names the results file, the open-loop
        estimate file and the viewer can all hold: distinct identifiers, one column or more (a
        controller's may have none); a second axis is an identifier that no signal has."""
        for section, block, signals, taken, least in (
            ("estimator", self.estimator, self.estimator.internals(), record.ESTIMATOR_RESERVED, 1),
            ("controller", self.controller, self.controller.signals(), record.RUN_NAMES, 0),
        ):
            seen = set(taken)
            for signal in signals:
                problem = record.naming_problem(signal, seen, least)
                if problem is None and signal.two_dimensional:
                    problem = record.axis_problem(signal, signals, taken)
                if problem:
                    raise ValueError(
                        f"{section}.kind: {block.kind!r} records a signal {signal.name!r} that "
                        f"{problem} ({block.module_name()}); fix the block"
                    )
                seen.add(signal.name)
        return self

    @model_validator(mode="after")
    def _record_fits(self):
        columns = self.layout().width
        rows = -(-self.simulation.samples // self.output.every)
        if rows * columns * 8 > MAX_RECORD_BYTES:
            every = -(-self.simulation.samples * columns * 8 // MAX_RECORD_BYTES)
            raise ValueError(
                f"output.every: {rows:,} rows × {columns} columns would record "
                f"{rows * columns * 8 / 2**30:.1f} GiB (at most "
                f"{MAX_RECORD_BYTES / 2**30:.0f} GiB before compression); keep fewer rows "
                f"(output.every >= {every})"
            )
        return self

    def to_dict(self) -> dict:
        """The resolved scenario as plain data (every default filled in)."""
        return self.model_dump(mode="json")
