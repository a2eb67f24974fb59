"""The sweep file (docs/sweep.md): one HDF5 file, rewritten whole as points finish.

    /              attrs: format = "frictionlab-sweep", format_version = 1, frictionlab_version,
                          created, versions, scenario (the base scenario, resolved YAML),
                          scenario_sha256, grid (JSON: axes with path, scale, spec, values;
                          zip; seeds), rows_planned, rows_done, points, command, kernel (how
                          the points ran: "scalar", one at a time, or the batched kernel's
                          lanes in lock-step and which exp it called: frictionlab.loop.batched)
    /rows          a table (compound dataset), one record per finished run in plan order: row,
                   point, one column per axis (named by its dotted path; numbers, or text
                   labels), seed (−1: noise-free), status, diverged_at, every metric, samples,
                   wall_time, results; attrs: units (JSON, column → unit)
    /aggregates    a table, one record per point with a finished run: point, the axes, runs,
                   diverged, status, <metric>.mean and <metric>.std (and diverged_at.mean/.std),
                   by the rules of frictionlab.studies.sweep.aggregate

Each write makes the whole file under a temporary name and renames it (files.write_atomically),
so a SIGKILL at any moment leaves the last complete file: every batch of points that came back
before it. Two tables and a few attributes: a rewrite costs a few milliseconds.
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from frictionlab.base.errors import UserError
from frictionlab.loop.metrics import UNITS
from frictionlab.store import claims
from frictionlab.store.contract import Damaged, Node, shown, table
from frictionlab.store.files import check_writable
from frictionlab.store.hdf5 import read_hdf5, write_hdf5
from frictionlab.store.provenance import stamp
from frictionlab.studies.sweep import aggregate
from frictionlab.studies.sweep.grid import MAX_POINTS, PATH
from frictionlab.studies.sweep.plan import MAX_SEEDS, Plan

FORMAT, FORMAT_VERSION = "frictionlab-sweep", 1
WHAT = "sweep file"
log = logging.getLogger(__name__)


STATUS = "S24"  # "ok", "diverged", "pending", "10000/10000 diverged"


def _strings(values) -> np.ndarray:
    """Text as fixed-width UTF-8 bytes (encoded once: a write then only copies)."""
    encoded = [str(v).encode() for v in values]
    return np.array(encoded, dtype=f"S{max((len(e) for e in encoded), default=0) or 1}")


class _Captured:
    """Where `provenance.stamp` writes, to reuse its attributes in every rewrite."""

    def __init__(self) -> None:
        self.attrs: dict = {}


class SweepFile:
    """The finished runs of a plan (row → outcome) and the file they are kept in."""

    def __init__(self, path: str | Path, plan: Plan, command: str = ""):
        self.path, self.plan, self.command = Path(path), plan, command
        self.outcomes: dict[int, dict] = {}
        self.resumed = False  # an existing file of this sweep was read
        self.cols: dict[str, np.ndarray] = {}
        self.metrics: list[str] = []
        self.dirty: set[int] = set()
        self.fixed: dict[str, str] = {}
        self.stamp = _Captured()
        self.kernel = ""  # how the last run of the engine ran the points (engine.execute)
        self.extended: int | None = None  # runs kept from a file of a smaller grid (`_extend`)
        self.rerun = 0  # of its runs, those run again (their kept files' names changed)

    @classmethod
    def open(cls, path: str | Path, plan: Plan, force: bool, command: str = "") -> SweepFile:
        """The sweep file at `path` for `plan`: its finished runs when it is this plan's (a
        resume), a new one when there is none or with `force`; a file of another scenario or grid
        is refused. The file is claimed (frictionlab.store.claims) until `close`: a second sweep
        on it, or a resume of it while it runs, is refused in one line naming the holder, and
        nothing is lost between two writers. Nothing is written yet (`write`)."""
        store = cls(path, plan, command)
        path = Path(path)
        claims.claim(path, WHAT)  # one writer at a time: another sweep on it is refused (Busy)
        try:
            store._resume(force)
        except BaseException:
            store.close()
            raise
        return store

    def _resume(self, force: bool) -> None:
        path, plan = self.path, self.plan
        if force or not path.exists():
            check_writable(path, True, WHAT)
            return
        check_writable(path, True, WHAT)  # the folder is writable; the file we may replace
        data = read(path)
        if data["attrs"]["scenario"] != plan.base_text:
            raise UserError(
                f"{path}: a sweep of another scenario; pass --force to start it over, or give "
                "another --out"
            )
        outcomes = _outcomes(data)
        if json.loads(data["attrs"]["grid"]) != json.loads(json.dumps(plan.identity())):
            outcomes = self._extend(data, outcomes)
        self.add(outcomes.values())
        self.resumed = True

    def _extend(self, data: dict, outcomes: dict[int, dict]) -> dict[int, dict]:
        """The file's runs renumbered as rows of this plan, when this plan holds every one of
        them (a grid with values added, more seeds, the same axes): a run is the same run when
        its scenario, axis values and seed are. Refused, naming a run the plan leaves out,
        otherwise. A run whose kept results file this plan would name otherwise is run again."""
        path, plan = self.path, self.plan
        old_axes = [a["path"] for a in data["grid"]["axes"]]
        new_axes = [a.path for a in plan.axes]
        if sorted(old_axes) != sorted(new_axes):
            raise UserError(
                f"{path}: a sweep over {', '.join(old_axes) or 'no axis'}, not "
                f"{', '.join(new_axes) or 'no axis'}; pass --force to start it over, or give "
                "another --out"
            )
        rows = data["rows"]
        numeric = {a.path: a.numeric for a in plan.axes}

        def key_of(values: dict, seed: int) -> tuple:
            return (*(values[p] for p in sorted(new_axes)), seed)

        def stored(column, i: int, path_: str):
            value = column[i]
            if numeric[path_]:
                return float(value)
            return value.decode() if isinstance(value, bytes) else str(value)

        index = {}
        for r in plan.rows:
            values = plan.values(r.point)
            keys = {
                x.path: float(values[x.path]) if x.numeric else x.label(values[x.path])
                for x in plan.axes
            }
            index[key_of(keys, -1 if r.seed is None else r.seed)] = r
        renumbered: dict[int, dict] = {}
        for i, old in enumerate(rows["row"]):
            values = {p: stored(rows[p], i, p) for p in old_axes}
            seed = int(rows["seed"][i])
            row = index.get(key_of(values, seed))
            if row is None:
                shown = ", ".join(
                    f"{p}={v:g}" if numeric[p] else f"{p}={v}" for p, v in values.items()
                )
                seeded = f", seed {seed}" if seed >= 0 else ""
                raise UserError(
                    f"{path}: holds a run at {shown}{seeded} that this grid leaves out; a sweep "
                    "file is extended (values or seeds added), not cut: pass --force to start it "
                    "over, or give another --out"
                )
            outcome = outcomes[int(old)]
            kept = outcome.get("results", "")
            if kept and kept != str(row.results or ""):
                self.rerun += 1  # its signals are in a file of another name: run it again
                continue
            renumbered[row.index] = {**outcome, "row": row.index}
        self.extended = len(renumbered)
        return renumbered

    def close(self) -> None:
        """Give up the claim on the file (another sweep may write it now)."""
        claims.release(self.path)

    def add(self, outcomes: Iterable[dict]) -> None:
        """Record finished runs (the columns are filled here, so that a write only copies)."""
        c = self._columns()
        for o in outcomes:
            i = o["row"]
            row = self.plan.rows[i]
            o = {**o, "results": str(row.results) if row.results is not None else ""}
            self.outcomes[i] = o
            c["status"][i], c["diverged_at"][i] = o["status"].encode(), o["diverged_at"]
            for m, value in o["metrics"].items():
                if m not in c:
                    c[m] = np.full(len(self.plan.rows), math.nan)
                    self.metrics.append(m)
                c[m][i] = value
            c["samples"][i], c["wall_time"][i] = o.get("samples", 0), o["wall_time"]
            self.done[i] = True
            self.dirty.add(row.point)

    def write(self) -> Path:
        """Write the file (atomically; a full disk is one UserError)."""
        return write_hdf5(self.path, self._write, force=True, what=WHAT)  # logs file_written

    def _columns(self) -> dict[str, np.ndarray]:
        """One array per column over every planned row (static ones filled once)."""
        if self.cols:
            return self.cols
        plan, n = self.plan, len(self.plan.rows)
        points = [r.point for r in plan.rows]
        self.cols = {"row": np.arange(n, dtype=np.int64), "point": np.array(points, np.int64)}
        self.cols.update(self._axis_columns(points))
        self.cols["seed"] = np.array(
            [-1 if r.seed is None else r.seed for r in plan.rows], np.int64
        )
        self.cols["status"] = np.full(n, b"pending", dtype=STATUS)
        self.cols["diverged_at"] = np.full(n, math.nan)
        self.metrics = []
        for m in UNITS:  # the metrics of every run, in docs/simulation.md's order
            self.cols[m] = np.full(n, math.nan)
            self.metrics.append(m)
        self.cols["samples"] = np.zeros(n, dtype=np.int64)
        self.cols["wall_time"] = np.full(n, math.nan)
        self.cols["results"] = _strings(r.results or "" for r in plan.rows)  # filled when done
        self.done = np.zeros(n, dtype=bool)
        self.by_point: list[list[int]] = [[] for _ in plan.combos]
        for r in plan.rows:
            self.by_point[r.point].append(r.index)
        self.agg: dict[str, np.ndarray] = {}
        return self.cols

    def _write(self, f) -> None:
        plan = self.plan
        if not self.stamp.attrs:  # who made the file and when it was created: once
            stamp(self.stamp, FORMAT, FORMAT_VERSION)
        f.attrs.update(self.stamp.attrs)
        if not self.fixed:
            base = plan.base_text
            self.fixed = {
                "scenario": base,
                "scenario_sha256": hashlib.sha256(base.encode()).hexdigest(),
                "grid": json.dumps(plan.identity()),
            }
        f.attrs.update(
            {
                **self.fixed,
                "rows_planned": len(plan.rows),
                "rows_done": len(self.outcomes),
                "points": len(plan.combos),
                "command": self.command,
                "kernel": self.kernel,
            }
        )
        cols = self._columns()
        _put(f, "rows", {k: v[self.done] for k, v in cols.items()})
        agg = self._aggregates()
        ran = agg["runs"] > 0
        _put(f, "aggregates", {k: v[ran] for k, v in agg.items()})

    def _axis_columns(self, points: list[int]) -> dict[str, np.ndarray]:
        out = {}
        for k, axis in enumerate(self.plan.axes):
            values = [axis.values[self.plan.combos[p][k]] for p in points]
            if axis.numeric:
                out[axis.path] = np.array(values, dtype=float)
            else:
                out[axis.path] = _strings(axis.label(v) for v in values)
        return out

    def _aggregates(self) -> dict[str, np.ndarray]:
        """Per point: runs, diverged, status, <metric>.mean/.std (aggregate's rules), updated for
        the points that have new runs since the last write."""
        n = len(self.plan.combos)
        agg = self.agg
        if not agg:
            agg["point"] = np.arange(n, dtype=np.int64)
            agg.update(self._axis_columns(list(range(n))))
            agg["runs"] = np.zeros(n, dtype=np.int64)
            agg["diverged"] = np.zeros(n, dtype=np.int64)
            agg["status"] = np.full(n, b"pending", dtype=STATUS)
        for m in ("diverged_at", *self.metrics):
            for part in (".mean", ".std"):
                if m + part not in agg:
                    agg[m + part] = np.full(n, math.nan)
        for p in self.dirty:
            group = [self.outcomes[i] for i in self.by_point[p] if i in self.outcomes]
            agg["runs"][p] = len(group)
            agg["diverged"][p] = sum(o["status"] == "diverged" for o in group)
            agg["status"][p] = aggregate.status(group).encode()
            for m in ("diverged_at", *self.metrics):
                agg[m + ".mean"][p], agg[m + ".std"][p] = aggregate.stats(group, m)
        self.dirty.clear()
        return agg


def _unit(name: str) -> str:
    base = name.rsplit(".", 1)[0] if name.endswith((".mean", ".std")) else name
    return "s" if base in ("diverged_at", "wall_time") else UNITS.get(base, "")


def _put(f, name: str, columns: dict[str, np.ndarray]) -> None:
    """`columns` as one compound dataset (a table: h5py and numpy read it as a record array;
    text as UTF-8), with the units of each column in its `units` attribute (JSON)."""
    rows = len(next(iter(columns.values())))
    table = np.empty(rows, dtype=[(key, a.dtype) for key, a in columns.items()])
    for key, a in columns.items():
        table[key] = a
    ds = f.create_dataset(name, data=table)
    ds.attrs["units"] = json.dumps({k: _unit(k) for k in columns if _unit(k)})


SCALES = ("list", "lin", "log")
ROW_COLUMNS = {
    "row": "iu",
    "point": "iu",
    "seed": "iu",
    "status": "S",
    "diverged_at": "f",
    "samples": "iu",
    "wall_time": "f",
    "results": "S",
}
AGGREGATE_COLUMNS = {"point": "iu", "runs": "iu", "diverged": "iu", "status": "S"}


def _columns_of(node: Node, name: str, table: np.ndarray) -> dict[str, np.ndarray]:
    out = {}
    for key in table.dtype.names or ():
        values = table[key]
        if values.dtype.kind == "S":
            try:
                values = np.char.decode(values, "utf-8")
            except UnicodeDecodeError:
                raise Damaged(node.path, f"/{name}.{key}", "not UTF-8 text", WHAT) from None
        out[key] = values
    return out


def _grid(a: Node) -> dict:
    """The `grid` attribute: {"axes": [{path, scale, spec, values}], "zip", "seeds"}, checked."""
    grid = a.json("grid", dict)
    axes, zip_, seeds = grid.get("axes"), grid.get("zip"), grid.get("seeds")
    if not isinstance(axes, list) or not axes or len(axes) > 32:
        raise a.damaged("grid", "expected 1 to 32 axes")
    if not isinstance(zip_, bool):
        raise a.damaged("grid", f"zip: expected true or false, got {shown(zip_)}")
    if isinstance(seeds, bool) or not isinstance(seeds, int) or not 1 <= seeds <= MAX_SEEDS:
        raise a.damaged("grid", f"seeds: expected a whole number from 1 to {MAX_SEEDS}")
    for i, axis in enumerate(axes):
        if not isinstance(axis, dict):
            raise a.damaged("grid", f"axis {i}: expected a mapping")
        path, values = axis.get("path"), axis.get("values")
        if not isinstance(path, str) or not PATH.match(path) or len(path) > 200:
            raise a.damaged("grid", f"axis {i}: path: expected a dotted path, got {shown(path)}")
        if axis.get("scale") not in SCALES or not isinstance(axis.get("spec", ""), str):
            raise a.damaged("grid", f"axis {path}: scale: expected one of {', '.join(SCALES)}")
        if not isinstance(values, list) or not 1 <= len(values) <= MAX_POINTS:
            raise a.damaged("grid", f"axis {path}: values: expected a list of 1 to {MAX_POINTS:,}")
        numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)
        if not numbers and not all(isinstance(v, str) for v in values):
            raise a.damaged("grid", f"axis {path}: values: expected numbers or text labels")
    lengths = [len(axis["values"]) for axis in axes]
    if zip_ and len(set(lengths)) > 1:
        raise a.damaged("grid", "zip: axes of different lengths")
    return grid


def read(path: str | Path) -> dict:
    """The sweep file at `path`: attrs, grid (parsed), rows and aggregates as columns (name →
    array), every value checked as it is read (frictionlab.store.contract), the read bounded
    (frictionlab.store.hdf5.read_hdf5)."""
    path = Path(path)
    return read_hdf5(path, FORMAT, FORMAT_VERSION, WHAT, lambda f, v, data: _read(f, path))


def _read(f, path: Path) -> dict:
    a = Node(f, path, WHAT)
    grid = _grid(a)
    axes = grid["axes"]
    points = len(axes[0]["values"]) if grid["zip"] else math.prod(len(x["values"]) for x in axes)
    if points > MAX_POINTS:
        raise a.damaged("grid", f"{points:,} points: more than {MAX_POINTS:,}")
    planned = a.whole("rows_planned", 0, points * grid["seeds"])
    attrs = {
        "scenario": a.text("scenario"),
        "grid": a.text("grid"),
        "rows_planned": planned,
        "rows_done": a.whole("rows_done", 0, planned),
        "points": a.whole("points", points, points),
        **{k: a.text(k, limit=100_000) for k in TEXTS if k in a},
    }
    axis_kinds = {x["path"]: "f" if _numeric(x["values"]) else "S" for x in axes}
    rows = _columns_of(a, "rows", table(a, "rows", {**ROW_COLUMNS, **axis_kinds}))
    aggregates = _columns_of(
        a, "aggregates", table(a, "aggregates", {**AGGREGATE_COLUMNS, **axis_kinds})
    )
    for name, columns, fixed in (
        ("rows", rows, ROW_COLUMNS),
        ("aggregates", aggregates, AGGREGATE_COLUMNS),
    ):
        for key, values in columns.items():  # the metrics and their statistics: numbers
            if key not in fixed and key not in axis_kinds and values.dtype.kind != "f":
                raise Damaged(
                    path, f"/{name}.{key}", f"holds {values.dtype}; expected numbers", WHAT
                )
        for x in axes:
            _within(path, f"/{name}.{x['path']}", columns[x["path"]], x["values"])
    if len(rows["row"]) > planned or len(set(rows["row"].tolist())) < len(rows["row"]):
        raise Damaged(path, "/rows.row", f"not {len(rows['row'])} distinct rows of {planned}", WHAT)
    for name, column, top in (
        ("/rows.row", rows["row"], planned),
        ("/rows.point", rows["point"], points),
        ("/aggregates.point", aggregates["point"], points),
    ):
        if column.size and not (column.min() >= 0 and column.max() < top):
            raise Damaged(path, name, f"values outside 0 to {top - 1}", WHAT)
    return {"attrs": attrs, "grid": grid, "rows": rows, "aggregates": aggregates}


TEXTS = ("command", "created", "frictionlab_version", "versions", "scenario_sha256")


def _numeric(values: list) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def _within(path: Path, field: str, column: np.ndarray, values: list) -> None:
    """Every value of an axis' column is one of the axis' values (the grid)."""
    known = np.asarray(values, dtype=float if _numeric(values) else str)
    if column.size and not np.isin(column, known).all():
        raise Damaged(path, field, "holds a value that is not in the grid", WHAT)


def read_rows(path: str | Path) -> dict:
    """The finished runs of the sweep file at `path` as outcomes (row → dict), and its attrs."""
    data = read(path)
    return {"_attrs": data["attrs"], "outcomes": _outcomes(data)}


def _outcomes(data: dict) -> dict[int, dict]:
    """The finished runs of a sweep file read by `read`, as outcomes (row → dict)."""
    rows = data["rows"]
    skip = {"row", "point", "seed", "status", "diverged_at", "samples", "wall_time", "results"}
    skip.update(a["path"] for a in data["grid"]["axes"])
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
    return outcomes
