"""Results files (shared/spec/results.md): one HDF5 file per run, written atomically, read back.

The file is written to a temporary name in the target folder (it carries the writer's PID) and
renamed when complete, so a killed run never leaves a half file under the final name; temporaries
of writers that no longer run are removed by the next write in that folder.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
import platform
import re
import signal
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from frictionlab.component import Signal
from frictionlab.errors import UserError

if TYPE_CHECKING:
    import h5py

FORMAT, FORMAT_VERSION = "frictionlab-run", 1
# temporary files while a file is written: ".<name>.frictionlab-<pid>.part" (only these are ever
# removed as stale: a user's own ".notes.2024.part" is not ours)
PART = re.compile(r"^\..+\.frictionlab-(?P<pid>\d{1,10})\.part$")


def versions() -> dict[str, str]:
    """The versions that made a result."""
    import h5py
    import numba
    import pydantic
    import scipy

    import frictionlab

    return {
        "frictionlab": frictionlab.__version__,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": numba.__version__,
        "scipy": scipy.__version__,
        "h5py": h5py.__version__,
        "hdf5": h5py.version.hdf5_version,
        "pydantic": pydantic.__version__,
    }


@dataclass
class Run:
    """A simulated run: its scenario, status, metrics and thinned signals (name → array)."""

    scenario_text: str
    status: str = "running"
    diverged_at: float = math.nan
    diverged_reason: str = ""
    samples: int = 0
    wall_time: float = math.nan
    metrics: dict[str, float] = field(default_factory=dict)
    signals: dict[str, np.ndarray] = field(default_factory=dict)
    meta: dict[str, tuple[str, str]] = field(default_factory=dict)
    attrs: dict = field(default_factory=dict)
    path: Path | None = None
    rows: int = 0
    _record: np.ndarray | None = None
    _columns: dict[str, slice] = field(default_factory=dict)

    @classmethod
    def start(cls, scenario, signals: tuple[Signal, ...], record: np.ndarray) -> Run:
        """A run whose signals are views into the kernel's record matrix (filled as it runs)."""
        from frictionlab.config import scenario_text

        run = cls(scenario_text(scenario), _record=record)
        run._scenario = scenario
        col = 0
        for s in signals:
            run._columns[s.name] = (
                slice(col, col + s.width) if s.name == "weights" or s.width != 1 else col
            )
            run.meta[s.name] = (s.units, s.description)
            col += s.width
        run._view(record.shape[0])
        return run

    def _view(self, rows: int) -> None:
        self.signals = {name: self._record[:rows, c] for name, c in self._columns.items()}

    def finish(
        self, status: str, samples: int, diverged_at: float, metrics: dict, wall_time: float
    ):
        self.status, self.samples, self.diverged_at = status, samples, diverged_at
        self.metrics, self.wall_time = metrics, wall_time
        self._view(self.rows)

    @property
    def scenario(self):
        """The scenario that made this run (validated on first use)."""
        if getattr(self, "_scenario", None) is None:
            from frictionlab.config import scenario_from_text

            self._scenario = scenario_from_text(
                self.scenario_text, f"{self.path or 'run'}:scenario"
            )
        return self._scenario

    @property
    def diverged(self) -> bool:
        return self.status == "diverged"

    def summary(self) -> dict:
        """Status, divergence time, metrics and path: what `--json` prints."""
        clean = json_number
        return {
            "status": self.status,
            "diverged_at": clean(self.diverged_at),
            "diverged_reason": self.diverged_reason or None,
            "samples": self.samples,
            "metrics": {k: clean(v) for k, v in self.metrics.items()},
            "output": str(self.path) if self.path else None,
        }


def stamped_path(name: str, folder: str | Path = "runs", suffix: str = ".h5") -> Path:
    """<folder>/<name>-<YYYYMMDD-HHMMSS><suffix>, with -2, -3 … when that name is taken."""
    base = f"{name}-{datetime.now():%Y%m%d-%H%M%S}"
    path, i = Path(folder) / f"{base}{suffix}", 1
    while path.exists():
        i += 1
        path = Path(folder) / f"{base}-{i}{suffix}"
    return path


def default_path(name: str, folder: str | Path = "runs") -> Path:
    """The default results file of a run: runs/<name>-<YYYYMMDD-HHMMSS>.h5, never taken."""
    return stamped_path(name, folder)


def json_number(x):
    """A NaN or an infinity → None, for JSON (which has neither); anything else as it is."""
    return None if isinstance(x, float) and not math.isfinite(x) else x


def check_writable(path: Path, force: bool) -> None:
    """Fail before simulating if the result could not be saved under `path`."""
    path = Path(path)
    check_name_lengths(path)
    if path.is_dir():
        raise UserError(f"{path}: is a directory; give a file name for the results")
    if path.exists() and not force:
        raise UserError(f"{path}: exists; pass --force to overwrite it")
    folder = next((p for p in (path.parent, *path.parent.parents) if p.exists()), Path("."))
    if not folder.is_dir():
        raise UserError(f"{path}: cannot create the folder: {folder} is a file")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise UserError(f"{path}: cannot write in {folder} (permission denied)")


def check_name_lengths(path: Path) -> None:
    """A one-line error for a file or folder name the file system cannot hold (255 bytes), which
    would otherwise fail, as an OSError, at the first look at the path."""
    too_long = [part for part in Path(path).parts if len(part.encode()) > 255]
    if too_long:
        raise UserError(
            f"{too_long[0][:40]}…: a file or folder name of {len(too_long[0].encode())} "
            "bytes; the limit is 255"
        )


def part_path(path: Path) -> Path:
    """Where `path` is written before it is renamed: `.<name>.frictionlab-<pid>.part` in its
    folder (with a hash for the name when that would pass the file system's 255 bytes)."""
    tag = f".frictionlab-{os.getpid()}.part"
    name = path.name
    if len(f".{name}{tag}".encode()) > 255:
        name = hashlib.sha256(name.encode()).hexdigest()[:16]
    return path.parent / f".{name}{tag}"


def remove_stale_parts(folder: Path) -> None:
    """Delete the temporary files (`part_path`) in `folder` whose writing process is gone."""
    for part in folder.glob(".*.frictionlab-*.part"):
        m = PART.match(part.name)
        if m is None:
            continue
        try:
            os.kill(int(m["pid"]), 0)
        except ProcessLookupError:
            part.unlink(missing_ok=True)
        except (PermissionError, OverflowError, OSError):  # alive, or not a PID of this system
            pass


def write_hdf5(path: str | Path, write: Callable[[h5py.File], None], force: bool = False) -> Path:
    """Create the HDF5 file `path` with `write(file)`, atomically: a temporary file in the same
    folder, renamed when complete. An existing file is replaced only with `force`."""
    path = Path(path)
    check_writable(path, force)
    tmp = part_path(path)
    with _ctrl_c_after():
        _write_atomically(path, tmp, write, force)
    return path


@contextlib.contextmanager
def _ctrl_c_after():
    """Hold a Ctrl-C (SIGINT) until the block is done, then raise it: one that lands inside h5py's
    own clean-up is swallowed there, and the command would go on as if never interrupted. The
    write takes well under a second; the file it completes is kept."""
    if (
        threading.current_thread() is not threading.main_thread()
        or signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    ):  # a background job ignores it
        yield
        return
    caught = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        signal.signal(
            signal.SIGINT, previous if previous is not None else signal.default_int_handler
        )
    if caught:
        raise KeyboardInterrupt


def _write_atomically(path: Path, tmp: Path, write, force: bool) -> None:
    import h5py

    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        remove_stale_parts(path.parent)
        with h5py.File(tmp, "w") as f:
            write(f)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        if force:
            os.replace(tmp, path)
        else:
            try:
                os.link(tmp, path)  # atomic, and fails rather than overwrite
            except FileExistsError:
                raise UserError(f"{path}: exists; pass --force to overwrite it") from None
            except OSError:  # no hard links here: the check above is the guard
                os.replace(tmp, path)
    except OSError as err:  # disk full, permissions changed under us, …: one line, no traceback
        raise UserError(
            f"{path}: cannot write the results ({err.__class__.__name__}: {_first_line(err)})"
        ) from None
    finally:
        tmp.unlink(missing_ok=True)


def save_run(
    run: Run, path: str | Path, force: bool = False, compression: str | None = "gzip"
) -> Path:
    """Write `run` to `path` atomically; an existing file is replaced only with `force`."""
    run.path = write_hdf5(path, lambda f: _write(f, run, compression), force)
    return run.path


def _write(f, run: Run, compression: str | None) -> None:
    text = run.scenario_text
    f.attrs.update(
        {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "frictionlab_version": versions()["frictionlab"],
            "created": datetime.now(UTC).isoformat(timespec="seconds"),
            "scenario": text,
            "scenario_sha256": hashlib.sha256(text.encode()).hexdigest(),
            "status": run.status,
            "diverged_at": float(run.diverged_at),
            "diverged_reason": run.diverged_reason,
            "samples": int(run.samples),
            "wall_time": float(run.wall_time),
            "versions": json.dumps(versions()),
        }
    )
    opts = {"compression": compression, "shuffle": True} if compression else {}
    time = f.create_dataset("time", data=run.signals["time"], **opts)
    time.attrs.update({"units": "s", "description": run.meta["time"][1]})
    time.make_scale("time")
    group = f.create_group("signals")
    for name, values in run.signals.items():
        if name == "time":
            continue
        data = np.ascontiguousarray(values)
        ds = group.create_dataset(name, data=data, **(opts if data.size else {}))
        ds.attrs.update({"units": run.meta[name][0], "description": run.meta[name][1]})
        ds.dims[0].attach_scale(time)
    metrics = f.create_group("metrics")
    metrics.attrs.update({k: np.float64(v) for k, v in run.metrics.items()})


def _first_line(err: Exception) -> str:
    """HDF5 errors span lines; the first one says what went wrong."""
    return (str(err).strip().splitlines() or [""])[0].rstrip(" (,")


def _ordered(metrics: dict[str, float]) -> dict[str, float]:
    """Metrics in the order of simulation.md (HDF5 lists attributes alphabetically)."""
    from frictionlab.metrics import UNITS

    rank = {k: i for i, k in enumerate(UNITS)}
    return dict(sorted(metrics.items(), key=lambda kv: (rank.get(kv[0], len(rank)), kv[0])))


def file_format(path: str | Path) -> str | None:
    """The `format` attribute of an HDF5 file ("frictionlab-run", "frictionlab-estimate"), or None
    for a file that is not HDF5 or has none (and for a path that is not a file)."""
    import h5py

    try:
        with h5py.File(path, "r") as f:
            value = f.attrs.get("format")
    except (OSError, ValueError):
        return None
    return (
        value.decode() if isinstance(value, bytes) else (str(value) if value is not None else None)
    )


def check_format(f, path, format_: str, newest: int, what: str) -> int:
    """The format_version of the open HDF5 file `f`, if it is a `format_` file of a version this
    frictionlab reads (≤ `newest`); else a UserError naming `what` and the fix."""
    found = f.attrs.get("format")
    if found != format_:
        others = {
            "frictionlab-run": "a results file of `frictionlab run`",
            "frictionlab-estimate": "an estimate file of `frictionlab estimate` "
            "(`frictionlab view` opens it)",
        }
        if found in others:
            raise UserError(f"{path}: is {others[found]}, not a {what}")
        raise UserError(f"{path}: not a frictionlab {what} (no format = {format_!r})")
    version = int(f.attrs["format_version"])
    if version > newest:
        raise UserError(
            f"{path}: format_version {version} is newer than this frictionlab "
            f"reads ({newest}); upgrade frictionlab"
        )
    return version


def _check_shapes(path, signals: dict[str, np.ndarray]) -> None:
    """Every signal has one row per /time entry; the core ones (`kernel.CORE_COLUMNS`) are there
    and one-dimensional. Anything else is a damaged file, said in one line."""
    from frictionlab.kernel import CORE_COLUMNS

    rows = signals["time"].shape
    for name in CORE_COLUMNS:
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
    if not path.exists():
        raise UserError(f"{path}: no such results file")
    if path.is_dir():
        raise UserError(f"{path}: is a directory, not a results file")
    try:
        with h5py.File(path, "r") as f:
            check_format(f, path, FORMAT, FORMAT_VERSION, "results file")
            run = Run(
                scenario_text=str(f.attrs["scenario"]),
                status=str(f.attrs["status"]),
                diverged_at=float(f.attrs["diverged_at"]),
                samples=int(f.attrs["samples"]),
                diverged_reason=str(f.attrs.get("diverged_reason", "")),
                wall_time=float(f.attrs["wall_time"]),
                path=path,
                metrics=_ordered({k: float(v) for k, v in f["metrics"].attrs.items()}),
                attrs={k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()},
            )
            run.signals["time"] = f["time"][()]
            run.meta["time"] = ("s", str(f["time"].attrs.get("description", "")))

            def collect(name, obj):
                if isinstance(obj, h5py.Dataset):
                    run.signals[name] = obj[()]
                    run.meta[name] = (
                        str(obj.attrs.get("units", "")),
                        str(obj.attrs.get("description", "")),
                    )

            f["signals"].visititems(collect)
            run.rows = len(run.signals["time"])
            _check_shapes(path, run.signals)
    except UserError:
        raise
    except (OSError, KeyError, ValueError, TypeError, RuntimeError, AttributeError) as err:
        raise UserError(
            f"{path}: unreadable results file ({err.__class__.__name__}: {_first_line(err)})"
        ) from None
    return run
