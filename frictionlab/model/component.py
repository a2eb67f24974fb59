"""Base classes of the pluggable blocks and the contracts of their compiled functions.

Each block is a pydantic model (its scenario section, validated at the edge) whose module also holds
the block's compiled functions. The kernel generator imports those functions by name from
`kernel_module` (default: the module that defines the class), so the loop calls them directly and
numba can inline them. The contracts, all in SI units, with `p` the block's float64 parameter vector
and `s` its float64 state vector (mutated in place):

- reference:  ``evaluate(p, t) -> (y_d, y_d', y_d'')``
- estimator:  ``init(p, s, y_m0)`` once, before the first sample;
              ``update(p, s, y_m, v, Ts, out) -> v̂``: the estimate at t_k from the state at t_k, then
              the state advanced to t_k + Ts; `out` receives `internals` at t_k. `v` is the plant's
              true velocity, for oracles only.
- controller: ``update(p, s, t, y_d, y_d', y_d'', y_m, v̂, Ts, out) -> u``: the force at t_k, then the
              state advanced; `out` receives `signals` at t_k, `out[0]` being F̂.
- friction:   ``rates(p, v, u, s) -> ds``: s', the rates of the model's states s at the sliding
              velocity v [m/s] under the force u [N] (what acts on the mass besides friction; only a
              stick model reads it); ``force(p, v, u, s, ds) -> F`` [N], ds being `rates`' result;
              ``update(p, u, x) -> x`` after every plant step, on the plant state x = (y, v, s…):
              the discrete part of a hybrid model (stick/slip modes), else x itself;
              ``deflection(p, s) -> z`` [m], what the record's `bristle` holds (docs/model.md §10).
              `p` is the plant's vector [M, …]; s, ds and x are tuples (frictionlab.model.vectors).
- integrator: ``advance(p_plant, x, u, h, n) -> x``: n steps of length h / n from the plant state
              x = (y, v, s…), u held. Its source is written into the generated loop module, where
              `derivatives` (frictionlab.model.plant) and `friction_update` are the scenario's
              friction model's: it may call only those, frictionlab.model.vectors' functions,
              `advance_from` and `range` (checked when it is registered).
              ``advance_from(p_plant, x, u, h, n, r) -> x``: the same steps from the rates
              r = derivatives(p_plant, u, x)[0] at x, which the loop has computed for the
              sample's friction force, so that the first step does not evaluate them again;
              `advance` is then ``advance_from(p, x, u, h, n, derivatives(p, u, x)[0])``.
- stage of a chain (sensor, actuator, load): ``init(p, s, x0)`` once, at k = 0, with the chain's
              value x0 where the stage stands; ``apply(p, s, t, x) -> x``: the chain's value after the
              stage at t_k, the state advanced. A chain runs its stages in their `position` order.

Lane forms (optional, `lane_functions`): the batched kernel (frictionlab.loop.batched) runs the
points of a sweep that differ in their estimator's and controller's parameters in lock-step, one
lane each, every quantity an array over the lanes. A block whose state is an array may give its
law for lane i of such a batch, P[j, i] being lane i's parameter j (its `parameters` vector) and
S[j, i] its state:

- estimator:  ``init_lane(P, S, i, y_m0)``; ``update_lane(P, S, i, y_m, v, Ts) -> v̂``
- controller: ``update_lane(P, S, i, t, y_d, y_d', y_d'', y_m, v̂, Ts) -> (u, F̂)``
- stage:      ``init_lane(P, S, i, x0)``; ``apply_lane(P, S, i, t, x) -> x``

with the scalar function's expressions in its order (a lane is then the run of its point alone,
bit for bit: a block's test checks it), no view of P or S, a loop over a size only where the size
is a name of the module that `lane_sizes(scenario)` fixes when the kernel is generated (the
number of fuzzy sets), and `math.exp` for an exponential (the generator binds `math` to the
vectorised exp of frictionlab.loop.libm_exp). They are compiled with numpy's error model, so that
a loop over lanes has no exit: a division by zero would give inf or NaN where the scalar function
raises, so a lane form divides only by what cannot be zero (validated positive parameters, the
fuzzy basis's sum). No outputs: a batch keeps the metrics alone. A block without lane forms runs
its points one by one, as before. References, integrators and the plant are pure functions of
parameters the lanes of a batch share, and are called per lane as they are (compiled likewise).
"""

from __future__ import annotations

import functools
import typing
from typing import TYPE_CHECKING, ClassVar

import numpy as np
from pydantic import BaseModel, ConfigDict, model_validator

from frictionlab.model.record import Signal

if TYPE_CHECKING:
    from frictionlab.scenario.model import Scenario

# Every section of a scenario: unknown keys are errors, values are immutable, and a number is
# finite (a NaN or an infinity in a parameter is a typo or a unit slip, never a physical value).
SECTION = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Section(BaseModel):
    """A part of a scenario (or of a signal spec): the `SECTION` rules, and a number is a number,
    not a YAML boolean (`mass: true` is a typo, never 1 kg)."""

    model_config = SECTION

    @model_validator(mode="before")
    @classmethod
    def _no_booleans_for_numbers(cls, data):
        if isinstance(data, dict):
            for name in number_fields(cls):
                value = data.get(name)
                items = value if isinstance(value, list) else [value]
                if any(isinstance(x, bool) for x in items):
                    raise ValueError(f"{name}: expected a number (got {value!r})")
        return data


@functools.cache
def number_fields(section: type[BaseModel]) -> tuple[str, ...]:
    """The fields of a section class that take numbers (`takes_numbers`), in their order: found
    once per class, as the class does not change (a sweep validates its scenario's sections tens
    of thousands of times)."""
    return tuple(n for n, f in section.model_fields.items() if takes_numbers(f.annotation))


def takes_numbers(annotation) -> bool:
    """Whether a field of this type takes numbers: float, int or a Literal of numbers, alone or in
    an Optional, a union or a list (where pydantic would read a boolean as 1 or 0)."""
    if annotation in (float, int):
        return True
    args = typing.get_args(annotation)
    if typing.get_origin(annotation) is typing.Literal:
        return any(isinstance(a, (int, float)) and not isinstance(a, bool) for a in args)
    return any(takes_numbers(a) for a in args)


class Component(Section):
    """A scenario section that selects and parametrises one compiled block.

    A block declares its key once, `kind: Literal["key"] = "key"`; the registry sets `kind_key`
    from it. `functions` is the contract its module's compiled functions follow (name → the
    arguments), checked when the block is registered (frictionlab.model.registry)."""

    kind_key: ClassVar[str]
    summary: ClassVar[str] = ""
    kernel_module: ClassVar[str | None] = None
    functions: ClassVar[dict[str, tuple[str, ...]]] = {}
    lane_functions: ClassVar[dict[str, tuple[str, ...]]] = {}

    @classmethod
    def module_name(cls) -> str:
        return cls.kernel_module or cls.__module__

    def parameters(self, scenario: Scenario) -> np.ndarray:
        """The float64 parameter vector the compiled functions read."""
        return np.zeros(1)

    def lane_sizes(self, scenario: Scenario) -> dict[str, int]:
        """The sizes the lane functions loop over, by the module-level names they read (fixed
        when a batched kernel is generated: the module's own values are placeholders)."""
        return {}

    def lanes_unsupported(self) -> str | None:
        """Why this block, as configured, has no lane form although its module has lane
        functions (a variant they do not compute), or None: its points then run alone."""
        return None

    def check(self, scenario: Scenario) -> str | None:
        """What is wrong with the block in this scenario as "dotted.path: what" (a table that does
        not cover the run), or None; the scenario's validation asks every block."""
        return None


class Reference(Component):
    """A desired trajectory y_d(t) with analytic first and second derivatives."""

    functions: ClassVar[dict[str, tuple[str, ...]]] = {"evaluate": ("p", "t")}


class Estimator(Component):
    """A causal velocity estimator run at the sample time."""

    functions: ClassVar[dict[str, tuple[str, ...]]] = {
        "init": ("p", "s", "ym0"),
        "update": ("p", "s", "ym", "v", "ts", "out"),
    }
    lane_functions: ClassVar[dict[str, tuple[str, ...]]] = {
        "init_lane": ("P", "S", "i", "ym0"),
        "update_lane": ("P", "S", "i", "ym", "v", "ts"),
    }

    def internals(self) -> tuple[Signal, ...]:
        """Channels recorded under /signals/estimator/."""
        return ()

    def initial_state(self, scenario: Scenario) -> np.ndarray:
        return np.zeros(1)


class Controller(Component):
    """A sampled control law: u_k from the measurement, the velocity estimate and the reference."""

    functions: ClassVar[dict[str, tuple[str, ...]]] = {
        "update": ("p", "s", "t", "yd", "yd1", "yd2", "ym", "vhat", "ts", "out")
    }
    lane_functions: ClassVar[dict[str, tuple[str, ...]]] = {
        "update_lane": ("P", "S", "i", "t", "yd", "yd1", "yd2", "ym", "vhat", "ts")
    }

    # what u_k drives: the force on the mass (every feedback law), or the contact's velocity (a
    # velocity drive: the plant is moved kinematically, docs/model.md §11)
    plant_input: ClassVar[str] = "force"

    def signals(self) -> tuple[Signal, ...]:
        """Channels recorded under /signals/; the first is always friction_estimate (F̂)."""
        raise NotImplementedError

    def initial_state(self, scenario: Scenario) -> np.ndarray:
        return np.zeros(1)


class Integrator(Component):
    """A fixed-step ODE method for the plant over one held-input sample."""

    functions: ClassVar[dict[str, tuple[str, ...]]] = {
        "advance": ("p", "x", "u", "h", "n"),
        "advance_from": ("p", "x", "u", "h", "n", "r"),
    }
    # the only globals `advance` may call: it is compiled in the loop's module, beside the plant's
    # right-hand side of the scenario's friction model (frictionlab.loop.kernel)
    emitted: ClassVar[frozenset[str]] = frozenset(
        {"derivatives", "friction_update", "advance_from", "axpy", "add", "scale", "range"}
    )

    order: ClassVar[int]


class Friction(Component):
    """A friction model of the plant's contact (docs/model.md §1, §10): F from the sliding
    velocity and the model's own states s, a number of them fixed by its parameters.

    The plant's parameter vector is [M, σ0, σ1, σ2, fc, fs, vs, extras…] for every model (the
    LuGre layout of frictionlab.model.lugre; a slot a model has no use for holds 0, or the value
    that keeps the shared g(v) defined), so the Stribeck level g(v) is one function for all."""

    functions: ClassVar[dict[str, tuple[str, ...]]] = {
        "rates": ("p", "v", "u", "s"),
        "force": ("p", "v", "u", "s", "ds"),
        "update": ("p", "u", "x"),
        "deflection": ("p", "s"),
    }
    # reads u, the force on the mass (a stick model): undefined under a velocity drive
    needs_force: ClassVar[bool] = False

    def vector(self, mass: float) -> np.ndarray:
        """The plant's parameter vector [M, σ0, σ1, σ2, fc, fs, vs, extras…] (float64)."""
        raise NotImplementedError

    def initial_state(self, bristle: float) -> np.ndarray:
        """The states s at t = 0 for the initial deflection `bristle` [m] (plant.initial.bristle):
        those whose `deflection` is `bristle`, as far as the model can hold it."""
        raise NotImplementedError

    def steady(self, v) -> np.ndarray:
        """The analytic friction force [N] at a constant sliding velocity v ≠ 0 [m/s]."""
        raise NotImplementedError

    def lugre_equivalent(self) -> dict[str, float | None]:
        """σ0 [N/m], σ1 [N s/m], σ2 [N s/m] of the LuGre model this one stands for, for a
        compensator that assumes LuGre (docs/model.md §10); None where it has none."""
        raise NotImplementedError


class Stage(Component):
    """A stage of a chain: the measurement chain (`sensor`), the actuator, the load. It maps the
    chain's value x at t_k (a position [m] or a force [N]) to its value after the stage, and the
    stages present run in the order of `position` (each family's order is a fact of its physics,
    not of the scenario's text). In a scenario a chain is a mapping of stage keys to their
    sections (`sensor: {quantization: {resolution: 1.0e-5}, delay: 1}`); `shorthand` names the
    key a bare number sets (`delay: 1` for `delay: {samples: 1}`)."""

    functions: ClassVar[dict[str, tuple[str, ...]]] = {
        "init": ("p", "s", "x0"),
        "apply": ("p", "s", "t", "x"),
    }
    lane_functions: ClassVar[dict[str, tuple[str, ...]]] = {
        "init_lane": ("P", "S", "i", "x0"),
        "apply_lane": ("P", "S", "i", "t", "x"),
    }
    position: ClassVar[int] = 0
    shorthand: ClassVar[str | None] = None

    def initial_state(self, scenario: Scenario) -> np.ndarray:
        return np.zeros(1)

    def variance(self) -> float:
        """The variance [unit²] the stage adds to the chain's value as white noise would (a
        quantiser's q²/12); estimators that need a noise level add it to the noise's."""
        return 0.0


class SensorStage(Stage):
    """A stage of the measurement chain: x is the position read so far [m] (docs/simulation.md
    step 2)."""


class ActuatorStage(Stage):
    """A stage between the controller and the plant: x is the force so far [N], the controller's
    u at the first stage (docs/simulation.md step 4a)."""


class Load(Stage):
    """A load force on the plant [N] (a disturbance): `apply` returns x plus its force at t_k; the
    sum of the loads is held over the sample, as u is (docs/simulation.md steps 4b, 6)."""
