"""An index of the results files under a folder (`frictionlab runs`): one entry per file, read from
its attributes (no signal data: `results.peek`, 3–5 ms a file), filtered by the stored scenario's
values, sorted by a metric. A file that cannot be read is an entry that says why, never an error.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

from frictionlab.base.errors import UserError
from frictionlab.base.formatting import flatten, jsonable, sample_time
from frictionlab.loop.metrics import UNITS
from frictionlab.model.registry import ESTIMATORS
from frictionlab.scenario.loading import load_yaml, own_yaml
from frictionlab.scenario.variants import Variant
from frictionlab.store import bounded
from frictionlab.store.hdf5 import file_format
from frictionlab.store.results import FORMAT, peek

KEY_METRICS = ("rms_error", "rms_error_steady", "rms_velocity_error", "control_variation")
SORT_KEYS = ("file", "created", "wall_time", "diverged_at")  # besides the metrics


@dataclass
class Entry:
    """One file: where it is, what made it, how it ended (or why it cannot be read)."""

    path: Path
    file: str  # as listed: relative to the folder
    format: str = "frictionlab-run"
    created: str = ""
    scenario: str = ""  # its name
    estimator: str = ""  # kind:key=value,… of the fields off the kind's defaults
    noise: dict = field(default_factory=dict)  # the stored noise section (std [m], seed)
    status: str = ""
    diverged_at: float = math.nan
    metrics: dict[str, float] = field(default_factory=dict)
    wall_time: float = math.nan
    problem: str | None = None  # why it could not be read
    data: dict = field(default_factory=dict)  # the stored scenario as plain data

    def summary(self) -> dict:
        out = {k: v for k, v in vars(self).items() if k not in ("path", "data")}
        out["diverged_at"] = sample_time(self.diverged_at)
        return jsonable(out)


@cache
def estimator_defaults(kind: str) -> dict:
    """The fields of the registered estimator `kind` at their defaults, as JSON data ({} for a
    kind not registered here)."""
    try:
        return ESTIMATORS.get(kind)().model_dump(mode="json")
    except Exception:  # not registered here (a plugin's): no defaults to leave out, all shown
        return {}


def estimator_label(section: Any) -> str:
    """`kind:key=value,…` with the fields that differ from the kind's defaults (as compare's
    variants are written), `kind` alone when none does."""
    if not isinstance(section, dict):
        return str(section)
    kind = str(section.get("kind", "adaptive"))
    default = (
        flatten(estimator_defaults(kind)) if estimator_defaults(kind) else {}
    )  # unknown kind: every field
    missing = object()
    params = {
        k: v for k, v in flatten(section).items() if k != "kind" and default.get(k, missing) != v
    }
    return Variant(kind, dict(sorted(params.items()))).label


def read_entry(path: Path, folder: Path) -> Entry:
    """The entry of one file (its `problem` says why it cannot be read)."""
    entry = Entry(path, path.relative_to(folder).as_posix())
    try:
        run = peek(path)
        data = own_yaml(run.scenario_text, "scenario")
    except UserError as err:
        found = file_format(path)  # another frictionlab file (an estimate's) is not a problem
        if found is not None and found != FORMAT and found.startswith("frictionlab-"):
            entry.format, entry.status = found, f"({found.removeprefix('frictionlab-')} file)"
            return entry
        entry.format, entry.problem = "", str(err).removeprefix(f"{path}: ")
        entry.status = "unreadable"
        return entry
    entry.data = data if isinstance(data, dict) else {}
    entry.created = str(run.attrs.get("created", ""))
    entry.scenario = str(entry.data.get("name", ""))
    entry.estimator = estimator_label(entry.data.get("estimator"))
    noise = entry.data.get("noise")
    entry.noise = noise if isinstance(noise, dict) else {}
    entry.status, entry.diverged_at = run.status, run.diverged_at
    entry.metrics, entry.wall_time = run.metrics, run.wall_time
    return entry


def _unreadable(path: Path, folder: Path, err: UserError) -> Entry:
    entry = Entry(path, path.relative_to(folder).as_posix(), format="", status="unreadable")
    entry.problem = str(err).removeprefix(f"{path}: ")
    return entry


def parse_where(assignments: Iterable[str]) -> list[tuple[tuple[str, ...], Any]]:
    """`dotted.path=value` (the value read as YAML) → (keys, value)."""
    out = []
    for assignment in assignments:
        dotted, eq, text = assignment.partition("=")
        keys = tuple(k.strip() for k in dotted.split("."))
        if not eq or not all(keys):
            raise UserError(f"--where {assignment}: expected dotted.path=value")
        try:
            value = load_yaml(text, f"--where {assignment}") if text.strip() else None
        except Exception:
            raise UserError(
                f"--where {assignment}: the value is not a YAML scalar or list"
            ) from None
        out.append((keys, value))
    return out


def _same(wanted: Any, stored: Any) -> bool:
    """YAML values alike: numbers by value (1000 is 1000.0), `true` the kind "true"."""
    number = (int, float)
    if isinstance(wanted, number) and isinstance(stored, number):
        if isinstance(wanted, bool) or isinstance(stored, bool):
            return wanted is stored
        return float(wanted) == float(stored)
    if isinstance(wanted, bool) and isinstance(stored, str):
        return str(wanted).lower() == stored
    if isinstance(wanted, list) and isinstance(stored, list):
        return len(wanted) == len(stored) and all(map(_same, wanted, stored))
    return wanted == stored


def matches(entry: Entry, keys: tuple[str, ...], value: Any) -> bool:
    """Whether the stored scenario has `value` at `keys` (`status`: the run's status)."""
    if keys == ("status",):
        return entry.status == value
    node: Any = entry.data
    for key in keys:
        if not isinstance(node, dict) or key not in node:
            return False
        node = node[key]
    return _same(value, node)


def sort_value(entry: Entry, key: str) -> tuple:
    """An ascending order for `key`: missing and NaN last."""
    value: Any = entry.metrics.get(key, math.nan) if key not in SORT_KEYS else getattr(entry, key)
    if (isinstance(value, float) and math.isnan(value)) or value in ("", None):
        return (1, 0.0)
    return (0, value)


def index(
    folder: str | Path = "runs", where: Iterable[str] = (), sort: str | None = None
) -> list[Entry]:
    """Every results file under `folder` (its subfolders too: compare's), as entries; `where`
    keeps those whose stored scenario matches every `PATH=VALUE`; `sort` orders by a metric
    (or file, created, wall_time, diverged_at), ascending; by default by created, then file."""
    folder = Path(folder)
    if not folder.is_dir():
        raise UserError(
            f"{folder}: no such folder" if not folder.exists() else f"{folder}: not a folder"
        )
    conditions = parse_where(where)
    if sort is not None and sort not in UNITS and sort not in SORT_KEYS:
        raise UserError(
            f"--sort {sort}: expected a metric ({', '.join(UNITS)}) or one of {', '.join(SORT_KEYS)}"
        )
    paths = sorted(p for p in folder.rglob("*") if p.suffix in (".h5", ".hdf5") and p.is_file())
    entries = [
        found if isinstance(found, Entry) else _unreadable(p, folder, found)
        for p, found in bounded.each(lambda p: read_entry(p, folder), paths, "results file")
    ]  # each file read bounded in time and memory: one that hangs libhdf5 is an entry too
    kept = [
        e for e in entries if e.problem is not None or all(matches(e, k, v) for k, v in conditions)
    ]
    kept.sort(key=lambda e: (e.problem is not None, sort_value(e, sort or "created"), e.file))
    return kept
