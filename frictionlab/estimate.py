"""Estimators open loop on a position record: no plant, no controller (`frictionlab estimate`).

Sources (`load_source`):
- a signal spec YAML (frictionlab.signals): y_m with its noise, the analytic y' as ground truth;
- a results file (.h5): /signals/position_measured in, /signals/velocity as ground truth. Its
  signals are thinned by output.every, so the estimators run at the spacing of /time
  (sample_time × every, exactly), not at the simulation's sample time;
- a CSV with a time and a position column (and optionally a velocity column, the ground truth).

The estimators assume a constant sample time. Time stamps that are missing (NaN), not increasing or
off the median step by more than `RTOL` are reported by line and are an error (exit 2); with
`allow_irregular` the record runs as if equally spaced at the median step, and a note says so.
Missing positions or velocities are always an error: nothing is resampled or filled in.

Metrics (`Estimate.metrics`), over the samples after the record's first `skip` seconds (t − t_0 ≥
skip; default: the first 10 % of the record is the transient): rms_error, max_error of v̂ − v, and
lag, the delay τ minimising the RMS of v̂(t) − v(t − τ): integer sample shifts up to ±max_lag
(default: 10 % of the record), then a parabola through the mean squares at the best shift and its
neighbours. A periodic record fits equally well at τ plus whole periods; among the local minima
within 1 % (of the curve's range) of the best, the smallest |τ| is reported. τ > 0: the estimate is
late. NaN where there is no ground truth, the estimate is not finite, or the best shift is at
±max_lag (then a note).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from frictionlab.errors import UserError
from frictionlab.variants import Variant, parse_variants, with_variant

FORMAT, FORMAT_VERSION = "frictionlab-estimate", 1
RTOL = 1e-3  # a time step off the median by more than this fraction is irregular
SKIP_FRACTION = 0.1  # default transient: the first 10 % of the record
MAX_LISTED = 8  # problems listed before "… and N more"


@dataclass
class Source:
    """A position record: times, measured position, true velocity (or None), sample time."""

    kind: str  # "signal" | "results" | "csv"
    path: Path
    name: str
    time: np.ndarray
    position: np.ndarray
    velocity: np.ndarray | None
    sample_time: float
    text: str = ""  # the signal spec, or the results file's scenario (YAML)
    noise_std: float = 0.0  # what estimators that read noise.std are told [m]
    base: dict = field(default_factory=dict)  # scenario data the estimators' parameters read
    notes: list[str] = field(default_factory=list)


@dataclass
class Estimate:
    """One variant's run over a source: v̂, internals, metrics, and where it stopped being finite."""

    variant: Variant
    parameters: dict
    vhat: np.ndarray
    internals: dict[str, np.ndarray]  # name → values; units and descriptions in `meta`
    meta: dict[str, tuple[str, str]]
    metrics: dict[str, float]
    not_finite_from: float | None = None  # first t with a non-finite v̂; None: all finite

    def summary(self) -> dict:
        from frictionlab.results import json_number as clean

        return {
            "estimator": self.variant.label,
            "kind": self.variant.kind,
            "parameters": self.parameters,
            "not_finite_from": self.not_finite_from,
            "metrics": {k: clean(v) for k, v in self.metrics.items()},
        }


@dataclass
class Estimation:
    source: Source
    skip: float
    max_lag: float
    estimates: list[Estimate]
    notes: list[str]
    path: Path | None = None

    def summary(self) -> dict:
        s = self.source
        return {
            "source": str(s.path),
            "source_kind": s.kind,
            "samples": int(s.time.size),
            "sample_time": s.sample_time,
            "ground_truth": s.velocity is not None,
            "skip": self.skip,
            "max_lag": self.max_lag,
            "notes": self.notes,
            "output": str(self.path) if self.path else None,
            "table": [e.summary() for e in self.estimates],
        }


# ---------------------------------------------------------------- sources


def _ranges(indices: np.ndarray) -> list[tuple[int, int]]:
    """Consecutive runs of sorted indices as (first, last)."""
    if indices.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(indices) != 1)
    starts = np.r_[indices[0], indices[breaks + 1]]
    ends = np.r_[indices[breaks], indices[-1]]
    return list(zip(starts.tolist(), ends.tolist()))


def _span(unit: str, a: int, b: int) -> str:
    """`line 7` or `lines 7-9` (unit: line | row)."""
    return f"{unit} {a}" if a == b else f"{unit}s {a}-{b}"


def _listed(problems: list[str]) -> list[str]:
    if len(problems) > MAX_LISTED:
        return problems[:MAX_LISTED] + [f"… and {len(problems) - MAX_LISTED} more"]
    return problems


def missing_problems(values: np.ndarray, what: str, where: str, label, unit: str) -> list[str]:
    """One line per run of missing (NaN) values; `label(i)` names sample i (a file line or a row)."""
    return [
        f"{where}: {_span(unit, label(a), label(b))}: {what} missing"
        for a, b in _ranges(np.flatnonzero(~np.isfinite(values)))
    ]


def time_problems(t: np.ndarray, where: str, label, unit: str) -> tuple[float, list[str], int]:
    """(median step, one line per run of irregular steps, their count); step i: sample i to i+1."""
    with np.errstate(over="ignore", invalid="ignore"):  # stamps near ±1e308 overflow their steps
        dt = np.diff(t)
    finite = dt[np.isfinite(dt)]
    if not finite.size:
        return math.nan, [f"{where}: no time step is a finite number of seconds"], dt.size
    median = float(np.median(finite))
    if not median > 0:
        return median, [f"{where}: time stamps do not increase (median step {median:g} s)"], dt.size
    with np.errstate(invalid="ignore"):  # a NaN step (a missing stamp) is told elsewhere
        bad = np.flatnonzero(
            np.isinf(dt) | (np.isfinite(dt) & ((dt <= 0) | (np.abs(dt - median) > RTOL * median)))
        )
    problems = []
    for a, b in _ranges(bad):
        lo, hi = float(dt[a : b + 1].min()), float(dt[a : b + 1].max())
        step = f"{lo:.6g} s" if lo == hi else f"{lo:.6g} to {hi:.6g} s"
        problems.append(
            f"{where}: {_span(unit, label(a), label(b + 1))}: time step {step}, "
            f"median {median:.6g} s"
        )
    return median, problems, int(bad.size)


def _check(where: str, t, y, v, label, unit: str, allow_irregular: bool) -> tuple[float, list[str]]:
    """(Ts, notes): missing values raise, and irregular steps unless allowed (Ts: their median);
    a regular record's Ts is its mean step, (t_n−1 − t_0)/(n − 1), which averages stamp rounding."""
    problems = missing_problems(t, "time", where, label, unit)
    problems += missing_problems(y, "position", where, label, unit)
    if v is not None:
        problems += missing_problems(v, "velocity", where, label, unit)
    if problems:
        raise UserError(
            "\n".join(
                _listed(problems)
                + [
                    f"{where}: the estimators need every sample; nothing is filled in (fix the record)"
                ]
            )
        )
    median, irregular, n_bad = time_problems(t, where, label, unit)
    notes = []
    if irregular:
        summary = (
            f"{n_bad} of {t.size - 1} time steps differ from the median {median:.6g} s by "
            f"more than {RTOL:.1%}"
        )
        if not allow_irregular or not median > 0:
            raise UserError(
                "\n".join(
                    _listed(irregular)
                    + [
                        f"{where}: {summary}; the estimators assume a constant sample time (nothing is "
                        "resampled): fix the record, or pass --allow-irregular to run it as if equally "
                        f"spaced at {median:.6g} s"
                    ]
                )
            )
        notes.append(
            f"irregular time stamps: {summary}; run as if equally spaced at the median "
            f"step {median:.6g} s"
        )
        return median, notes
    return float(t[-1] - t[0]) / (t.size - 1), notes  # regular: the mean step is the sharper


def _signal_source(path: Path) -> Source:
    from frictionlab.signals import load_signal

    spec, text = load_signal(path)
    t, y, v = spec.record()
    ts = spec.sample_time
    base = {
        "simulation": {"sample_time": ts, "duration": t.size * ts},
        "noise": spec.noise.model_dump(),
    }
    return Source("signal", path, spec.name or path.stem, t, y, v, ts, text, spec.noise.std, base)


def _results_source(path: Path, allow_irregular: bool) -> Source:
    from frictionlab.results import load_run

    run = load_run(path)
    t = run.signals["time"]
    y, v = run.signals["position_measured"], run.signals["velocity"]
    if t.size < 2:
        raise UserError(f"{path}: only {t.size} sample(s) in /time; nothing to estimate")
    ts, notes = _check(str(path), t, y, v, lambda i: i, "row", allow_irregular)
    sc = run.scenario
    every = sc.output.every
    if abs(ts - every * sc.simulation.sample_time) <= RTOL * ts:
        ts = every * sc.simulation.sample_time  # exact, where the stamps carry rounding
    notes.insert(
        0,
        f"results file: signals thinned by output.every = {every}; the estimators run "
        f"at the spacing of /time, {ts:.6g} s (the simulation ran at "
        f"{sc.simulation.sample_time:g} s)",
    )
    base = sc.to_dict()
    base["simulation"] = {**base["simulation"], "sample_time": ts, "duration": t.size * ts}
    return Source(
        "results", path, path.stem, t, y, v, ts, run.scenario_text, sc.noise.std, base, notes
    )


def _csv_source(
    path: Path,
    time_column: str,
    position_column: str,
    velocity_column: str | None,
    allow_irregular: bool,
) -> Source:
    import csv

    try:
        # utf-8-sig: a byte-order mark (Excel writes one) is not part of the first column's name
        with open(path, newline="", encoding="utf-8-sig") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            if header is None:
                raise UserError(f"{path}: empty CSV file")
            header = [h.strip() for h in header]
            header_line = reader.line_num
            wanted = {"time": time_column, "position": position_column}
            if velocity_column:
                wanted["velocity"] = velocity_column
            cols = {}
            for what, name in wanted.items():
                if name not in header:
                    raise UserError(
                        f"{path}:{header_line}: no column {name!r} (columns: "
                        f"{', '.join(header)}); choose one with --{what}-column"
                    )
                cols[what] = header.index(name)
            values = {what: [] for what in cols}
            lines = []
            for row in reader:
                if not any(cell.strip() for cell in row):
                    continue
                lines.append(reader.line_num)
                for what, j in cols.items():
                    cell = row[j].strip() if j < len(row) else ""
                    try:
                        value = float(cell) if cell else math.nan
                    except ValueError:
                        raise UserError(
                            f"{path}:{reader.line_num}: column {wanted[what]!r}: "
                            f"not a number ({cell!r})"
                        ) from None
                    if math.isinf(value):  # "inf", or a number beyond float64 such as 1e400
                        raise UserError(
                            f"{path}:{reader.line_num}: column {wanted[what]!r}: "
                            f"not a finite number ({cell!r})"
                        )
                    values[what].append(value)
    except FileNotFoundError:
        raise UserError(f"{path}: no such CSV file") from None
    except (OSError, UnicodeDecodeError, csv.Error) as err:
        raise UserError(f"{path}: cannot read CSV ({err.__class__.__name__}: {err})") from None
    if len(lines) < 2:
        raise UserError(f"{path}: {len(lines)} data row(s); need at least two")
    t, y = np.array(values["time"]), np.array(values["position"])
    v = np.array(values["velocity"]) if "velocity" in values else None
    ts, notes = _check(str(path), t, y, v, lambda i: lines[i], "line", allow_irregular)
    base = {"simulation": {"sample_time": ts, "duration": t.size * ts}}
    return Source("csv", path, path.stem, t, y, v, ts, "", 0.0, base, notes)


def load_source(
    path: str | Path,
    *,
    time_column: str = "time",
    position_column: str = "position",
    velocity_column: str | None = None,
    allow_irregular: bool = False,
) -> Source:
    """A signal spec (.yaml/.yml), a results file (.h5/.hdf5) or a CSV (.csv/.txt), by suffix."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in (".yaml", ".yml"):
        return _signal_source(path)
    if suffix in (".h5", ".hdf5"):
        return _results_source(path, allow_irregular)
    if suffix in (".csv", ".txt"):
        return _csv_source(path, time_column, position_column, velocity_column, allow_irregular)
    raise UserError(
        f"{path}: unknown source type {suffix or '(no suffix)'!r}; expected a signal "
        "spec (.yaml), a results file (.h5) or a CSV (.csv)"
    )


# ---------------------------------------------------------------- metrics


def _mse(vhat: np.ndarray, v: np.ndarray, a: int, b: int, s: int) -> float:
    d = vhat[a:b] - v[a - s : b - s]
    return float(np.mean(d * d))


def best_lag(
    vhat: np.ndarray, v: np.ndarray, ts: float, first: int, max_shift: int
) -> tuple[float, bool]:
    """(τ [s], at_bound): the delay of vhat behind v, over samples ≥ first (see module docstring)."""
    from scipy.signal import correlate

    n = vhat.size
    a, b = max(first, max_shift), n - max_shift
    if b - a < 3 or max_shift < 1:
        return math.nan, False
    x, w = vhat[a:b], v[a - max_shift : b + max_shift]
    length = b - a
    # mean of (x_i − w_{i+m})² for offsets m = 0 … 2S, i.e. shifts s = S − m
    cross = correlate(w, x, mode="valid", method="fft")
    c2 = np.r_[0.0, np.cumsum(w * w)]
    w2 = c2[length:] - c2[:-length]
    mse = (np.dot(x, x) - 2.0 * cross + w2) / length
    shifts = max_shift - np.arange(mse.size)
    best = float(np.min(mse))
    inner = np.arange(1, mse.size - 1)
    local = inner[(mse[inner] <= mse[inner - 1]) & (mse[inner] <= mse[inner + 1])]
    near = local[mse[local] <= best + 0.01 * (float(np.max(mse)) - best)]
    if near.size == 0:  # the minimum is at ±max_shift
        return math.nan, True
    s = int(shifts[near[np.argmin(np.abs(shifts[near]))]])
    m_minus, m0, m_plus = (_mse(vhat, v, a, b, s + d) for d in (-1, 0, 1))
    curvature = m_minus - 2.0 * m0 + m_plus
    delta = 0.5 * (m_minus - m_plus) / curvature if curvature > 0 and m0 > 0 else 0.0
    return (s + delta) * ts, False


def metrics(
    vhat: np.ndarray, v: np.ndarray | None, ts: float, first: int, max_shift: int
) -> tuple[dict[str, float], bool]:
    """rms_error, max_error [m/s] and lag [s] over samples ≥ first; (metrics, lag at the bound)."""
    if v is None or not np.all(np.isfinite(vhat)):
        return {"rms_error": math.nan, "max_error": math.nan, "lag": math.nan}, False
    d = vhat[first:] - v[first:]
    lag, at_bound = best_lag(vhat, v, ts, first, max_shift)
    return {
        "rms_error": float(np.sqrt(np.mean(d * d))),
        "max_error": float(np.max(np.abs(d))),
        "lag": lag,
    }, at_bound


# ---------------------------------------------------------------- running and saving


def estimate(
    source: Source,
    variants: list[str | Variant],
    *,
    skip: float | None = None,
    max_lag: float | None = None,
) -> Estimation:
    """Run every variant open loop over `source` and score it against the ground truth."""
    from frictionlab.openloop import run_open_loop

    variants = parse_variants(list(variants))
    ts, n = source.sample_time, source.time.size
    duration = n * ts
    skip = SKIP_FRACTION * duration if skip is None else skip
    if not 0 <= skip < duration:
        raise UserError(f"--skip must be >= 0 and < the record's {duration:g} s (got {skip:g})")
    first = math.ceil(skip / ts - 1e-9)
    max_lag = SKIP_FRACTION * duration if max_lag is None else max_lag
    if not 0 <= max_lag < math.inf:
        raise UserError(f"--max-lag must be a finite number >= 0 s (got {max_lag:g})")
    max_shift = min(round(max_lag / ts), (n - first) // 4)
    checked = [(v, with_variant(source.base, v)) for v in variants]  # every error before any run
    notes = list(source.notes)
    if source.velocity is None:
        notes.append("no ground-truth velocity: only the estimates are saved")
    out = []
    for variant, sc in checked:
        est = sc.estimator
        vhat, internals = run_open_loop(est, sc, source.position, source.velocity, ts)
        bad = np.flatnonzero(~np.isfinite(vhat))
        m, at_bound = metrics(vhat, source.velocity, ts, first, max_shift)
        if at_bound:
            notes.append(
                f"{variant.label}: the best lag is at the search bound ±{max_shift * ts:g} s "
                "(pass a larger --max-lag)"
            )
        meta = {sig.name: (sig.units, sig.description) for sig in est.internals()}
        out.append(
            Estimate(
                variant,
                est.model_dump(mode="json"),
                vhat,
                internals,
                meta,
                m,
                float(source.time[bad[0]]) if bad.size else None,
            )
        )
    return Estimation(source, skip, max_shift * ts, out, notes)


def save_estimation(result: Estimation, path: str | Path, force: bool = False) -> Path:
    """Write `result` to an HDF5 file, atomically (as results files are); see docs/estimate.md."""
    from frictionlab.results import write_hdf5

    result.path = write_hdf5(path, lambda f: _write(f, result), force)
    return result.path


def _write(f, result: Estimation) -> None:
    from frictionlab.results import versions

    s = result.source
    f.attrs.update(
        {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "frictionlab_version": versions()["frictionlab"],
            "created": datetime.now(UTC).isoformat(timespec="seconds"),
            "source": str(s.path),
            "source_kind": s.kind,
            "source_text": s.text,
            "sample_time": s.sample_time,
            "skip": result.skip,
            "max_lag": result.max_lag,
            "variants": json.dumps([e.variant.label for e in result.estimates]),
            "notes": json.dumps(result.notes),
            "versions": json.dumps(versions()),
        }
    )
    opts = {"compression": "gzip", "shuffle": True}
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


def load_estimation(path: str | Path) -> Estimation:
    """Read an estimate file (`save_estimation`) back: the record, every variant's estimate,
    internals and metrics, the notes. The inverse of `save_estimation` up to the source's
    `base` scenario data, which the file does not keep."""
    import h5py

    from frictionlab.results import _first_line, check_format
    from frictionlab.variants import parse_variant

    path = Path(path)
    if not path.is_file():
        raise UserError(f"{path}: no such estimate file")
    try:
        with h5py.File(path, "r") as f:
            check_format(f, path, FORMAT, FORMAT_VERSION, "estimate file")
            a = f.attrs
            time = f["time"][()]
            velocity = f["input/velocity"][()] if "velocity" in f["input"] else None
            source_path = Path(str(a["source"]))
            name = source_path.stem
            if str(a["source_kind"]) == "signal":  # named as `_signal_source` names it
                from frictionlab.config import read_own_yaml

                spec = read_own_yaml(str(a["source_text"]))
                name = str(spec.get("name") or name) if isinstance(spec, dict) else name
            source = Source(
                str(a["source_kind"]),
                source_path,
                name,
                time,
                f["input/position"][()],
                velocity,
                float(a["sample_time"]),
                text=str(a["source_text"]),
            )
            estimates = []
            for label in json.loads(a["variants"]):  # in the order they were given
                try:
                    variant = parse_variant(str(label))
                except UserError as err:
                    raise UserError(
                        f"{path}: unreadable estimate file (its variant {label!r}: "
                        f"{str(err).split(': ', 1)[-1]})"
                    ) from None
                slug = variant.slug
                ds = f["estimates"][slug]
                vhat = ds[()]
                group = f["internals"].get(slug, {})
                internals = {name: group[name][()] for name in group}
                meta = {
                    name: (
                        str(group[name].attrs.get("units", "")),
                        str(group[name].attrs.get("description", "")),
                    )
                    for name in group
                }
                bad = np.flatnonzero(~np.isfinite(vhat))
                estimates.append(
                    Estimate(
                        variant,
                        json.loads(ds.attrs["parameters"]),
                        vhat,
                        internals,
                        meta,
                        {k: float(ds.attrs[k]) for k in ("rms_error", "max_error", "lag")},
                        float(time[bad[0]]) if bad.size else None,
                    )
                )
            return Estimation(
                source,
                float(a["skip"]),
                float(a["max_lag"]),
                estimates,
                list(json.loads(a["notes"])),
                path,
            )
    except UserError:
        raise
    except (OSError, KeyError, ValueError, TypeError, RuntimeError, AttributeError) as err:
        raise UserError(
            f"{path}: unreadable estimate file ({err.__class__.__name__}: {_first_line(err)})"
        ) from None
