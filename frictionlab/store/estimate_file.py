"""Estimate files: what `frictionlab estimate` ran and found, in one HDF5 file (docs/estimate.md).

/                     attrs: format = "frictionlab-estimate", format_version, frictionlab_version,
                             created, versions, source, source_kind, source_text,
                             sample_time, skip, max_lag, variants (JSON), notes (JSON)
/time                 [s], the dimension scale of every dataset
/input/position       y_m [m];  /input/velocity  v [m/s] (the ground truth, when known)
/estimates/<variant>  v̂ [m/s]; attrs: variant, kind, parameters (JSON), the metrics
/internals/<variant>/<name>   the estimator's internals
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from frictionlab.base.errors import UserError
from frictionlab.base.formatting import clip
from frictionlab.openloop.estimate import Estimate, Estimation
from frictionlab.openloop.sources import Source
from frictionlab.scenario.loading import read_own_yaml
from frictionlab.scenario.variants import parse_variant
from frictionlab.store.contract import Budget, Node, check_size, rows_of, shown, walk_chunks
from frictionlab.store.hdf5 import read_hdf5, write_hdf5
from frictionlab.store.provenance import stamp
from frictionlab.store.results_writer import filters

FORMAT, FORMAT_VERSION = "frictionlab-estimate", 1


def save_estimation(result: Estimation, path: str | Path, force: bool = False) -> Path:
    """Write `result` to an HDF5 file, atomically (as results files are)."""
    s = result.source
    size = sum(
        a.nbytes
        for a in [s.time, s.position, *([s.velocity] if s.velocity is not None else [])]
        + [e.vhat for e in result.estimates]
        + [v for e in result.estimates for v in e.internals.values()]
    )
    result.path = write_hdf5(path, lambda f: _write(f, result), force, "estimates", size)
    return result.path


def _write(f, result: Estimation) -> None:
    s = result.source
    stamp(f, FORMAT, FORMAT_VERSION)
    f.attrs.update(
        {
            "source": str(s.path),
            "source_kind": s.kind,
            "source_text": s.text,
            "sample_time": s.sample_time,
            "skip": result.skip,
            "max_lag": result.max_lag,
            "variants": json.dumps([e.variant.label for e in result.estimates]),
            "notes": json.dumps(result.notes),
        }
    )
    opts = filters("gzip")
    time = f.create_dataset("time", data=s.time, **opts)
    time.attrs.update({"units": "s", "description": "sample time t_k of the source"})
    time.make_scale("time")

    def put(group, name, data, units, description, **attrs):
        ds = group.create_dataset(name, data=np.ascontiguousarray(data), **opts)
        ds.attrs.update({"units": units, "description": description, **attrs})
        ds.dims[0].attach_scale(time)
        return ds

    inp = f.create_group("input")
    put(inp, "position", s.position, "m", "y_m, the measured position (the estimators' input)")
    if s.velocity is not None:
        put(inp, "velocity", s.velocity, "m/s", "v, the true velocity (ground truth)")
    est, internals = f.create_group("estimates"), f.create_group("internals")
    for e in result.estimates:
        put(
            est,
            e.variant.slug,
            e.vhat,
            "m/s",
            f"v_hat of {e.variant.label}",
            variant=e.variant.label,
            kind=e.variant.kind,
            parameters=json.dumps(e.parameters),
            **{k: np.float64(v) for k, v in e.metrics.items()},
        )
        if e.internals:
            g = internals.create_group(e.variant.slug)
            for name, values in e.internals.items():
                put(g, name, values, *e.meta[name])


WHAT = "estimate file"
KINDS = ("signal", "results", "csv")
MAX_VARIANTS = 1000


def load_estimation(path: str | Path) -> Estimation:
    """Read an estimate file (`save_estimation`) back: the record, every variant's estimate,
    internals and metrics, the notes. The inverse of `save_estimation` up to the source's
    `base` scenario data, which the file does not keep. Every value is checked as it is read
    (frictionlab.store.contract), the read bounded (frictionlab.store.hdf5.read_hdf5)."""
    return read_estimate_file(path)[0]


def read_estimate_file(path: str | Path) -> tuple[Estimation, str]:
    """(`load_estimation`, the file's `versions` attribute: JSON text, "" if none)."""
    path = Path(path)
    return read_hdf5(
        path, FORMAT, FORMAT_VERSION, WHAT, lambda f, _, data: _read(f, path, data), bulk=True
    )


def _read(f, path: Path, data: bool) -> tuple[Estimation, str]:
    """The estimation of an open estimate file; without `data` every dataset is checked and its
    chunk index walked, and empty arrays stand for the data (frictionlab.store.hdf5.read_hdf5)."""
    a = Node(f, path, WHAT)
    budget = Budget(f, path, WHAT)
    kind = a.text("source_kind", limit=64)
    if kind not in KINDS:
        raise a.damaged("source_kind", f"expected one of {', '.join(KINDS)}, got {shown(kind)}")
    source_path, source_text = Path(a.text("source", limit=4096)), a.text("source_text")
    sample_time = a.number("sample_time", 1e-12, 1e6, nan=False)
    skip, max_lag = (
        a.number("skip", 0.0, 1e12, nan=False),
        a.number("max_lag", 0.0, 1e12, nan=False),
    )
    labels = a.json("variants", list)
    if len(labels) > MAX_VARIANTS or not all(isinstance(x, str) and len(x) < 1000 for x in labels):
        raise a.damaged("variants", f"expected a list of at most {MAX_VARIANTS} labels")
    notes = a.json("notes", list)
    time_ds = a.dataset("time", (1,))
    rows = time_ds.shape[0]
    inp = a.group("input")

    def signal(node: Node, name: str) -> np.ndarray:
        field = f"{node.name}/{name}"
        ds = node.dataset(name, (1,))
        rows_of(ds, rows, path, field, WHAT)
        budget.take(check_size(ds, path, field, WHAT))
        if not data:
            walk_chunks(ds, path, field, WHAT)
            return np.zeros(0)
        return ds[()]

    time = signal(a, "time")
    source = Source(
        kind,
        source_path,
        _source_name(kind, source_path, source_text),
        time,
        signal(inp, "position"),
        signal(inp, "velocity") if "velocity" in inp.obj else None,
        sample_time,
        text=source_text,
    )
    estimates, internals = a.group("estimates"), a.group("internals")
    result = Estimation(
        source,
        skip,
        max_lag,
        [_estimate(estimates, internals, signal, path, label, time) for label in labels],
        [str(note) for note in notes],
        path,
    )
    return result, a.text("versions", "", limit=100_000)


def provenance_of(path: str | Path) -> dict[str, str]:
    """When and by what the estimate file at `path` was made: `created`, `frictionlab_version`
    and `versions` (JSON), as stored."""
    path = Path(path)

    def read(f, version, data) -> dict[str, str]:
        a = Node(f, path, WHAT)
        keys = ("created", "frictionlab_version", "versions")
        return {k: a.text(k, limit=100_000) for k in keys if k in a}

    return read_hdf5(path, FORMAT, FORMAT_VERSION, WHAT, read)


def _source_name(kind: str, path: Path, spec_text: str) -> str:
    """The source's name, as frictionlab.openloop.sources names it (a signal spec may carry its own)."""
    if kind == "signal":
        spec = read_own_yaml(spec_text)
        if isinstance(spec, dict) and spec.get("name"):
            return str(spec["name"])
    return path.stem


def _estimate(estimates: Node, internals: Node, signal, path: Path, label: str, time) -> Estimate:
    """The estimate of the variant `label` in the open file."""
    try:
        variant = parse_variant(label)
    except UserError as err:
        raise UserError(
            f"{path}: unreadable estimate file (its variant {clip(label)!r}: "
            f"{str(err).split(': ', 1)[-1]})"
        ) from None
    vhat = signal(estimates, variant.slug)
    node = Node(estimates.obj[variant.slug], path, WHAT, f"/estimates/{variant.slug}")
    group = internals.group(variant.slug) if variant.slug in internals.obj else None
    values, meta = {}, {}
    for name in group.obj if group is not None else ():
        assert group is not None
        values[name] = signal(group, name)
        inner = Node(group.obj[name], path, WHAT, f"{group.name}/{name}")
        meta[name] = (inner.text("units", "", limit=1000), inner.text("description", "", 10_000))
    bad = np.flatnonzero(~np.isfinite(vhat))
    return Estimate(
        variant,
        node.json("parameters", dict),
        vhat,
        values,
        meta,
        {k: node.number(k) for k in ("rms_error", "max_error", "lag")},
        float(time[bad[0]]) if bad.size else None,
    )
