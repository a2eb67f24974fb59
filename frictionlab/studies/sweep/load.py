"""A sweep file read back (`load_sweep`): a pandas table, per-point aggregates, an xarray Dataset.

sweep = frictionlab.load_sweep("runs/sweep-paper.h5")
sweep.table            # one row per finished run: axes…, seed, status, diverged_at,
                       # metrics…, wall_time, results, point, samples (index: row)
sweep.aggregates       # one row per point: axes…, runs, diverged, status, <m>.mean, <m>.std
sweep.to_xarray()      # one dimension per axis (and seed), data variables per metric
sweep.point_scenario(row)   # the validated scenario of a row, to re-run it
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from frictionlab.base.errors import UserError
from frictionlab.base.extras import require
from frictionlab.scenario.loading import load_yaml, parse_yaml, set_path, validate
from frictionlab.scenario.variants import parse_variant
from frictionlab.studies.sweep.grid import ESTIMATOR, Axis
from frictionlab.studies.sweep.plan import apply
from frictionlab.studies.sweep.store import read

if TYPE_CHECKING:
    from frictionlab.scenario.model import Scenario

DATA = ("status", "diverged_at", "wall_time")
NOT_METRICS = {"row", "point", "seed", "status", "diverged_at", "samples", "wall_time", "results"}


@dataclass(frozen=True)
class SweepAxis:
    """A grid axis as the file keeps it: dotted `path`, `values` (numbers or text labels),
    `scale` ("list", "lin" or "log") and the option as typed (`spec`)."""

    path: str
    values: tuple
    scale: str
    spec: str = ""
    perturbs: tuple[str, ...] = ()  # the perturb axis (--perturb): the paths it multiplies


@dataclass
class Sweep:
    """A sweep file's contents (see the module docstring)."""

    path: Path
    attrs: dict[str, Any]
    axes: list[SweepAxis]
    zip: bool
    seeds: int
    table: Any  # pandas.DataFrame
    aggregates: Any  # pandas.DataFrame
    metrics: list[str] = field(default_factory=list)

    @property
    def scenario_text(self) -> str:
        """The base scenario (resolved YAML) every point starts from."""
        return str(self.attrs["scenario"])

    @property
    def rows_planned(self) -> int:
        return int(self.attrs["rows_planned"])

    @property
    def rows_done(self) -> int:
        return len(self.table)

    @property
    def complete(self) -> bool:
        return self.rows_done == self.rows_planned

    def point_scenario(self, row: int) -> Scenario:
        """The validated scenario of the run `row` (an index of `table`): the base with the
        row's values set as `--set` would, and its seed."""
        record = self.table.loc[row]
        data, _ = parse_yaml(self.scenario_text, f"{self.path}:scenario")  # bounded, no aliases
        for axis in self.axes:
            stored = axis.values[int(_positions(axis, np.asarray([record[axis.path]]))[0])]
            apply(data, _axis(axis), _value(axis, stored))
        if not _missing(record["seed"]):
            set_path(data, ("noise", "seed"), int(record["seed"]), "seed")
        return validate(data, f"{self.path}: row {row}")

    def to_xarray(self) -> Any:
        """An xarray Dataset: one dimension per axis, named by its dotted path (with --zip, one
        dimension `point` along which every axis is a coordinate), and `seed` when the runs have
        several seeds; data variables: each metric, status, diverged_at, wall_time (NaN and ""
        where a run has not finished). A noise-free point, run once, fills every seed: its runs
        with any seed would be identical."""
        xr = require("xarray", "xarray")

        t = self.table
        seeded = self.seeds > 1 and t["seed"].notna().any()
        seeds = sorted(int(s) for s in t["seed"].dropna().unique()) if seeded else []
        if self.zip:
            dims, shape = ["point"], [int(self.attrs["points"])]
            coords: dict[str, Any] = {a.path: ("point", np.asarray(a.values)) for a in self.axes}
            where = [t["point"].to_numpy()]
        else:
            dims = [a.path for a in self.axes]
            shape = [len(a.values) for a in self.axes]
            coords = {a.path: np.asarray(a.values) for a in self.axes}
            where = [_positions(a, t[a.path].to_numpy()) for a in self.axes]
        if seeded:
            dims, shape = [*dims, "seed"], [*shape, len(seeds)]
            coords["seed"] = np.asarray(seeds)
        variables = {}
        for name in (*self.metrics, *DATA):
            text = name == "status"
            out = np.full(shape, "" if text else np.nan, dtype=object if text else float)
            values = t[name].to_numpy()
            if seeded:
                rank = {s: i for i, s in enumerate(seeds)}
                for k, seed in enumerate(t["seed"]):
                    index = tuple(w[k] for w in where)
                    if _missing(seed):
                        out[index] = values[k]  # noise-free: the same at every seed
                    else:
                        out[(*index, rank[int(seed)])] = values[k]
            else:
                out[tuple(where)] = values
            variables[name] = (dims, out.astype(str) if text else out)
        attrs = {"scenario": self.scenario_text, "grid": str(self.attrs["grid"])}
        return xr.Dataset(variables, coords=coords, attrs=attrs)


def _missing(x: Any) -> bool:
    import pandas as pd  # deferred: 0.35 s, only where a sweep is read

    return bool(pd.isna(x))


def _positions(axis: SweepAxis, column: np.ndarray) -> np.ndarray:
    index = {v: i for i, v in enumerate(axis.values)}
    return np.array([index[v] for v in column], dtype=np.int64)


def _axis(axis: SweepAxis) -> Axis:
    return Axis(axis.path, (), axis.scale, axis.spec, f"--grid {axis.spec}", axis.perturbs)


def _value(axis: SweepAxis, value: Any) -> Any:
    """A stored value as the plan had it: a Variant for the estimator axis, YAML for text."""
    if axis.path == ESTIMATOR:
        return parse_variant(str(value))
    if isinstance(value, str):
        return load_yaml(value, axis.spec)
    return value.item() if isinstance(value, np.generic) else value


def load_sweep(path: str | Path) -> Sweep:
    """Read the sweep file at `path` (docs/sweep.md); a file that is not one is a UserError."""
    import pandas as pd  # deferred: 0.35 s, only where a sweep is read

    data = read(path)  # every value checked (frictionlab.studies.sweep.store)
    attrs, grid = data["attrs"], data["grid"]
    axes = [
        SweepAxis(
            a["path"],
            tuple(a["values"]),
            a["scale"],
            a.get("spec", ""),
            tuple(a.get("perturbs", ())),
        )
        for a in grid["axes"]
    ]
    rows = data["rows"]
    metrics = [k for k in rows if k not in NOT_METRICS and k not in {a.path for a in axes}]
    columns: dict[str, Any] = {a.path: rows[a.path] for a in axes}
    seed = rows["seed"]
    columns["seed"] = pd.array([None if s < 0 else int(s) for s in seed], dtype="Int64")
    for name in ("status", "diverged_at", *metrics, "wall_time", "results", "point", "samples"):
        columns[name] = rows[name]
    table = pd.DataFrame(columns, index=pd.Index(rows["row"], name="row"))
    agg = data["aggregates"]
    aggregates = pd.DataFrame(
        {k: v for k, v in agg.items() if k != "point"}, index=pd.Index(agg["point"], name="point")
    )
    return Sweep(
        Path(path), attrs, axes, bool(grid["zip"]), int(grid["seeds"]), table, aggregates, metrics
    )


def matching_rows(sweep: Sweep, condition: str) -> set[int]:
    """The rows (table index) of `sweep` whose axis value is that of `condition` (`--where
    PATH=VALUE`: an axis or `seed`; numbers compared as numbers, estimators by their label). A
    condition that names no axis, or a value the axis does not have, is one UserError."""
    path, eq, text = condition.partition("=")
    path, text = path.strip(), text.strip()
    where = f"--where {condition}"
    if not eq or not path or not text:
        raise UserError(f"{where}: expected PATH=VALUE, e.g. estimator.gamma=1000")
    t = sweep.table
    names = [a.path for a in sweep.axes]
    if path == "seed":
        try:
            seed = int(text)
        except ValueError:
            raise UserError(f"{where}: a seed is a whole number") from None
        return set(t.index[t["seed"] == seed])
    if path not in names:
        raise UserError(f"{where}: {path} is not an axis of this sweep ({', '.join(names)}, seed)")
    axis = next(a for a in sweep.axes if a.path == path)
    if path == ESTIMATOR:
        wanted: object = parse_variant(text).label
    elif all(isinstance(v, (int, float)) for v in axis.values):
        try:
            wanted = float(load_yaml(text, where))
        except (TypeError, ValueError):
            raise UserError(f"{where}: {path} takes numbers") from None
    else:
        wanted = text
    found = [
        v
        for v in axis.values
        if v == wanted
        or (isinstance(v, float) and isinstance(wanted, float) and math.isclose(v, wanted))
    ]
    if not found:
        shown = ", ".join(str(v) for v in axis.values[:12])
        raise UserError(f"{where}: not a value of {path} ({shown})")
    return set(t.index[t[path] == found[0]])
