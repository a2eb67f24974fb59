"""Writing a results file (docs/results.md, format_version 2) as the run goes, block by block.

`RecordWriter` lays out the file once: root attributes, /signals with the dimension scale `time`
(also linked as /time) and the second axes of 2-D signals, then appends rows as they come and
writes the status and /metrics at the end. Both ways of saving a run use it: `results.save_run`
(a `Run` in memory, appended in one go) and `experiment.run_to_file` (a run streamed from the
kernel, frictionlab.loop.simulate.stream), so their files have the same datasets, attributes, chunks
and filters, and the same values bit for bit.

Every signal with rows is a resizable dataset (maxshape (None, …)) of float64, in chunks of about
CHUNK_BYTES along time, compressed (gzip at level GZIP_LEVEL + shuffle, as `compression` says). Rows are handed to HDF5
in whole chunks (a partial chunk is carried over to the next block), so no chunk is compressed
twice; the last, partial one is written by `finish`. A signal with no column (`weights` of `pd`)
is an empty (rows, 0) dataset written at the end, uncompressed.
"""

from __future__ import annotations

import hashlib

import numpy as np

from frictionlab.model.record import Signal
from frictionlab.store.provenance import stamp

FORMAT, FORMAT_VERSION = "frictionlab-run", 2
CHUNK_BYTES = 1 << 17  # 128 KiB of float64 per chunk before compression
# gzip's fastest level. benchmarks/results_file.py, full-state's 30,000 rows on an AMD EPYC (2
# cores, loaded): 0.087 s of CPU and 2.60 MB, against 0.100 s and 2.58 MB at h5py's default level
# 4 (13 % less CPU for 0.8 % more bytes; levels 2-9 save at most 1.1 % more bytes). lzf would take
# 0.065 s for 5 % more bytes, but only h5py reads it: MATLAB, HDFView and the HDF5 tools have
# gzip built in, not lzf.
GZIP_LEVEL = 1


def filters(compression: str | None) -> dict:
    """h5py's dataset options for `compression`: "gzip" (at GZIP_LEVEL) or another filter h5py
    knows ("lzf"), with the shuffle filter (the bytes of each float64 grouped by significance:
    the slowly varying high bytes then compress well); None: none."""
    if compression is None:
        return {}
    level = {"compression_opts": GZIP_LEVEL} if compression == "gzip" else {}
    return {"compression": compression, **level, "shuffle": True}


class _Column:
    """One signal's dataset, appended in whole chunks."""

    def __init__(self, group, s: Signal, opts: dict):
        self.width = s.width if s.two_dimensional else None
        # rows per chunk from the width alone, so that a run's file has the same chunks however
        # it was written (and whether it diverged)
        self.chunk = max(1, CHUNK_BYTES // (8 * (self.width or 1)))
        tail = () if self.width is None else (self.width,)
        self.ds = group.create_dataset(
            s.name,
            shape=(0, *tail),
            maxshape=(None, *tail),
            chunks=(self.chunk, *tail),
            dtype=np.float64,
            **opts,
        )
        self.ds.attrs.update({"units": s.units, "description": s.description})
        self.carry = np.empty((self.chunk, *tail))
        self.held = 0

    def append(self, values: np.ndarray) -> None:
        m, i = len(values), 0
        if self.held:
            take = min(self.chunk - self.held, m)
            self.carry[self.held : self.held + take] = values[:take]
            self.held, i = self.held + take, take
            if self.held < self.chunk:
                return
            self._write(self.carry)
            self.held = 0
        whole = (m - i) // self.chunk * self.chunk
        if whole:
            self._write(values[i : i + whole])
            i += whole
        if i < m:
            self.carry[: m - i] = values[i:]
            self.held = m - i

    def _write(self, values: np.ndarray) -> None:
        n = self.ds.shape[0]
        self.ds.resize(n + len(values), axis=0)
        self.ds[n:] = values

    def close(self) -> None:
        if self.held:
            self._write(self.carry[: self.held])
            self.held = 0


class RecordWriter:
    """A results file in the making, in the open HDF5 file `f`: `append` rows, then `finish`."""

    def __init__(
        self,
        f,
        signals: dict[str, Signal],
        scenario_text: str,
        compression: str | None = "gzip",
    ):
        self.f, self.info, self.rows = f, signals, 0
        stamp(f, FORMAT, FORMAT_VERSION)
        f.attrs.update(
            {
                "scenario": scenario_text,
                "scenario_sha256": hashlib.sha256(scenario_text.encode()).hexdigest(),
            }
        )
        opts = filters(compression)
        self.group = f.create_group("signals")
        self.columns = {"time": _Column(self.group, signals["time"], opts)}
        self.time = self.columns["time"].ds
        self.time.make_scale("time")
        f["time"] = self.time  # a second name for the same dataset: where format_version 1 had it
        self.empty = []
        for name, s in signals.items():
            if name == "time":
                continue
            if s.two_dimensional and s.width == 0:
                self.empty.append(s)  # no chunk can have no column: written whole at the end
                continue
            column = _Column(self.group, s, opts)
            self._scales(column.ds, s)
            self.columns[name] = column

    def _scales(self, ds, s: Signal) -> None:
        ds.dims[0].attach_scale(self.time)
        if s.two_dimensional:
            ds.dims[1].attach_scale(_axis(ds.parent, s))

    def append(self, signals: dict[str, np.ndarray]) -> None:
        """The next rows of every signal (name → rows; all of one length)."""
        for name, column in self.columns.items():
            column.append(signals[name])
        self.rows += len(signals["time"])

    def finish(self, run) -> None:
        """The last rows, the empty signals, the status and the metrics of `run`."""
        for column in self.columns.values():
            column.close()
        for s in self.empty:
            ds = self.group.create_dataset(s.name, data=np.empty((self.rows, 0)))
            ds.attrs.update({"units": s.units, "description": s.description})
            self._scales(ds, s)
        self.f.attrs.update(
            {
                "status": run.status,
                "diverged_at": float(run.diverged_at),
                "diverged_reason": run.diverged_reason,
                "samples": int(run.samples),
                "wall_time": float(run.wall_time),
            }
        )
        metrics = self.f.create_group("metrics")
        metrics.attrs.update({k: np.float64(v) for k, v in run.metrics.items()})


def _axis(group, s: Signal):
    """The dimension scale of `s`'s second axis in `group` (made by its first signal)."""
    name = s.axis_name
    if name not in group:
        axis = group.create_dataset(name, data=np.asarray(s.coordinate(), dtype=np.float64))
        axis.attrs.update({"units": s.axis_units, "description": s.axis_description})
        axis.make_scale(name)
    return group[name]
