"""Runs in the Rerun viewer (rerun-sdk 0.41): entity layout, styles, blueprint, streams.

Layout, signal first so that one view overlays every run: the results-file signal `/signals/<name>`
of the run labelled `<run>` is the entity `/signals/<name>/<run>` (scalars on the duration timeline
`time` [s]; `weights` has n columns), and `/scenario/<run>` is a markdown text (scenario, status,
metrics). A run's label is its scenario name and estimator kind ("paper adaptive"), with " #2", " #3"
when equal; `<run>` is that label as a path part ("paper-adaptive-2").

Rows go out column-wise (`send_columns`, one call per signal and chunk), styles once as static.
rerun is imported only by the functions that log, never by `import frictionlab`.
"""

from __future__ import annotations

import os
import re
import socket
import sys
import time
import uuid
from pathlib import Path
from urllib.parse import urlsplit

import numpy as np

from frictionlab.errors import UserError

DEFAULT_URL = "rerun+http://127.0.0.1:9876/proxy"
SPAWN_PORT = 9876
LIVE_CHUNK_SECONDS = 5.0  # simulated time per chunk streamed to a viewer [s]
VIEWER_FLUSH_SECONDS = 0.5  # wall time between waits for the viewer (which is how its loss shows)
NO_DISPLAY = ("no display to open a Rerun viewer on (DISPLAY and WAYLAND_DISPLAY are unset); "
              "save a recording with --rrd FILE and open it where there is one: rerun FILE")
# symbol and role of each signal (the role picks the colour)
SERIES = {
    "position": ("y", "truth"), "position_ref": ("y_d", "reference"),
    "position_measured": ("y_m", "measured"), "velocity": ("v", "truth"),
    "velocity_estimate": ("v_hat", "estimate"), "velocity_ref": ("y_d'", "reference"),
    "control": ("u", "truth"), "friction": ("F", "truth"), "friction_estimate": ("F_hat", "estimate"),
    "bristle": ("z", "truth"), "bristle_estimate": ("z_hat", "estimate"), "weights": ("k_hat", "truth"),
    "estimator/theta": ("theta_T", "truth"), "estimator/epsilon": ("epsilon_T", "truth"),
    "estimator/filter_error": ("e_T", "truth"),
}  # ASCII: the viewer's font clips accents over capitals (F̂)
ROLE = {"truth": (31, 119, 180), "estimate": (255, 127, 14), "reference": (150, 150, 150),
        "measured": (31, 119, 180)}
PALETTE = [(31, 119, 180), (214, 39, 40), (44, 160, 44), (148, 103, 189), (255, 127, 14),
           (140, 86, 75), (227, 119, 194), (23, 190, 207), (188, 189, 34), (127, 127, 127)]
# the paper's figures (left column), then the side panels
FIGURES = [("position: y, y_d", ["position", "position_ref"]),
           ("velocity: v, v_hat", ["velocity", "velocity_estimate", "velocity_ref"]),
           ("control: u", ["control"]), ("friction: F, F_hat", ["friction", "friction_estimate"])]
SIDE = [("adaptive weights: k_hat", ["weights"]), ("bristle: z, z_hat", ["bristle", "bristle_estimate"]),
        ("measured position: y_m", ["position_measured"])]


def _rerun():
    # rerun's own Rust log lines would repeat the one line we print when a viewer goes away
    os.environ.setdefault("RUST_LOG", "off")
    import rerun

    return rerun


# ---------------------------------------------------------------- names and styles


def labels(scenarios) -> list[tuple[str, str]]:
    """(label, path part) per scenario (a validated Scenario or its dict): name + estimator kind."""
    return unique([f"{sc['name']} {sc['estimator']['kind']}" if isinstance(sc, dict)
                   else f"{sc.name} {sc.estimator.kind}" for sc in scenarios])


def unique(titles: list[str]) -> list[tuple[str, str]]:
    """(label, path part) per title, " #2", " #3" added to repeats."""
    out, seen = [], set()
    for title in titles:
        base = re.sub(r"[^A-Za-z0-9_.-]+", "-", title).strip("-") or "run"
        label, slug, i = title, base, 1
        while slug in seen:
            i += 1
            label, slug = f"{title} #{i}", f"{base}-{i}"
        seen.add(slug)
        out.append((label, slug))
    return out


def _scenario_dict(run) -> dict:
    """The run's scenario as plain data (no validation: an unknown kind still gets a label)."""
    import yaml

    data = yaml.safe_load(run.scenario_text) or {}
    data.setdefault("name", "run")
    data.setdefault("estimator", {}).setdefault("kind", "?")
    return data


def _horizon(run) -> float:
    """The simulated horizon [s] of a run (its scenario's duration, also when it diverged)."""
    try:
        return float(_scenario_dict(run)["simulation"]["duration"])
    except (KeyError, TypeError, ValueError):
        t = run.signals.get("time")
        return float(t[-1]) if t is not None and len(t) else 0.0


def _lighter(rgb, amount: float):
    return tuple(int(round(c + (255 - c) * amount)) for c in rgb)


def style(name: str, width: int, label: str, index: int, count: int):
    """Static SeriesLines of one run's signal: names after the run, colour by role or by run."""
    rr = _rerun()
    symbol, role = SERIES.get(name, (name.rsplit("/", 1)[-1], "truth"))
    if width > 1:
        colours = [_lighter(PALETTE[j % len(PALETTE)], 0.5 * index / max(count - 1, 1))
                   for j in range(width)]
        return rr.SeriesLines(names=[f"{label} {symbol}{j + 1}" for j in range(width)],
                              colors=colours)
    if count == 1 or role == "reference":
        colour = ROLE[role]
    else:
        colour = _lighter(PALETTE[index % len(PALETTE)], 0.45 if role == "estimate" else 0.0)
    return rr.SeriesLines(names=f"{label} {symbol}", colors=[colour])


def markdown(run, label: str) -> str:
    """The run's text panel: title, description, status, metrics, and the scenario YAML."""
    from frictionlab.metrics import UNITS

    data = _scenario_dict(run)
    lines = [f"# {label}", "", str(data.get("description", "")), "",
             f"**status:** {run.status}" + (f" at t = {run.diverged_at:g} s" if run.diverged else "")
             + (f" ({run.samples} samples)" if run.samples else ""), ""]
    if run.path is not None:
        lines += [f"**results:** `{run.path}`", ""]
    if run.metrics:
        lines += ["| metric | value | unit |", "|---|---:|---|"]
        lines += [f"| {k} | {v:.6g} | {UNITS.get(k, '')} |" for k, v in run.metrics.items()]
    lines += ["", "## scenario", "", "```yaml", run.scenario_text.rstrip(), "```"]
    return "\n".join(lines)


# ---------------------------------------------------------------- logging


def _time_column(t: np.ndarray):
    rr = _rerun()
    return rr.TimeColumn("time", duration=np.round(t * 1e9).astype(np.int64).astype("timedelta64[ns]"))


def _widths(run) -> dict[str, int]:
    """Logged signals of a run and their columns (empty ones, e.g. no weights, are left out)."""
    out = {}
    for name, values in run.signals.items():
        width = 1 if values.ndim == 1 else values.shape[1]
        if name != "time" and width > 0:
            out[name] = width
    return out


def log_style(rec, run, label: str, slug: str, index: int = 0, count: int = 1) -> None:
    """Series names and colours of one run, logged once as static."""
    for name, width in _widths(run).items():
        rec.log(f"/signals/{name}/{slug}", style(name, width, label, index, count), static=True)


def log_text(rec, run, label: str, slug: str) -> None:
    rr = _rerun()
    rec.log(f"/scenario/{slug}", rr.TextDocument(markdown(run, label), media_type=rr.MediaType.MARKDOWN),
            static=True)


def log_rows(rec, run, slug: str, first: int = 0, stop: int | None = None) -> None:
    """Rows [first, stop) of every signal of `run`: one send_columns call per signal."""
    rr = _rerun()
    stop = run.rows if stop is None else stop
    if stop <= first:
        return
    time = _time_column(run.signals["time"][first:stop])
    for name in _widths(run):
        values = np.ascontiguousarray(run.signals[name][first:stop])
        rec.send_columns(f"/signals/{name}/{slug}", indexes=[time],
                         columns=rr.Scalars.columns(scalars=values))


def _names(runs, titles):
    return unique(list(titles)) if titles is not None else labels([_scenario_dict(r) for r in runs])


def log_runs(runs, rec, titles: list[str] | None = None) -> list[tuple[str, str]]:
    """Log whole runs (e.g. loaded with `load_run`) into `rec`, overlaid; their (label, slug).

    `titles` name the runs instead of "<scenario name> <estimator kind>" (e.g. compare's variants).
    """
    names = _names(runs, titles)
    for i, (run, (label, slug)) in enumerate(zip(runs, names)):
        log_style(rec, run, label, slug, i, len(runs))
        log_text(rec, run, label, slug)
        log_rows(rec, run, slug)
    return names


# ---------------------------------------------------------------- blueprint


def blueprint(signals: dict[str, int], runs: list[tuple[str, str]], horizon: float | None = None):
    """The paper's figures on the left; weights, bristle, estimator internals, texts on the right.

    Time axes span [0, horizon] s, so a live run fills its plots from the left. (Linking the
    axes, `LinkToGlobal`, would override that range with the viewer's following window.)
    """
    rrb = _rerun().blueprint
    axis = rrb.TimeAxis(view_range=None if horizon is None else rrb.TimeRange(
        start=rrb.TimeRangeBoundary.absolute(seconds=0.0),
        end=rrb.TimeRangeBoundary.absolute(seconds=float(horizon))))

    def view(title, names):
        present = [n for n in names if n in signals]
        return rrb.TimeSeriesView(origin="/signals", name=title, axis_x=axis,
                                  contents=[f"/signals/{n}/**" for n in present]) if present else None

    used = {n for _, names in FIGURES + SIDE for n in names}
    order = {n: i for i, n in enumerate(SERIES)}
    internals = [view(f"estimator: {SERIES.get(n, (n[10:],))[0]}", [n])
                 for n in sorted(signals, key=lambda n: (order.get(n, len(order)), n))
                 if n.startswith("estimator/")]
    others = [view(n, [n]) for n in signals if n not in used and not n.startswith("estimator/")]
    left = [v for v in (view(t, names) for t, names in FIGURES) if v is not None]
    side = [v for v in (view(t, names) for t, names in SIDE) if v is not None] + others
    texts = [rrb.TextDocumentView(origin=f"/scenario/{slug}", name=label) for label, slug in runs]
    right = [rrb.Tabs(*side)] if side else []
    if internals:
        right.append(rrb.Vertical(*internals, name="estimator internals"))
    right.append(rrb.Tabs(*texts, name="scenario"))
    return rrb.Blueprint(
        rrb.Horizontal(rrb.Vertical(*left, name="the paper's figures"), rrb.Vertical(*right),
                       column_shares=[3, 2]),
        rrb.TimePanel(timeline="time"), rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"))


def scenario_signals(scenario) -> dict[str, int]:
    """The signals (and columns) a run of `scenario` records, before it runs."""
    from frictionlab.simulate import CORE_SIGNALS

    out = {s.name: s.width for s in CORE_SIGNALS[1:]}
    out.update({f"estimator/{s.name}": s.width for s in scenario.estimator.internals()})
    out.update({s.name: s.width for s in scenario.controller.signals()})
    return {k: w for k, w in out.items() if w > 0}


# ---------------------------------------------------------------- streams


def check_viewer(spawn: bool = False, connect: str | None = None) -> str | None:
    """Fail (UserError) before any work if the viewer asked for cannot be reached; the gRPC URL."""
    if spawn and connect:
        raise UserError("--rerun spawns a viewer, --rerun-connect uses a running one: pass one of them")
    if spawn:
        if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY")
                                                      or os.environ.get("WAYLAND_DISPLAY")):
            raise UserError(NO_DISPLAY)
        return f"rerun+http://127.0.0.1:{SPAWN_PORT}/proxy"
    if connect is None:
        return None
    # like `rerun --connect`: a URL, HOST:PORT or a port of this machine
    url = connect if "://" in connect else \
        f"rerun+http://{connect if ':' in connect else '127.0.0.1:' + connect}/proxy"
    try:
        parts = urlsplit(url)
        host = parts.hostname or "127.0.0.1"
        port = parts.port or (443 if parts.scheme.endswith("s") else SPAWN_PORT)
    except ValueError as err:
        raise UserError(f"--rerun-connect {connect}: not a viewer URL ({err}); "
                        f"e.g. {DEFAULT_URL}") from None
    try:
        socket.create_connection((host, port), timeout=2).close()
    except OSError as err:
        raise UserError(f"no Rerun viewer at {url} ({err.strerror or err}); start one with `rerun`, "
                        f"or use --rerun or --rrd FILE") from None
    return url


def _viewer_executable() -> str | None:
    """The viewer binary of the installed rerun-sdk wheel (same version, found without PATH)."""
    import importlib.util

    spec = importlib.util.find_spec("rerun_cli")
    if spec is None or spec.origin is None:
        return None
    folder = Path(spec.origin).parent
    for path in (folder / "Rerun.app" / "Contents" / "MacOS" / "Rerun", folder / "rerun",
                 folder / "rerun.exe"):
        if path.is_file():
            return str(path)
    return None


def check(spawn: bool = False, connect: str | None = None, rrd=None, force: bool = False) -> str | None:
    """`check_viewer`, and that `rrd` can be written: call it before work that precedes a Stream."""
    url = check_viewer(spawn, connect)
    if url is None and rrd is None:
        raise UserError("nowhere to send the runs: pass --rerun, --rerun-connect URL or --rrd FILE")
    if rrd is not None:
        rrd = Path(rrd)
        if rrd.exists() and not force:
            raise UserError(f"{rrd}: exists; pass --force to overwrite it")
        if not rrd.parent.is_dir():
            raise UserError(f"{rrd}: no folder {rrd.parent}")
    return url


class Stream:
    """Recordings of the same id to a viewer and/or an .rrd file; a viewer going away is told once.

    Viewer and file have a stream each, so that a viewer that stops receiving is dropped without
    holding up the file. The .rrd is written to `.<name>.<pid>.part` and renamed on `close`.
    """

    def __init__(self, *, spawn: bool = False, connect: str | None = None, rrd: str | Path | None = None,
                 force: bool = False, blueprint=None, notify=None):
        url = check(spawn, connect, rrd, force)
        self.rrd = Path(rrd) if rrd is not None else None
        self.notify, self.flushed = notify, time.perf_counter()
        rr = _rerun()
        rid = str(uuid.uuid4())
        self.viewer = self.file = self.file_error = None
        if not rr.RecordingStream("frictionlab", recording_id=rid).is_enabled():
            raise UserError("Rerun logging is off (RERUN=off in the environment); unset RERUN to "
                            "use --rerun, --rerun-connect or --rrd")
        if url is not None:
            self.viewer = rr.RecordingStream("frictionlab", recording_id=rid)
            if spawn:
                try:
                    rr.spawn(port=SPAWN_PORT, connect=False, executable_path=_viewer_executable(),
                             recording=self.viewer)
                except Exception as err:  # the viewer failed to start: nothing sent yet
                    raise UserError(f"could not start the Rerun viewer ({str(err).splitlines()[0]}); "
                                    "use --rrd FILE") from None
            self.viewer.connect_grpc(url)
            if blueprint is not None:  # active now, also in a viewer that shows an older layout
                self.viewer.send_blueprint(blueprint, make_active=True, make_default=True)
        if self.rrd is not None:
            self.part = self.rrd.parent / f".{self.rrd.name}.{os.getpid()}.part"
            self.file = rr.RecordingStream("frictionlab", recording_id=rid)
            self.file.save(self.part, default_blueprint=blueprint)

    def send(self, action, *args) -> None:
        """`action(rec, *args)` on each stream; the viewer's failure is told once, not raised."""
        if self.viewer is not None:
            try:
                action(self.viewer, *args)
                if time.perf_counter() - self.flushed > VIEWER_FLUSH_SECONDS:  # errors show on flush
                    self.viewer.flush(timeout_sec=10)
                    self.flushed = time.perf_counter()
            except Exception as err:
                self._lost_viewer(err)
        if self.file is not None and self.file_error is None:
            try:
                action(self.file, *args)
            except Exception as err:  # raised by `close`, after the caller saved its results
                self.file_error = err

    def _lost_viewer(self, err: Exception) -> None:
        if self.notify is not None:
            keep = f"; still writing {self.rrd}" if self.file is not None else ""
            self.notify(f"rerun: the viewer stopped receiving ({str(err).splitlines()[0]}); "
                        f"carrying on without it{keep}")
        viewer, self.viewer = self.viewer, None
        try:
            viewer.disconnect()
        except Exception:
            pass

    def close(self) -> None:
        """Flush what is left, end the streams, and put the .rrd under its name (or raise why not)."""
        if self.viewer is not None:
            try:
                self.viewer.flush(timeout_sec=30)
                self.viewer.disconnect()
            except Exception as err:
                self._lost_viewer(err)
        if self.file is not None:
            try:
                self.file.flush()
                self.file.disconnect()
                if self.file_error is not None:
                    raise self.file_error
                os.replace(self.part, self.rrd)
            except Exception as err:
                self.part.unlink(missing_ok=True)
                raise UserError(f"{self.rrd}: could not write the recording "
                                f"({err.__class__.__name__}: {err})") from None


def show_runs(runs, *, spawn: bool = False, connect: str | None = None, rrd=None, force: bool = False,
              notify=None, titles: list[str] | None = None) -> list[tuple[str, str]]:
    """Open `runs` overlaid in a viewer (spawned or at `connect`) and/or write them to `rrd`.

    The runs' (label, slug) are returned; `titles` as for `log_runs`.
    """
    names = _names(runs, titles)
    signals: dict[str, int] = {}
    for run in runs:
        signals.update(_widths(run))
    horizon = max((_horizon(r) for r in runs), default=None)
    stream = Stream(spawn=spawn, connect=connect, rrd=rrd, force=force, notify=notify,
                    blueprint=blueprint(signals, names, horizon))
    stream.send(lambda rec: log_runs(runs, rec, [label for label, _ in names]))
    stream.close()
    return names


class Live:
    """`simulate(..., on_chunk=live.on_chunk, chunk_seconds=live.chunk_seconds)`, then
    `live.finish(run)`: a run streamed to a viewer as it runs, in chunks of LIVE_CHUNK_SECONDS.

    For a file alone there is no chunk callback: `finish` logs the whole run (one chunk per
    signal: a smaller .rrd, written faster, and the run's wall_time is the loop's alone).
    """

    def __init__(self, scenario, *, spawn: bool = False, connect: str | None = None, rrd=None,
                 force: bool = False, notify=None):
        ((self.label, self.slug),) = labels([scenario])
        self.stream = Stream(spawn=spawn, connect=connect, rrd=rrd, force=force, notify=notify,
                             blueprint=blueprint(scenario_signals(scenario), [(self.label, self.slug)],
                                                 scenario.simulation.duration))
        self.started = False
        viewer = self.stream.viewer is not None
        self.on_chunk = self if viewer else None
        self.chunk_seconds = LIVE_CHUNK_SECONDS if viewer else None

    def __call__(self, run, first: int, stop: int) -> None:
        if not self.started:
            self.started = True
            self.stream.send(log_style, run, self.label, self.slug)
            self.stream.send(log_text, run, self.label, self.slug)
        self.stream.send(log_rows, run, self.slug, first, stop)

    def finish(self, run) -> None:
        """The rows not sent yet, the final text (status, metrics, results file); close."""
        if not self.started:
            self(run, 0, run.rows)
        self.stream.send(log_text, run, self.label, self.slug)
        self.stream.close()
