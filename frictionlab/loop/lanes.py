"""Which points of a sweep may run together, as the lanes of one batch (frictionlab.loop.batched).

The points of a batch run in lock-step through one generated kernel, so they share its blocks and
every value the kernel holds once for all lanes: the sample time, the divergence limit,
steady_after, the plant (its friction model and parameters), its initial state, the reference and
the noise sequence (one seed, one std). They may differ in their estimator's, controller's and
chain stages' parameters and initial states (each lane has its own) and in their durations (a lane
stops at its last sample). Their blocks with array state — estimators, controllers, the stages of
the chains — must have lane forms (frictionlab.model.component, "Lane forms"); references,
integrators, the friction models and the plant are pure functions of a state tuple and run per
lane as they are. A velocity drive (the contact moved kinematically) runs alone. `batch_key` is
equal for the points of one batch, and None for a point that runs alone (`unbatched` says why).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

import numpy as np
from numba.core import config

from frictionlab.loop.kernel import Blocks
from frictionlab.loop.simulate import kernel_key
from frictionlab.model.plant import initial_state, parameter_vector
from frictionlab.scenario.model import Scenario

# the families whose blocks must have lane forms: those with array state
LANE_FAMILIES = ("estimator", "controller")


@dataclass(frozen=True)
class Lanes:
    """What selects a batched kernel: the scalar kernel's blocks, the sizes each block's lane
    forms loop over (per block: (name, value) pairs), the plant's steps per sample and the
    controller state's length (each loop's trip count fixed, so that the lanes' loop vectorises)."""

    blocks: Blocks
    sizes: tuple[tuple[str, tuple[tuple[str, int], ...]], ...]
    substeps: int
    controller_state: int


def lane_problem(block) -> str | None:
    """What the block lacks for a batch, or None: each of its family's lane functions, compiled
    by numba, with the contract's arguments (frictionlab.model.component)."""
    module = importlib.import_module(block.module_name())
    for name, params in block.lane_functions.items():
        function = getattr(module, name, None)
        python = getattr(function, "py_func", None)
        if python is None or python.__code__.co_argcount != len(params):
            return f"{block.kind_key} has no lane form ({block.module_name()}.{name})"
    return None


def unbatched(scenario: Scenario) -> str | None:
    """Why the scenario's points cannot run in a batch (one line), or None."""
    if getattr(
        config, "USING_SVML", False
    ):  # numba would vectorise the library's functions with SVML's
        return "numba uses Intel's SVML here, whose functions round otherwise than the C library's"
    if scenario.controller.plant_input != "force":  # the lanes' plant is the force balance
        return f"{scenario.controller.kind_key} drives the contact's velocity"
    blocks = [getattr(scenario, family) for family in LANE_FAMILIES]
    blocks += [stage for chain in scenario.chains().values() for stage in chain]
    for block in blocks:
        # a configured block may be a variant its lane functions do not compute
        problem = block.lanes_unsupported() or lane_problem(block)
        if problem is not None:
            return problem
    return None


def lanes_key(scenario: Scenario) -> Lanes:
    """The batched kernel for the scenario's blocks (see `Lanes`)."""
    blocks = [(f, getattr(scenario, f)) for f in LANE_FAMILIES]
    for family, chain in scenario.chains().items():
        blocks += [(f"{family}_{j}", stage) for j, stage in enumerate(chain)]
    sizes = tuple(
        (name, tuple(sorted(block.lane_sizes(scenario).items()))) for name, block in blocks
    )
    return Lanes(
        kernel_key(scenario),
        sizes,
        scenario.simulation.steps_per_sample,
        len(scenario.controller.initial_state(scenario)),
    )


def batch_key(scenario: Scenario) -> tuple | None:
    """What the points of one batch share (see the module docstring): equal keys, one batch;
    None when the scenario cannot run in a batch (`unbatched`)."""
    if unbatched(scenario) is not None:
        return None
    sim, noise = scenario.simulation, scenario.noise
    std = noise.std_at(sim.sample_time)
    return (
        lanes_key(scenario),
        sim.sample_time,
        sim.divergence_limit,
        scenario.metrics.steady_after,
        parameter_vector(scenario.plant).tobytes(),
        np.asarray(scenario.reference.parameters(scenario), dtype=np.float64).tobytes(),
        initial_state(scenario.plant).tobytes(),
        (std, noise.seed if std else None),
    )
