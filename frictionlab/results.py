"""Results files (docs/results.md): one HDF5 file per run, written atomically, read back.

Layout (format_version 2; version 1 files keep loading):

    /                       attrs: format, format_version, frictionlab_version, created, versions,
                                   scenario, scenario_sha256, status, diverged_at,
                                   diverged_reason, samples, wall_time
    /signals/time           [s], the dimension scale `time` (also linked as /time)
    /signals/<signal>       one per signal of the run's record (frictionlab.record), attached to
                            `time`; a 2-D signal also to its axis, a dimension scale of its own in
                            the same group (`basis`: the fuzzy centres of `weights` [m/s])
    /signals/estimator/…    the estimator's internals, likewise
    /metrics                attrs: the metrics (float64)

so that every dataset has named dimensions and `xarray.open_dataset(path, group="signals",
engine="h5netcdf")` or `xarray.open_datatree(path, engine="h5netcdf")` opens it. Version 1 had
/time at the root only and no scale on the second axis of `weights`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from frictionlab.errors import UserError
from frictionlab.files import stamped_path
from frictionlab.hdf5 import reading, text, write_hdf5
from frictionlab.record import CORE_NAMES, Signal
from frictionlab.results_writer import FORMAT, FORMAT_VERSION, RecordWriter
from frictionlab.run import Run

DIMENSION_SCALE = b"DIMENSION_SCALE"


def default_path(name: str, folder: str | Path = "runs") -> Path:
    """The default results file of a run: runs/<name>-<YYYYMMDD-HHMMSS>.h5, never taken."""
    return stamped_path(name, folder)


def save_run(
    run: Run, path: str | Path, force: bool = False, compression: str | None = "gzip"
) -> Path:
    """Write `run` to `path` atomically; an existing file is replaced only with `force`."""
    size = sum(v.nbytes for v in run.signals.values())
    run.path = write_hdf5(path, lambda f: _write(f, run, compression), force, size=size)
    return run.path


def _write(f, run: Run, compression: str | None) -> None:
    writer = RecordWriter(f, run.info, run.scenario_text, compression)
    writer.append(run.signals)
    writer.finish(run)


def _ordered(metrics: dict[str, float]) -> dict[str, float]:
    """Metrics in the order of docs/simulation.md (HDF5 lists attributes alphabetically)."""
    from frictionlab.metrics import UNITS

    rank = {k: i for i, k in enumerate(UNITS)}
    return dict(sorted(metrics.items(), key=lambda kv: (rank.get(kv[0], len(rank)), kv[0])))


def _check_shapes(path, signals: dict[str, np.ndarray]) -> None:
    """Every signal has one row per time entry; the core ones (frictionlab.record) are there and
    one-dimensional. Anything else is a damaged file, said in one line."""
    rows = signals["time"].shape
    for name in CORE_NAMES:
        if name not in signals:
            raise UserError(f"{path}: no /signals/{name}: not a complete results file")
        if signals[name].ndim != 1:
            raise UserError(
                f"{path}: /signals/{name} has shape {signals[name].shape}; expected "
                f"({rows[0]},), as /time"
            )
    for name, values in signals.items():
        if values.ndim not in (1, 2) or values.shape[:1] != rows[:1]:
            raise UserError(
                f"{path}: /signals/{name} has shape {values.shape}, /time {rows}: "
                "a damaged results file"
            )


def load_run(path: str | Path) -> Run:
    """Read a results file: scenario text, status, metrics, signals (name → array)."""
    import h5py

    path = Path(path)
    with reading(path, FORMAT, FORMAT_VERSION, "results file") as (f, version):
        a = f.attrs
        run = Run(
            scenario_text=text(a["scenario"]),
            status=text(a["status"]),
            diverged_at=float(a["diverged_at"]),
            samples=int(a["samples"]),
            diverged_reason=text(a.get("diverged_reason", "")),
            wall_time=float(a["wall_time"]),
            path=path,
            metrics=_ordered({k: float(v) for k, v in f["metrics"].attrs.items()}),
            attrs={k: (v.decode() if isinstance(v, bytes) else v) for k, v in a.items()},
        )
        time = f["time"]
        run.signals["time"] = time[()]
        run.info["time"] = Signal("time", "s", text(time.attrs.get("description", "")))

        def collect(name, obj):
            if not isinstance(obj, h5py.Dataset) or name == "time":
                return
            if obj.attrs.get("CLASS") == DIMENSION_SCALE:  # an axis: read with its signals
                return
            values = obj[()]
            run.signals[name] = values
            run.info[name] = _signal(name, obj, values, version)

        f["signals"].visititems(collect)
        run.rows = len(run.signals["time"])
        _check_shapes(path, run.signals)
    return run


def _signal(name: str, ds, values: np.ndarray, version: int) -> Signal:
    """What a dataset of a results file says of its signal: units, description, and for a 2-D
    one its axis (the dimension scale on its second dimension; version 1 had none)."""
    units, description = text(ds.attrs.get("units", "")), text(ds.attrs.get("description", ""))
    if values.ndim != 2:
        return Signal(name, units, description)
    axis = ds.dims[1][0] if len(ds.dims[1]) else None
    if axis is None:  # format_version 1: the basis of `weights` had no scale
        return Signal(
            name, units, description, values.shape[1], "basis" if name == "weights" else None
        )
    return Signal(
        name,
        units,
        description,
        values.shape[1],
        axis.name.rsplit("/", 1)[-1],
        tuple(float(x) for x in axis[()]),
        text(axis.attrs.get("units", "")),
        text(axis.attrs.get("description", "")),
    )
