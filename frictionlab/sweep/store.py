"""The sweep file (docs/sweep.md): one HDF5 file, rewritten whole as points finish.

    /              attrs: format = "frictionlab-sweep", format_version = 1, frictionlab_version,
                          created, versions, scenario (the base scenario, resolved YAML),
                          scenario_sha256, grid (JSON: axes with path, scale, spec, values;
                          zip; seeds), rows_planned, rows_done, points, command
    /rows/<column> one entry per finished run, in plan order: row, point, one column per axis
                   (named by its dotted path; numbers, or text labels), seed (−1: noise-free),
                   status, diverged_at, every metric, samples, wall_time, results
    /aggregates/…  one entry per point with a finished run: point, the axes, runs, diverged,
                   <metric>.mean and <metric>.std (and diverged_at.mean/std), frictionlab.sweep.aggregate

Each write makes the whole file under a temporary name and renames it (files.write_atomically),
so a SIGKILL at any moment leaves the last complete file: every batch of points that came back
before it. The file is small (~120 B a run: 10,000 runs make about 1.5 MB), so a rewrite is a few
milliseconds.
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from frictionlab.errors import UserError
from frictionlab.events import emit
from frictionlab.hdf5 import reading, text, write_hdf5
from frictionlab.metrics import UNITS
from frictionlab.provenance import stamp
from frictionlab.sweep import aggregate
from frictionlab.sweep.plan import Plan

FORMAT, FORMAT_VERSION = "frictionlab-sweep", 1
WHAT = "sweep file"
log = logging.getLogger(__name__)


def _strings(values) -> np.ndarray:
    return np.array([str(v) for v in values], dtype=object)


class SweepFile:
    """The finished runs of a plan (row → outcome) and the file they are kept in."""

    def __init__(self, path: str | Path, plan: Plan, command: str = ""):
        self.path, self.plan, self.command = Path(path), plan, command
        self.outcomes: dict[int, dict] = {}
        self.resumed = False  # an existing file of this sweep was read

    @classmethod
    def open(cls, path: str | Path, plan: Plan, force: bool, command: str = "") -> SweepFile:
        """The sweep file at `path` for `plan`: its finished runs when it is this plan's (a
        resume), a new one when there is none or with `force`; a file of another scenario or grid
        is refused. Nothing is written yet (`write`)."""
        from frictionlab.files import check_writable

        store = cls(path, plan, command)
        path = Path(path)
        if force or not path.exists():
            check_writable(path, True, WHAT)
            return store
        check_writable(path, True, WHAT)  # the folder is writable; the file we may replace
        done = read_rows(path)
        attrs = done.pop("_attrs")
        if attrs["scenario"] != plan.base_text:
            raise UserError(
                f"{path}: a sweep of another scenario; pass --force to start it over, or give "
                "another --out"
            )
        if json.loads(attrs["grid"]) != json.loads(json.dumps(plan.identity())):
            raise UserError(
                f"{path}: a sweep of other grids or seeds; pass --force to start it over, or give "
                "another --out"
            )
        store.outcomes, store.resumed = done["outcomes"], True
        return store

    def add(self, outcomes: Iterable[dict]) -> None:
        for o in outcomes:
            row = self.plan.rows[o["row"]]
            self.outcomes[o["row"]] = {
                **o,
                "results": str(row.results) if row.results is not None else "",
            }

    def write(self) -> Path:
        """Write the file (atomically; a full disk is one UserError)."""
        path = write_hdf5(self.path, self._write, force=True, what=WHAT)
        emit(log, "file_written", path=str(path), size=path.stat().st_size, kind="sweep")
        return path

    def metric_names(self) -> list[str]:
        names: dict[str, None] = {}
        for o in self.outcomes.values():
            names.update(dict.fromkeys(o["metrics"]))
        return list(names) or list(UNITS)

    def _write(self, f) -> None:
        plan = self.plan
        stamp(f, FORMAT, FORMAT_VERSION)
        base = plan.base_text
        f.attrs.update(
            {
                "scenario": base,
                "scenario_sha256": hashlib.sha256(base.encode()).hexdigest(),
                "grid": json.dumps(plan.identity()),
                "rows_planned": len(plan.rows),
                "rows_done": len(self.outcomes),
                "points": len(plan.combos),
                "command": self.command,
            }
        )
        order = sorted(self.outcomes)
        outs = [self.outcomes[i] for i in order]
        rows = [plan.rows[i] for i in order]
        metrics = self.metric_names()
        group = f.create_group("rows")
        columns: dict[str, np.ndarray] = {
            "row": np.array(order, dtype=np.int64),
            "point": np.array([r.point for r in rows], dtype=np.int64),
        }
        columns.update(self._axis_columns([r.point for r in rows]))
        columns["seed"] = np.array([-1 if r.seed is None else r.seed for r in rows], np.int64)
        columns["status"] = _strings(o["status"] for o in outs)
        columns["diverged_at"] = np.array([o["diverged_at"] for o in outs], dtype=float)
        for m in metrics:
            columns[m] = np.array([o["metrics"].get(m, math.nan) for o in outs], dtype=float)
        columns["samples"] = np.array([o.get("samples", 0) for o in outs], dtype=np.int64)
        columns["wall_time"] = np.array([o["wall_time"] for o in outs], dtype=float)
        columns["results"] = _strings(o["results"] for o in outs)
        _put(group, columns, metrics)
        _put(f.create_group("aggregates"), self._aggregates(order, metrics), metrics)

    def _axis_columns(self, points: list[int]) -> dict[str, np.ndarray]:
        out = {}
        for k, axis in enumerate(self.plan.axes):
            values = [axis.values[self.plan.combos[p][k]] for p in points]
            if axis.numeric:
                out[axis.path] = np.array(values, dtype=float)
            else:
                out[axis.path] = _strings(axis.label(v) for v in values)
        return out

    def _aggregates(self, order: list[int], metrics: list[str]) -> dict[str, np.ndarray]:
        by_point: dict[int, list[dict]] = {}
        for i in order:
            by_point.setdefault(self.plan.rows[i].point, []).append(self.outcomes[i])
        points = sorted(by_point)
        columns: dict[str, np.ndarray] = {"point": np.array(points, dtype=np.int64)}
        columns.update(self._axis_columns(points))
        groups = [by_point[p] for p in points]
        columns["runs"] = np.array([len(g) for g in groups], dtype=np.int64)
        columns["diverged"] = np.array(
            [sum(o["status"] == "diverged" for o in g) for g in groups], dtype=np.int64
        )
        columns["status"] = _strings(aggregate.status(g) for g in groups)
        for m in ("diverged_at", *metrics):
            pairs = [aggregate.stats(g, m) for g in groups]
            columns[f"{m}.mean"] = np.array([p[0] for p in pairs], dtype=float)
            columns[f"{m}.std"] = np.array([p[1] for p in pairs], dtype=float)
        return columns


def _put(group, columns: dict[str, np.ndarray], metrics: list[str]) -> None:
    import h5py

    group.attrs["columns"] = json.dumps(list(columns))  # HDF5 lists names alphabetically
    for name, values in columns.items():
        if values.dtype == object:
            ds = group.create_dataset(name, data=values, dtype=h5py.string_dtype())
        else:
            ds = group.create_dataset(name, data=values)
        unit = UNITS.get(name.split(".")[0] if name.endswith((".mean", ".std")) else name)
        if name.startswith("diverged_at") or name == "wall_time":
            unit = "s"
        if unit:
            ds.attrs["units"] = unit


def _read_group(group) -> dict[str, np.ndarray]:
    names = json.loads(text(group.attrs["columns"]))
    out = {}
    for name in names:
        ds = group[name]
        out[name] = ds.asstr()[()] if ds.dtype.kind == "O" else ds[()]
    return out


def read(path: str | Path) -> dict:
    """The sweep file at `path`: attrs, rows and aggregates as columns (name → array)."""
    with reading(path, FORMAT, FORMAT_VERSION, WHAT) as (f, _version):
        attrs = {k: text(v) if isinstance(v, (bytes, str)) else v for k, v in f.attrs.items()}
        for key in ("scenario", "grid", "rows_planned", "rows_done"):
            if key not in attrs:
                raise UserError(f"{path}: no {key} attribute: a damaged {WHAT}")
        return {
            "attrs": attrs,
            "rows": _read_group(f["rows"]),
            "aggregates": _read_group(f["aggregates"]),
        }


def read_rows(path: str | Path) -> dict:
    """The finished runs of the sweep file at `path` as outcomes (row → dict), and its attrs."""
    data = read(path)
    rows = data["rows"]
    skip = {"row", "point", "seed", "status", "diverged_at", "samples", "wall_time", "results"}
    grid = json.loads(data["attrs"]["grid"])
    skip.update(a["path"] for a in grid["axes"])
    metrics = [k for k in rows if k not in skip]
    outcomes = {}
    for i, row in enumerate(rows["row"]):
        outcomes[int(row)] = {
            "row": int(row),
            "status": str(rows["status"][i]),
            "diverged_at": float(rows["diverged_at"][i]),
            "samples": int(rows["samples"][i]),
            "wall_time": float(rows["wall_time"][i]),
            "metrics": {m: float(rows[m][i]) for m in metrics},
            "results": str(rows["results"][i]),
        }
    return {"_attrs": data["attrs"], "outcomes": outcomes}
