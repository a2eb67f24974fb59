"""The study of a tuning: optuna's SQLite storage (a real database), shared, resumed, recovered.

`--study FILE` is an SQLite database (or an SQLAlchemy URL such as postgresql://…, for machines
that share a server). It holds one optuna study named STUDY_NAME whose user attributes say what
it tunes (`identity`: the base scenario, the parameters, the objective, seeds and horizons); a
file of another tuning is refused. Any number of processes may work on it at once:

- **Counting.** `--trials N` is the number of COMPLETE trials the study should reach. A process
  asks for a trial only while COMPLETE + RUNNING + WAITING < N, inside an exclusive lock on
  `FILE.lock` (fcntl), so that two processes on one machine never ask for the same last trial.
- **Ownership.** A trial is owned by the process that asked for it (host, pid and the process's
  start time, so that a re-used pid is not taken for the owner), which records optuna's heartbeat
  for it every HEARTBEAT seconds while its runs go on.
- **Recovery** (`recover`, before each generation and while waiting): a RUNNING trial whose owner
  is a process of this machine that is gone (kill -9), or whose heartbeat is older than GRACE
  seconds (another machine), is failed — once: optuna's state change is atomic, so of two
  processes recovering it one wins — and a WAITING copy with the same parameters is queued
  (`requeue`), carrying the runs the failed trial had finished (each run is recorded in its trial
  as it comes back). Its next asker runs only the missing runs. A Ctrl-C does the same at once
  for the process's own trials.

So a killed tuning loses the runs in flight only, and no trial is counted twice: the failed
trial stays FAIL (optuna's record of what happened) and the copy completes in its place.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import os
import socket
import sqlite3
import sys
import threading
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import optuna
import sqlalchemy
from optuna.trial import FrozenTrial, TrialState

try:
    import fcntl
except ImportError:  # not POSIX: no lock file (module docstring)
    fcntl = None  # type: ignore[assignment]

from frictionlab.base.errors import UserError

STUDY_NAME = "frictionlab-tune"
IDENTITY, OWNER, RETRY_OF, RUN = "frictionlab.identity", "frictionlab.owner", "retry_of", "run:"
CONFIRMED = "frictionlab.confirmed"
HEARTBEAT = 5  # [s] between heartbeats of a running trial (optuna takes whole seconds)
GRACE = 30  # [s] without a heartbeat before a trial of another machine is taken for dead
SQLITE_TIMEOUT = 60  # [s] a writer waits this long for another's lock before giving up
CREATION_ATTEMPTS = 3  # opening a database whose tables another connection was creating

log = logging.getLogger(__name__)


def quiet_optuna() -> None:
    """optuna says nothing on its own (frictionlab prints one line per event): its logger above
    warnings, not propagated, and its experimental-feature warnings off."""
    optuna.logging.set_verbosity(optuna.logging.ERROR)
    optuna.logging.disable_default_handler()
    logging.getLogger("optuna").propagate = False
    logging.getLogger("alembic").setLevel(logging.WARNING)
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    warnings.filterwarnings("ignore", message="Heartbeat of storage is supposed to be used")


def default_study(name: str, identity: dict, folder: str | Path = "runs") -> Path:
    """runs/tune-<name>-<8 hex digits of the identity>.db: the same tuning finds its own file."""
    digest = hashlib.sha256(json.dumps(identity, sort_keys=True).encode()).hexdigest()[:8]
    return Path(folder) / f"tune-{name}-{digest}.db"


def is_url(study: str | Path) -> bool:
    return "://" in str(study)


def storage_url(study: str | Path) -> str:
    return str(study) if is_url(study) else f"sqlite:///{Path(study).resolve()}"


def _check_file(path: Path) -> None:
    """A study's file: a regular SQLite file in a writable folder (created if missing). Its
    header is read by SQLite itself, never by open() and close(): closing any descriptor of the
    file drops every POSIX lock this process holds on it, and SQLite connections of this process
    that it was guarding then read and checkpoint a stale log (lost commits)."""
    if path.is_dir():
        raise UserError(f"--study {path}: is a directory; give the study's database file")
    if path.exists():
        if not path.is_file():
            raise UserError(f"--study {path}: not a regular file")
        try:
            with contextlib.closing(
                sqlite3.connect(f"{path.resolve().as_uri()}?mode=ro", uri=True)
            ) as db:
                db.execute("PRAGMA schema_version").fetchone()
        except sqlite3.DatabaseError:
            raise UserError(
                f"--study {path}: not an SQLite database (a study of frictionlab tune)"
            ) from None
    elif not path.parent.is_dir():
        if path.parent.exists():
            raise UserError(f"--study {path}: {path.parent} is not a folder")
        path.parent.mkdir(parents=True, exist_ok=True)
    if not os.access(path.parent, os.W_OK):
        raise UserError(f"--study {path}: {path.parent} is not writable")


def storage(study: str | Path, heartbeat: int = HEARTBEAT, grace: int = GRACE):
    """optuna's RDB storage of `study` (created if new), with heartbeats; a stale trial is
    requeued with the runs it had finished."""
    quiet_optuna()
    kwargs: dict[str, Any] = {}
    if not is_url(study):
        _check_file(Path(study))
        kwargs = {"connect_args": {"timeout": SQLITE_TIMEOUT}}
    try:
        for attempt in range(CREATION_ATTEMPTS):
            try:
                rdb = optuna.storages.RDBStorage(
                    storage_url(study),
                    engine_kwargs=kwargs,
                    heartbeat_interval=heartbeat,
                    grace_period=grace,
                    heartbeat_stale_trial_callback=requeue,
                )
                break
            except sqlalchemy.exc.SQLAlchemyError as err:
                if attempt + 1 == CREATION_ATTEMPTS or not _created_meanwhile(err):
                    raise
    except Exception as err:  # sqlalchemy's errors: a bad URL, a missing driver, a bad file
        first = str(err).splitlines()[0] if str(err) else err.__class__.__name__
        raise UserError(f"--study {study}: cannot open it as a study ({first})") from None
    if not is_url(study):
        sqlalchemy.event.listen(rdb.engine, "connect", _write_ahead)
        rdb.engine.dispose()  # the connections made so far did not have it
    return rdb


def _created_meanwhile(err: Exception) -> bool:
    """Whether opening a new database failed because another connection created its tables at
    the same moment (another process opening it outside FILE.lock, such as a reader of the
    study): the tables are there now, and opening it again finds them."""
    text = str(err)
    return isinstance(err, sqlalchemy.exc.IntegrityError) or "already exists" in text


def _write_ahead(connection, record) -> None:
    """SQLite's write-ahead log, synced at checkpoints: a commit costs microseconds instead of
    an fsync (~6 ms here, 25 a trial), and a killed process loses nothing it committed (the
    operating system keeps the log; only a power cut can take the last commits, never the
    database's consistency). Not for a database on a network file system: use a server URL."""
    cursor = connection.cursor()
    cursor.execute("PRAGMA journal_mode=WAL")
    cursor.execute("PRAGMA synchronous=NORMAL")
    cursor.close()


def open_study(study: str | Path, identity: dict, sampler, force: bool = False, **kw):
    """(the study in `study` for this tuning, whether this call created it): created when new
    (with `force`, a study of another tuning there is deleted first); one of another tuning is
    refused."""
    if not is_url(study):
        _check_file(Path(study))  # before the lock file is made beside it
    with lock(study):
        store = storage(study, **kw)
        names = [s.study_name for s in optuna.study.get_all_study_summaries(store)]
        if STUDY_NAME in names:
            found = optuna.load_study(study_name=STUDY_NAME, storage=store, sampler=sampler)
            theirs = found.user_attrs.get(IDENTITY)
            if theirs == identity:
                return found, False
            if not force:
                raise UserError(
                    f"--study {study}: a study of another tuning ({_difference(theirs, identity)}); "
                    "give another --study, or --force to start it over"
                )
            optuna.delete_study(study_name=STUDY_NAME, storage=store)
        created = optuna.create_study(
            study_name=STUDY_NAME, storage=store, sampler=sampler, direction="minimize"
        )
        created.set_user_attr(IDENTITY, identity)
        return created, True


def _difference(theirs: Any, ours: dict) -> str:
    if not isinstance(theirs, dict):
        return "not made by frictionlab tune"
    for key in ("scenario", "params", "objective", "seeds", "horizons"):
        if theirs.get(key) != ours.get(key):
            return f"its {key} differ"
    return "its settings differ"


@contextlib.contextmanager
def lock(study: str | Path) -> Iterator[None]:
    """An exclusive lock on `FILE.lock` beside an SQLite study (nothing for a URL: the server's
    transactions are all there is)."""
    if is_url(study) or fcntl is None:
        yield
        return
    path = Path(str(study) + ".lock")
    if not path.parent.is_dir() and not path.parent.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("a") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


# ---------------------------------------------------------------- who owns a trial


def _start_time(pid: int) -> str | None:
    """The start time of process `pid` (Linux: /proc/PID/stat field 22, in clock ticks since
    boot); None where it cannot be read."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return stat.rsplit(")", 1)[1].split()[19]


def me() -> str:
    """This process, as an owner: host:pid:start time."""
    return f"{socket.gethostname()}:{os.getpid()}:{_start_time(os.getpid()) or ''}"


def alive(owner: str) -> bool | None:
    """Whether the owner process runs: True or False on this machine, None on another (or when
    this system cannot tell)."""
    host, _, rest = owner.partition(":")
    pid_text, _, started = rest.partition(":")
    if host != socket.gethostname() or not pid_text.isdigit():
        return None
    pid = int(pid_text)
    if sys.platform.startswith("linux") and started:
        return _start_time(pid) == started
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


@dataclass
class Recovered:
    """A trial found orphaned and failed, and the copy queued in its place."""

    number: int
    runs: int
    why: str


def recover(study) -> list[Recovered]:
    """Fail the orphaned trials of `study` and queue copies (see the module docstring)."""
    found: list[Recovered] = []
    before = {t.number for t in study.get_trials(deepcopy=False, states=(TrialState.FAIL,))}
    optuna.storages.fail_stale_trials(study)  # calls `requeue` for each it fails
    for t in study.get_trials(deepcopy=False, states=(TrialState.FAIL,)):
        if t.number not in before:
            found.append(Recovered(t.number, len(runs_of(t)), "no heartbeat for too long"))
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        owner = t.system_attrs.get(OWNER)
        if owner is None or alive(owner) is not False:
            continue
        if fail(study, t):
            found.append(Recovered(t.number, len(runs_of(t)), "its process is gone"))
    return found


def fail(study, trial: FrozenTrial) -> bool:
    """Fail a RUNNING trial and queue its copy; False when another process did it first."""
    try:
        if not study._storage.set_trial_state_values(trial._trial_id, state=TrialState.FAIL):
            return False
    except optuna.exceptions.UpdateFinishedTrialError:
        return False
    requeue(study, study._storage.get_trial(trial._trial_id))
    return True


def requeue(study, failed: FrozenTrial) -> None:
    """Queue a WAITING copy of `failed`: its parameters, the runs it finished, and where it came
    from (RETRY_OF: the first trial of the chain)."""
    runs = runs_of(failed)
    study.add_trial(
        optuna.trial.create_trial(
            state=TrialState.WAITING,
            params=failed.params,
            distributions=failed.distributions,
            user_attrs={**{RUN + k: v for k, v in runs.items()}},
            system_attrs={RETRY_OF: failed.system_attrs.get(RETRY_OF, failed.number)},
        )
    )


def runs_of(trial: FrozenTrial) -> dict[str, dict]:
    """The runs a trial has recorded: run key → outcome."""
    return {k[len(RUN) :]: v for k, v in trial.user_attrs.items() if k.startswith(RUN)}


class Heartbeats:
    """A thread that records optuna's heartbeat of this process's running trials."""

    def __init__(self, study):
        self.study, self.trials = study, set()
        self.stop_event = threading.Event()
        self.interval = study._storage.get_heartbeat_interval() or HEARTBEAT
        self.thread = threading.Thread(target=self._beat, name="tune-heartbeat", daemon=True)

    def __enter__(self) -> Heartbeats:
        self.thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self.stop_event.set()
        self.thread.join()

    def add(self, trial_id: int) -> None:
        self.study._storage.record_heartbeat(trial_id)
        self.trials.add(trial_id)

    def discard(self, trial_id: int) -> None:
        self.trials.discard(trial_id)

    def _beat(self) -> None:
        while not self.stop_event.wait(self.interval):
            for trial_id in list(self.trials):
                with contextlib.suppress(Exception):  # a busy database: the next beat
                    self.study._storage.record_heartbeat(trial_id)
