"""Writing files so that no result is ever lost: checks before work, temporary names, renames.

A file is written to a temporary name in its folder, `.<name>.frictionlab-<pid>.part`, and renamed
when complete, so a killed writer never leaves a half file under the final name; the temporaries
of writers that no longer run are removed by the next write in that folder (only these: a user's
own `.notes.2024.part` is not ours). An existing file is replaced only when asked (`force`).
"""

from __future__ import annotations

import contextlib
import hashlib
import logging
import os
import re
import signal
import threading
from collections.abc import Callable, Iterator
from datetime import datetime
from pathlib import Path

from frictionlab.errors import UserError
from frictionlab.events import emit, enabled

log = logging.getLogger(__name__)
PART = re.compile(r"^\..+\.frictionlab-(?P<pid>\d{1,10})\.part$")
NAME_LIMIT = 255  # bytes in a file or folder name (every common file system)


def stamped_path(name: str, folder: str | Path = "runs", suffix: str = ".h5") -> Path:
    """<folder>/<name>-<YYYYMMDD-HHMMSS><suffix>, with -2, -3 … when that name is taken."""
    base = f"{name}-{datetime.now():%Y%m%d-%H%M%S}"
    path, i = Path(folder) / f"{base}{suffix}", 1
    while path.exists():
        i += 1
        path = Path(folder) / f"{base}-{i}{suffix}"
    return path


def check_name_lengths(path: str | Path) -> None:
    """A one-line error for a file or folder name the file system cannot hold (255 bytes), which
    would otherwise fail, as an OSError, at the first look at the path."""
    too_long = [part for part in Path(path).parts if len(part.encode()) > NAME_LIMIT]
    if too_long:
        raise UserError(
            f"{too_long[0][:40]}…: a file or folder name of {len(too_long[0].encode())} "
            f"bytes; the limit is {NAME_LIMIT}"
        )


def check_writable(path: str | Path, force: bool, what: str = "results") -> None:
    """Fail before any work if a file could not be written under `path`."""
    path = Path(path)
    check_name_lengths(path)
    if path.is_dir():
        raise UserError(f"{path}: is a directory; give a file name for the {what}")
    if path.exists() and not force:
        raise UserError(f"{path}: exists; pass --force to overwrite it")
    folder = next((p for p in (path.parent, *path.parent.parents) if p.exists()), Path("."))
    if not folder.is_dir():
        raise UserError(f"{path}: cannot create the folder: {folder} is a file")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise UserError(f"{path}: cannot write in {folder} (permission denied)")


def part_path(path: Path) -> Path:
    """Where `path` is written before it is renamed: `.<name>.frictionlab-<pid>.part` in its
    folder (with a hash for the name when that would pass the file system's 255 bytes)."""
    tag = f".frictionlab-{os.getpid()}.part"
    name = path.name
    if len(f".{name}{tag}".encode()) > NAME_LIMIT:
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


@contextlib.contextmanager
def ctrl_c_after() -> Iterator[None]:
    """Hold a Ctrl-C (SIGINT) until the block is done, then raise it: one that lands inside a
    library's own clean-up (h5py's) is swallowed there, and the command would go on as if never
    interrupted. Writes take well under a second; the file the block completes is kept."""
    if (
        threading.current_thread() is not threading.main_thread()
        or signal.getsignal(signal.SIGINT) is signal.SIG_IGN  # a background job ignores it
    ):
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


def first_line(err: BaseException) -> str:
    """The first line of an error's text (HDF5's span many)."""
    return (str(err).strip().splitlines() or [""])[0].rstrip(" (,")


def write_atomically(
    path: str | Path, write: Callable[[Path], None], force: bool = False, what: str = "results"
) -> Path:
    """Create `path` with `write(temporary_path)`: the file appears under its name complete or not
    at all. An existing file is replaced only with `force`; a Ctrl-C during the write is held
    until it is done (`ctrl_c_after`)."""
    path = Path(path)
    check_writable(path, force, what)
    tmp = part_path(path)
    with ctrl_c_after():
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            remove_stale_parts(path.parent)
            write(tmp)
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)  # as an ordinary new file (mkstemp's would be 0600)
            _rename(tmp, path, force)
        except OSError as err:  # disk full, permissions changed under us, …: one line
            raise UserError(
                f"{path}: cannot write the {what} ({err.__class__.__name__}: {first_line(err)})"
            ) from None
        finally:
            tmp.unlink(missing_ok=True)
    written(path, what)
    return path


def written(path: Path, kind: str) -> None:
    """Record the event file_written: the file's path, size and sha256 (read back only when a
    log listens: a few seconds a gigabyte)."""
    if not enabled(log):
        return
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        while block := f.read(1 << 20):
            digest.update(block)
    size = path.stat().st_size
    emit(log, "file_written", path=str(path), size=size, sha256=digest.hexdigest(), kind=kind)


def _rename(tmp: Path, path: Path, force: bool) -> None:
    if force:
        os.replace(tmp, path)
        return
    try:
        os.link(tmp, path)  # atomic, and fails rather than overwrite
    except FileExistsError:
        raise UserError(f"{path}: exists; pass --force to overwrite it") from None
    except OSError:  # no hard links here: the check before the work is the guard
        os.replace(tmp, path)
