"""Records of force and position, what `frictionlab identify` fits a friction model to
(docs/friction.md, "Identification"), read from a CSV file or a results file.

- a CSV with a time [s], a force [N] and a position [m] column (named by the caller; default
  `time`, `force`, `position`), rows at a constant sample time;
- a results file (.h5) of an open-loop drive run (docs/model.md §11): /time, the force on the
  contact — `applied_force` when the run had an actuator, else `control` (for a velocity drive
  that is the friction force the drive applies) — and the measured position
  /signals/position_measured (what the sensor chain read). Its scenario gives the plant's mass.

The time stamps must increase at a constant step (within RTOL of the median): one line naming the
file and the line (or row) where they do not, exit status 2.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from frictionlab.base.errors import UserError
from frictionlab.base.tables import read_table
from frictionlab.store.files import write_atomically
from frictionlab.store.results import load_run

RTOL = 1e-3  # a time step off the median by more than this fraction is irregular


@dataclass
class ForceRecord:
    """A record: times [s], the force on the contact [N], the measured position [m]."""

    path: Path
    time: np.ndarray
    force: np.ndarray
    position: np.ndarray
    sample_time: float
    mass: float | None = None  # the plant's mass [kg], when the file says it
    drive: str = ""  # the drive of a results file's run (force-drive, velocity-drive, …)


def _step(path: Path, t: np.ndarray, where) -> float:
    if t.size < 3:
        raise UserError(f"{path}: {t.size} sample(s); a record needs at least three")
    dt = np.diff(t)
    step = float(np.median(dt))
    bad = np.flatnonzero(~(np.abs(dt - step) <= RTOL * step))
    if step <= 0 or bad.size:
        i = int(bad[0]) if bad.size else 0
        raise UserError(
            f"{path}:{where(i + 1)}: time {t[i + 1]:.9g} s after {t[i]:.9g} s; a record's "
            f"samples must be equally spaced (median step {step:.6g} s)"
        )
    return step


def record_of(run, path: str | Path = "") -> ForceRecord:
    """The record of a run (in memory or read from its results file): its force on the contact
    and its measured position (module doc)."""
    path = Path(path)
    s = run.signals
    force = s["applied_force"] if "applied_force" in s else s["control"]
    t = s["time"]
    ts = _step(path, t, lambda i: f"row {i}")
    if run.scenario.output.every != 1:
        ts = run.scenario.simulation.sample_time * run.scenario.output.every
    return ForceRecord(
        path,
        t,
        np.asarray(force, dtype=float),
        np.asarray(s["position_measured"], dtype=float),
        ts,
        run.scenario.plant.mass,
        run.scenario.controller.kind_key,
    )


def load_force_record(
    path: str | Path,
    *,
    time_column: str = "time",
    force_column: str = "force",
    position_column: str = "position",
) -> ForceRecord:
    """The record in `path` (a CSV or a results file, by its suffix)."""
    path = Path(path)
    if path.suffix in (".h5", ".hdf5"):
        return record_of(load_run(path), path)
    table = read_table(path, [time_column, force_column, position_column])
    t = table.columns[time_column]
    ts = _step(path, t, lambda i: table.lines[i])
    return ForceRecord(path, t, table.columns[force_column], table.columns[position_column], ts)


def write_force_record(path: str | Path, record: ForceRecord, force: bool = False) -> Path:
    """The record as a CSV of time, force, position (full precision), written atomically."""
    rows = np.column_stack([record.time, record.force, record.position])

    def write(tmp: Path) -> None:
        np.savetxt(tmp, rows, delimiter=",", header="time,force,position", comments="", fmt="%.17g")

    return write_atomically(path, write, force, "record")


def quantum(position: np.ndarray) -> float:
    """The smallest step of a position record [m] (its encoder's resolution when it was
    quantised; 0 when no two samples differ)."""
    steps = np.abs(np.diff(position))
    steps = steps[steps > 0]
    return float(steps.min()) if steps.size else 0.0


def with_force_noise(record: ForceRecord, std: float, seed: int) -> ForceRecord:
    """The record with white Gaussian noise of `std` [N] added to its force (a force sensor's),
    drawn from numpy PCG64(`seed`)."""
    rng = np.random.Generator(np.random.PCG64(seed))
    noisy = record.force + std * rng.standard_normal(record.force.size)
    return ForceRecord(
        record.path,
        record.time,
        noisy,
        record.position,
        record.sample_time,
        record.mass,
        record.drive,
    )
