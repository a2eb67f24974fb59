"""Runs in the Rerun viewer (rerun-sdk 0.41): entity layout, styles, blueprint, streams.

Layout, one entity per run: the run labelled `<run>` is the entity `/runs/<run>` on the duration
timeline `time` [s]. Its one-column signals (the results file's `/signals/<name>`) are the fields of
one struct per row, the component `frictionlab:signals` (`estimator/theta` nested as
`estimator.theta`); a signal of n columns (`weights`) is the component `frictionlab:<name>`, n
float64 per row. `/scenario/<run>` is a markdown text (scenario, status, metrics). A run's label is
its scenario name and estimator kind ("paper adaptive"), with " #2", " #3" when equal; `<run>` is
that label as a path part ("paper-adaptive-2").

One entity and one struct, not an entity per signal: each row of an entity carries a row id (16 B)
and its time (8 B), and each component a list offset (4 B), so that 12 signals in 12 entities cost
12 of each per sample. The blueprint's views draw the fields through component mappings (a
SeriesLines visualizer per run and signal, `Scalars:scalars` sourced from `frictionlab:signals`
with the selector `.position`), which also carry the series' names and colours.

`frictionlab estimate` has the same layout: `/estimate/input` (y_m, v), `/estimate/<variant>`
(v_hat, its error, the internals) and the text `/estimate/summary`.

Rows go out column-wise (`send_columns`, one call per entity and chunk of at most CHUNK_ROWS
rows). rerun is imported only by the functions that log, never by `import frictionlab`.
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
# rows per send_columns call: rerun encodes a 300,000-row chunk slower than 30 of 10,000
# (and encodes one while the next is sent)
CHUNK_ROWS = 10_000
ARCHETYPE = "frictionlab"  # the components of a run's entity are "frictionlab:..."
SIGNALS = f"{ARCHETYPE}:signals"  # its one-column signals, one struct per row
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
    """SeriesLines of one run's signal: names after the run, colour by role or by run."""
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


def entity(slug: str) -> str:
    """The entity of the run whose path part is `slug`."""
    return f"/runs/{slug}"


def source(name: str, width: int) -> tuple[str, str | None]:
    """(component, selector) of a run's signal `name` with `width` columns on its entity.

    One-column signals are fields of one struct per row, `frictionlab:signals`, nested at each "/"
    ("estimator/theta" is `.estimator.theta`); a signal of several columns, `weights`, is a
    component of its own, `frictionlab:weights`, a list of its columns per row (as is a signal
    whose name is not made of identifiers).
    """
    if _in_struct(name, width):
        return SIGNALS, "." + name.replace("/", ".")
    return f"{ARCHETYPE}:{name}", None


def _in_struct(name: str, width: int) -> bool:
    # a selector reads identifiers only (".x-dot" is not the field "x-dot"): a plugin's signal
    # of another name is a component of its own, as a signal of several columns is
    return width == 1 and all(part.isidentifier() for part in name.split("/"))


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


def signals_of(run) -> dict[str, int]:
    """Logged signals of a run and their columns (empty ones, e.g. no weights, are left out)."""
    out = {}
    for name, values in run.signals.items():
        width = 1 if values.ndim == 1 else values.shape[1]
        if name != "time" and width > 0:
            out[name] = width
    return out


def log_text(rec, run, label: str, slug: str) -> None:
    rr = _rerun()
    rec.log(f"/scenario/{slug}", rr.TextDocument(markdown(run, label), media_type=rr.MediaType.MARKDOWN),
            static=True)


def _struct(signals: dict[str, np.ndarray], names: list[str], lo: int, hi: int):
    """Rows [lo, hi) of the one-column signals `names` as a (nested) arrow StructArray."""
    import pyarrow as pa

    tree: dict = {}
    for name in names:
        *parents, leaf = name.split("/")
        node = tree
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = name

    def build(node):
        # a contiguous float64 column (the kernel's record is column-major) is not copied
        return pa.StructArray.from_arrays(
            [build(sub) if isinstance(sub, dict) else pa.array(signals[sub][lo:hi])
             for sub in node.values()], names=list(node))

    return build(tree)


def _column(component: str, values, rows: int, width: int):
    """A ComponentColumn of `rows` rows of `width` values each (a list per row)."""
    rr = _rerun()
    from rerun.any_value import AnyBatchValue

    descriptor = rr.ComponentDescriptor(component)
    return rr.ComponentColumn(descriptor, AnyBatchValue(descriptor, values),
                              offsets=np.arange(0, rows * width + 1, width, dtype=np.int32))


def log_signals(rec, path: str, signals: dict[str, np.ndarray], first: int, stop: int) -> None:
    """Rows [first, stop) of `signals` ("time" [s] and the rest) on the entity `path`, where
    `source` puts them; one send_columns call per CHUNK_ROWS rows."""
    widths = {name: 1 if v.ndim == 1 else v.shape[1] for name, v in signals.items() if name != "time"}
    fields = [name for name, width in widths.items() if _in_struct(name, width)]
    own = [name for name, width in widths.items() if not _in_struct(name, width)]
    for lo in range(first, stop, CHUNK_ROWS):
        hi = min(lo + CHUNK_ROWS, stop)
        columns = [_column(SIGNALS, _struct(signals, fields, lo, hi), hi - lo, 1)] if fields else []
        columns += [_column(source(name, widths[name])[0],
                            np.ascontiguousarray(signals[name][lo:hi]).reshape(-1),
                            hi - lo, widths[name]) for name in own]
        rec.send_columns(path, indexes=[_time_column(signals["time"][lo:hi])], columns=columns)


def log_rows(rec, run, slug: str, first: int = 0, stop: int | None = None) -> None:
    """Rows [first, stop) of every signal of `run` on its entity."""
    widths = signals_of(run)
    log_signals(rec, entity(slug), {name: run.signals[name] for name in ["time", *widths]}, first,
                run.rows if stop is None else stop)


def _names(runs, titles):
    return unique(list(titles)) if titles is not None else labels([_scenario_dict(r) for r in runs])


def log_runs(runs, rec, titles: list[str] | None = None) -> list[tuple[str, str]]:
    """Log whole runs (e.g. loaded with `load_run`) into `rec`: texts and rows; their (label, slug).

    `titles` name the runs instead of "<scenario name> <estimator kind>" (e.g. compare's variants).
    The runs' series are drawn by a blueprint (`blueprint`, or `show_runs` which sends one).
    """
    names = _names(runs, titles)
    for run, (label, slug) in zip(runs, names):
        log_text(rec, run, label, slug)
        log_rows(rec, run, slug)
    return names


# ---------------------------------------------------------------- blueprint


def _time_axis(horizon: float | None, start: float = 0.0):
    rrb = _rerun().blueprint
    return rrb.TimeAxis(view_range=None if horizon is None else rrb.TimeRange(
        start=rrb.TimeRangeBoundary.absolute(seconds=float(start)),
        end=rrb.TimeRangeBoundary.absolute(seconds=float(horizon))))


def _series_view(title: str, axis, lines):
    """A TimeSeriesView of `lines`, (entity, signal, columns, SeriesLines): each a visualizer on
    its entity whose scalars are mapped from where `source` puts the signal; None if no lines."""
    rr = _rerun()
    from rerun.blueprint.encodings import ComponentSourceKind, VisualizerComponentMapping

    overrides: dict[str, list] = {}
    for path, name, width, lines_style in lines:
        src, selector = source(name, width)
        overrides.setdefault(path, []).append(lines_style.visualizer(mappings=[
            VisualizerComponentMapping(target="Scalars:scalars",
                                       source_kind=ComponentSourceKind.SourceComponent,
                                       source_component=src, selector=selector)]))
    if not overrides:
        return None
    return rr.blueprint.TimeSeriesView(origin="/", name=title, axis_x=axis, contents=list(overrides),
                                       overrides=overrides)


def blueprint(runs: list[tuple[str, str, dict[str, int]]], horizon: float | None = None):
    """The paper's figures on the left; weights, bristle, estimator internals, texts on the right.

    `runs` are (label, slug, {signal: columns}) of the runs to draw, overlaid in every view: each
    view has a SeriesLines visualizer per run and signal, its scalars mapped from where `source`
    puts the signal on the run's entity, named and coloured by `style`. Time axes span [0, horizon] s, so a
    live run fills its plots from the left. (Linking the axes, `LinkToGlobal`, would override that
    range with the viewer's following window.)
    """
    rrb = _rerun().blueprint
    axis = _time_axis(horizon)
    signals: dict[str, int] = {}
    for _, _, widths in runs:
        signals.update(widths)

    def view(title, names):
        return _series_view(title, axis, [
            (entity(slug), n, widths[n], style(n, widths[n], label, index, len(runs)))
            for index, (label, slug, widths) in enumerate(runs) for n in names if n in widths])

    used = {n for _, names in FIGURES + SIDE for n in names}
    order = {n: i for i, n in enumerate(SERIES)}
    internals = [view(f"estimator: {SERIES.get(n, (n[10:],))[0]}", [n])
                 for n in sorted(signals, key=lambda n: (order.get(n, len(order)), n))
                 if n.startswith("estimator/")]
    others = [view(n, [n]) for n in signals if n not in used and not n.startswith("estimator/")]
    left = [v for v in (view(t, names) for t, names in FIGURES) if v is not None]
    side = [v for v in (view(t, names) for t, names in SIDE) if v is not None] + others
    texts = [rrb.TextDocumentView(origin=f"/scenario/{slug}", name=label) for label, slug, _ in runs]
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


# ---------------------------------------------------------------- estimates (frictionlab estimate)

ESTIMATE = "/estimate"  # /estimate/input: y_m and v; /estimate/<variant slug>: v_hat, error, internals


def estimation_signals(result) -> dict[str, dict[str, np.ndarray]]:
    """{entity: signals} of an `Estimation`: the record, and per variant v_hat, its error v_hat − v
    (with a ground truth) and its internals."""
    src = result.source
    record = {"time": src.time, "position": src.position}
    if src.velocity is not None:
        record["velocity"] = src.velocity
    out = {f"{ESTIMATE}/input": record}
    for e, path in zip(result.estimates, _estimate_paths(result)):
        signals = {"time": src.time, "v_hat": e.vhat}
        if src.velocity is not None:
            signals["error"] = e.vhat - src.velocity
        signals.update(e.internals)
        out[path] = signals
    return out


def _estimate_paths(result) -> list[str]:
    """The entity of each variant: its slug as a path part (an entity path takes no "+")."""
    return [f"{ESTIMATE}/{slug}" for _, slug in unique([e.variant.slug for e in result.estimates])]


def estimation_markdown(result) -> str:
    """The estimation's text panel: the source, notes, and the table of the variants' metrics."""
    src = result.source
    lines = [f"# estimate: {src.name}", "", f"**source:** `{src.path}` ({src.kind}), {src.time.size} "
             f"samples at {src.sample_time:g} s; metrics after its first {result.skip:g} s, lag within "
             f"±{result.max_lag:g} s", ""]
    if result.path is not None:
        lines += [f"**results:** `{result.path}`", ""]
    lines += [f"- note: {note}" for note in result.notes] + [""]
    lines += ["| estimator | rms_error [m/s] | max_error [m/s] | lag [s] | not finite from [s] |",
              "|---|---:|---:|---:|---:|"]
    for e in result.estimates:
        m = e.metrics
        lines.append(f"| {e.variant.label} | {m['rms_error']:.4g} | {m['max_error']:.4g} | "
                     f"{m['lag']:.4g} | {'' if e.not_finite_from is None else f'{e.not_finite_from:g}'} |")
    if src.text:
        lines += ["", "## source", "", "```yaml", src.text.rstrip(), "```"]
    return "\n".join(lines)


def estimation_blueprint(result):
    """Velocity v and every v_hat; their errors; the measured position; a panel per internal."""
    rr = _rerun()
    rrb = rr.blueprint
    src = result.source
    axis = _time_axis(float(src.time[-1]), float(src.time[0])) if src.time.size else None
    record = f"{ESTIMATE}/input"
    variants = [(i, e, path)
                for i, (e, path) in enumerate(zip(result.estimates, _estimate_paths(result)))]

    def line(name, colour):
        return rr.SeriesLines(names=name, colors=[colour])

    def colour(i):
        return PALETTE[i % len(PALETTE)]

    truth = [(record, "velocity", 1, line("v", ROLE["reference"]))] if src.velocity is not None else []
    velocity = _series_view("velocity: v, v_hat", axis, truth + [
        (path, "v_hat", 1, line(f"{e.variant.label} v_hat", colour(i))) for i, e, path in variants])
    error = _series_view("error: v_hat - v", axis, [
        (path, "error", 1, line(f"{e.variant.label} error", colour(i))) for i, e, path in variants]) \
        if src.velocity is not None else None
    position = _series_view("measured position: y_m", axis,
                            [(record, "position", 1, line("y_m", ROLE["measured"]))])
    def width(values):
        return 1 if values.ndim == 1 else values.shape[1]

    names = list(dict.fromkeys(n for e in result.estimates for n in e.internals))
    internals = [_series_view(f"estimator: {SERIES.get('estimator/' + n, (n,))[0]}", axis, [
        (path, n, width(e.internals[n]),
         style(f"estimator/{n}", width(e.internals[n]), e.variant.label, i, len(variants)))
        for i, e, path in variants if n in e.internals]) for n in names]
    left = [v for v in (velocity, error, position) if v is not None]
    text = rrb.TextDocumentView(origin=f"{ESTIMATE}/summary", name=src.name)
    right = rrb.Vertical(text, rrb.Tabs(*internals, name="estimator internals"), row_shares=[2, 3]) \
        if internals else text
    return rrb.Blueprint(
        rrb.Horizontal(rrb.Vertical(*left, name="estimates"), right, column_shares=[3, 2]),
        rrb.TimePanel(timeline="time"), rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"))


def log_estimation(rec, result) -> None:
    """An `Estimation` into `rec`: its record, every variant's estimate and internals, the text."""
    rr = _rerun()
    rec.log(f"{ESTIMATE}/summary", rr.TextDocument(estimation_markdown(result),
                                                   media_type=rr.MediaType.MARKDOWN), static=True)
    for path, signals in estimation_signals(result).items():
        log_signals(rec, path, signals, 0, result.source.time.size)


def show_estimation(result, *, spawn: bool = False, connect: str | None = None, rrd=None,
                    force: bool = False, notify=None) -> None:
    """An `Estimation` (of `frictionlab.estimate.estimate`) in a viewer and/or an .rrd."""
    stream = Stream(spawn=spawn, connect=connect, rrd=rrd, force=force, notify=notify,
                    blueprint=estimation_blueprint(result))
    stream.send(log_estimation, result)
    stream.close()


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
        if rrd.is_dir():
            raise UserError(f"{rrd}: is a folder; --rrd takes a file name, e.g. {rrd / 'run.rrd'}")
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
    horizon = max((_horizon(r) for r in runs), default=None)
    layout = blueprint([(label, slug, signals_of(run)) for run, (label, slug) in zip(runs, names)],
                       horizon)
    stream = Stream(spawn=spawn, connect=connect, rrd=rrd, force=force, notify=notify,
                    blueprint=layout)
    stream.send(lambda rec: log_runs(runs, rec, [label for label, _ in names]))
    stream.close()
    return names


class Live:
    """`simulate(..., on_chunk=live.on_chunk, chunk_seconds=live.chunk_seconds)`, then
    `live.finish(run)`: a run streamed to a viewer as it runs, in chunks of LIVE_CHUNK_SECONDS.

    For a file alone there is no chunk callback: the whole run is logged after it (in chunks of
    CHUNK_ROWS rows: a smaller .rrd, written faster, and the run's wall_time is the loop's alone).
    `send_rest(run)` sends the rows not sent yet, which rerun encodes in its own thread: call it
    before writing the results file, so that the two overlap.
    """

    def __init__(self, scenario, *, spawn: bool = False, connect: str | None = None, rrd=None,
                 force: bool = False, notify=None):
        ((self.label, self.slug),) = labels([scenario])
        self.stream = Stream(spawn=spawn, connect=connect, rrd=rrd, force=force, notify=notify,
                             blueprint=blueprint([(self.label, self.slug, scenario_signals(scenario))],
                                                 scenario.simulation.duration))
        self.sent = None  # rows sent so far (None: not even the text)
        viewer = self.stream.viewer is not None
        self.on_chunk = self if viewer else None
        self.chunk_seconds = LIVE_CHUNK_SECONDS if viewer else None

    def __call__(self, run, first: int, stop: int) -> None:
        if self.sent is None:
            self.stream.send(log_text, run, self.label, self.slug)
        self.stream.send(log_rows, run, self.slug, first, stop)
        self.sent = stop

    def send_rest(self, run) -> None:
        """The rows of `run` not sent yet."""
        if self.sent is None or self.sent < run.rows:
            self(run, self.sent or 0, run.rows)

    def finish(self, run) -> None:
        """The rows not sent yet, the final text (status, metrics, results file); close."""
        self.send_rest(run)
        self.stream.send(log_text, run, self.label, self.slug)
        self.stream.close()
