"""The plan of a sweep: every point and seed, validated before anything runs.

A point is the base scenario with one value of each axis set, exactly as `frictionlab run
BASE --set path=value …` would set it (`config.apply_override`; the estimator axis replaces the
estimator section by the variant's, as `compare` does). A noisy point (noise.std > 0) with
`seeds = N` runs the seeds noise.seed … noise.seed + N − 1; a noise-free point runs once (its
runs for every seed would be identical). One row of the plan is one run: (point, seed).

Every single value is validated against the base first, so that an error names the grid and
the value that caused it; then every combination, for the errors only a combination makes
(fs < fc).
"""

from __future__ import annotations

import functools
from collections.abc import Hashable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from frictionlab.base.errors import UserError
from frictionlab.loop.kernel import Blocks
from frictionlab.loop.lanes import batch_key, unbatched
from frictionlab.loop.simulate import kernel_key
from frictionlab.scenario.loading import (
    apply_override,
    kind_sections,
    scenario_text,
    set_path,
    validate,
)
from frictionlab.scenario.model import Scenario
from frictionlab.scenario.variants import Variant
from frictionlab.studies.sweep.grid import (
    Axis,
    check_axes,
    combinations,
    perturbation,
    yaml_text,
)

MAX_SEEDS = 10_000


@dataclass(frozen=True)
class PlannedRow:
    """One run of the plan: its row number, point number, seed (None: noise-free, run once)
    and results file (None unless the signals are kept)."""

    index: int
    point: int
    seed: int | None
    results: Path | None = None


@dataclass
class Plan:
    """The base scenario, the axes, and every row to run (see the module docstring)."""

    base: Scenario
    axes: list[Axis]
    zip: bool = False
    seeds: int = 1
    combos: list[tuple[int, ...]] = field(default_factory=list)
    rows: list[PlannedRow] = field(default_factory=list)
    kernels: dict[Blocks, Scenario] = field(default_factory=dict)
    batch_keys: list[Hashable | None] = field(default_factory=list)  # per point (loop.lanes)
    unbatched: dict[Blocks, str] = field(default_factory=dict)  # kernel → why not in batches
    _data: dict = field(default_factory=dict, repr=False)

    @property
    def name(self) -> str:
        return self.base.name

    @functools.cached_property
    def base_text(self) -> str:
        """The base scenario as resolved YAML (what the sweep file stores)."""
        return scenario_text(self.base)

    def identity(self) -> dict:
        """What makes two sweeps the same sweep (a sweep file is resumed only by its own)."""
        return {
            "axes": [a.describe() for a in self.axes],
            "zip": self.zip,
            "seeds": self.seeds,
        }

    def values(self, point: int) -> dict[str, Any]:
        """Each axis' value at `point` (path → value; a Variant for the estimator axis)."""
        return {a.path: a.values[i] for a, i in zip(self.axes, self.combos[point])}

    def labels(self, point: int) -> dict[str, str]:
        return {a.path: a.label(a.values[i]) for a, i in zip(self.axes, self.combos[point])}

    def point_data(self, point: int) -> dict:
        """The scenario data of `point` (not validated: the worker validates it)."""
        data = _copy(self._data)
        for axis, i in zip(self.axes, self.combos[point]):
            apply(data, axis, axis.values[i])
        return data

    def row_data(self, row: PlannedRow) -> dict:
        """The scenario data of one run: its point's, with its noise seed."""
        data = self.point_data(row.point)
        if row.seed is not None:
            set_path(data, ("noise", "seed"), row.seed, "--seeds")
        return data

    def scenario(self, row: PlannedRow) -> Scenario:
        return validate(self.row_data(row), f"point {row.point}")

    def batch_key(self, row: PlannedRow) -> Hashable | None:
        """What the rows that may run in one batch of the batched kernel share (its point's
        `batch_key` and its seed), or None for a row that runs alone: its signals are kept, or
        its blocks have no lane forms (frictionlab.loop.batched)."""
        key = self.batch_keys[row.point] if self.batch_keys else None
        if key is None or row.results is not None:
            return None
        return key, row.seed


def _copy(data: Any) -> Any:
    """A deep copy of plain data (dicts, lists, scalars): 10x faster than copy.deepcopy."""
    if isinstance(data, dict):
        return {k: _copy(v) for k, v in data.items()}
    if isinstance(data, list):
        return [_copy(v) for v in data]
    return data


def apply(data: dict, axis: Axis, value: Any) -> None:
    """Set `axis` to `value` in `data`, as `--set path=value` does (an estimator variant
    replaces the section); an error names the grid and the value."""
    if isinstance(value, Variant):
        data["estimator"] = value.section()
        return
    if axis.is_perturbation:  # after the other axes (it is the last): their values × (1 + value)
        for path in axis.perturbs:
            keys = tuple(path.split("."))
            set_path(data, keys, get_path(data, keys) * (1.0 + value), axis.where(value))
        return
    keys = tuple(axis.path.split("."))
    try:
        if keys[0] in _kind_sections() and keys[1:] in ((), ("kind",)):
            # a new kind starts the block from its defaults: --set's own rule, from the text
            apply_override(data, f"{axis.path}={yaml_text(value)}")
        else:  # what --set does with the value it parsed, without parsing it for every point
            set_path(data, keys, _copy(value), axis.where(value))
    except UserError as err:
        assignment, message = f"{axis.path}={yaml_text(value)}", str(err)
        if message.startswith(assignment):  # named by the grid and value, not as an override
            message = axis.where(value) + message[len(assignment) :]
        raise UserError(message) from None


@functools.cache
def _kind_sections() -> frozenset[str]:

    return frozenset(kind_sections())


def get_path(data: dict, keys: tuple[str, ...]) -> Any:
    """The value at `keys` in nested `data` (KeyError where there is none)."""
    for key in keys:
        data = data[key]
    return data


def perturbed_paths(base: dict, axes: Sequence[Axis]) -> list[str]:
    """The grid axes --perturb multiplies: numeric ones whose value in the base scenario is a real
    number (not a count such as substeps, nor a seed, nor a value the base does not have)."""
    out = []
    for axis in axes:
        if axis.is_estimator or axis.is_perturbation or not axis.numeric:
            continue
        try:
            value = get_path(base, tuple(axis.path.split(".")))
        except (KeyError, TypeError):
            continue
        if isinstance(value, float):
            out.append(axis.path)
    return out


def build(
    base: Scenario,
    axes: Sequence[Axis],
    *,
    zip_: bool = False,
    seeds: int = 1,
    keep: str | Path | None = None,
    file_name=None,
    perturb: float | None = None,
) -> Plan:
    """Validate every value and point and lay out the rows; errors before anything runs.

    `keep`: a folder for one results file per run, named by `file_name(plan, row)` (default
    `<name>-<slug of each value>[-seed<N>].h5`). `perturb`: REL of --perturb, the last axis
    (grid.perturbation), over the real-valued grid axes."""
    if perturb is not None:
        axes = [*axes, perturbation(perturb, perturbed_paths(base.to_dict(), axes))]
    if seeds < 1:
        raise UserError(f"--seeds must be >= 1 (got {seeds})")
    if seeds > MAX_SEEDS:
        raise UserError(f"--seeds must be <= {MAX_SEEDS:,} (got {seeds:,})")
    axes = list(axes)
    check_axes(axes, zip_)
    if seeds > 1:
        seeded = next((a for a in axes if a.path in ("noise", "noise.seed")), None)
        if seeded is not None:
            raise UserError(
                f"{seeded.option}: a grid of the noise seed and --seeds {seeds}: give one"
            )
    plan = Plan(base, axes, zip_, seeds, combinations(axes, zip_), _data=base.to_dict())
    for axis in axes:  # each value alone: the error names it
        for value in axis.values:
            data = _copy(plan._data)
            apply(data, axis, value)
            validate(data, axis.where(value))
    rows: list[PlannedRow] = []
    for point in range(len(plan.combos)):
        labels = ", ".join(f"{k}={v}" for k, v in plan.labels(point).items())
        sc = validate(plan.point_data(point), f"--grid point {labels}")
        plan.kernels.setdefault(_kernel(sc), sc)
        plan.batch_keys.append(batch_key(sc))
        if plan.batch_keys[-1] is None and _kernel(sc) not in plan.unbatched:
            plan.unbatched[_kernel(sc)] = unbatched(sc) or ""
        point_seeds: list[int | None] = (
            [sc.noise.seed + i for i in range(seeds)] if sc.noise.active else [None]
        )
        start = len(rows)
        rows.extend(PlannedRow(start + i, point, s) for i, s in enumerate(point_seeds))
    if keep is not None:
        namer = file_name or default_file_name
        rows = [PlannedRow(r.index, r.point, r.seed, Path(keep) / namer(plan, r)) for r in rows]
        names = [r.results for r in rows]
        if len(set(names)) < len(names):  # two values with the same slug: number the files
            rows = [
                PlannedRow(
                    r.index, r.point, r.seed, Path(keep) / f"{plan.name}-row{r.index:05d}.h5"
                )
                for r in rows
            ]
    plan.rows = rows
    return plan


def _kernel(sc: Scenario) -> Blocks:

    return kernel_key(sc)


def default_file_name(plan: Plan, row: PlannedRow) -> str:
    """`<name>-<slug of each value>[-seed<N>].h5` (the seed only with --seeds N > 1)."""
    values = plan.values(row.point)
    slugs = [a.slug(values[a.path]) for a in plan.axes]
    seed = f"-seed{row.seed}" if row.seed is not None and plan.seeds > 1 else ""
    return f"{plan.name}-{'-'.join(slugs)}{seed}.h5"
