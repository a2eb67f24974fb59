"""The map of a sweep: a heat map of a metric over two swept axes, or a line plot over one, one
column per sweep file (noise-free and noisy side by side), one row per slice of the other axes.

    >>> fig = sweep_figure([load_sweep("runs/kg.h5")], x="estimator.gamma", y="estimator.k")

Heat maps (frictionlab.figures.maps): the colour is the mean over the seeds of the runs that did
not diverge; a sweep with several seeds adds a row with their std; every row's panels share one
colour scale (log when the values span a decade or more). A line plot draws mean ± std with the
lines of the next axis. Axes that are neither drawn nor fixed by `where` (PATH=VALUE, as
`frictionlab view` takes it) give one panel per value: small multiples, at most
sweep_data.MAX_SLICES.
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure

from frictionlab.figures.maps import (
    MAX_TIMES,
    draw_lines,
    draw_map,
    line_label,
    norm_of,
    text_size,
    text_ticks,
)
from frictionlab.figures.style import DPI, FONT, footnote, new_figure, unit_text
from frictionlab.figures.sweep_data import (
    DEFAULT_METRIC,
    Cells,
    Selection,
    cells,
    select,
    unit_of,
)
from frictionlab.loop.metrics import UNITS
from frictionlab.scenario.loading import scenario_from_text
from frictionlab.studies.sweep.load import Sweep

WIDTH, LEFT, RIGHT = 6.4, 0.85, 1.05  # a column, its y labels, its colour bar [in]
BAR, BAR_PAD = 0.12, 0.08  # the colour bar's width and its gap to the map [in]
LEGEND_HANDLE = 0.5  # [in] a line plot's legend: the line and the gap before its label
TEXT_LEFT, TEXT_LABEL = 1.9, 0.4  # a text (estimator) y axis: its least margin; its label's [in]
CELL, MIN_MAP, LINE = 0.34, 1.5, 2.4  # a map's row of cells, its least height; a line plot
GAP, TOP, BOTTOM = 0.95, 0.75, 0.9  # between panels (titles, x labels); column titles; footnote
TICK_ROOM = 0.2  # [in] of GAP and BOTTOM for a row of level tick labels


def describe(sweep: Sweep) -> str:
    """A column's title: file, scenario, horizon, noise, seeds, how many points diverged."""
    sc = scenario_from_text(sweep.scenario_text, str(sweep.path))
    paths = {a.path for a in sweep.axes}
    noise = (
        "noise std: an axis"
        if "noise.std" in paths
        else (f"noise std {sc.noise.std:g} m" if sc.noise.std else "noise-free")
    )
    agg = sweep.aggregates
    every = int(((agg["runs"] > 0) & (agg["diverged"] == agg["runs"])).sum())
    some = int(((agg["diverged"] > 0) & (agg["diverged"] < agg["runs"])).sum())
    seeds = f"{sweep.seeds} seeds" if sweep.seeds > 1 else "1 run a point"
    done = "" if sweep.complete else f" · {sweep.rows_done} of {sweep.rows_planned} runs done"
    return (
        f"{sweep.path.name} · {sc.name} · {sc.simulation.duration:g} s\n{noise} · {seeds} · "
        f"{every} of {len(agg)} points diverged" + (f", {some} in part" if some else "") + done
    )


def _label(metric: str) -> str:
    unit = UNITS.get(metric, "")
    return f"{metric} [{unit_text(unit)}]" if unit else metric


def units(sweep: Sweep) -> dict[str, str | None]:
    """The unit of each axis of `sweep`, from its scenario's fields (sweep_data.unit_of)."""
    sc = scenario_from_text(sweep.scenario_text, str(sweep.path))
    return {a.path: unit_of(sc, a.path) for a in sweep.axes}


def _legend_width(panels: list[list[Cells]], axis_units: list[dict]) -> float:
    """[in] right of a line plot for its legend: the longest entry and a handle."""
    widths = [
        text_size(line_label(c.series, row, u), FONT - 1)[0]
        for p, u in zip(panels, axis_units)
        for c in p
        if c.series
        for row in c.rows
    ]
    return LEGEND_HANDLE + max(widths, default=0.0)


def _spread(sweep: Sweep, panels: list[Cells]) -> bool:
    return sweep.seeds > 1 and any(np.isfinite(c.std).any() for c in panels)


def _own(sweep: Sweep, sweeps: Sequence[Sweep], where: Sequence[str]) -> list[str]:
    """The conditions of `where` for `sweep`: those on its own axes (or the seed), and those no
    sweep has (so that select names the bad axis)."""

    def axis(condition: str) -> str:
        return condition.partition("=")[0].strip()

    def has(s: Sweep, path: str) -> bool:
        return path == "seed" or any(a.path == path for a in s.axes)

    return [w for w in where if has(sweep, axis(w)) or not any(has(s, axis(w)) for s in sweeps)]


def sweep_figure(
    sweeps: Sequence[Sweep],
    x: str | None = None,
    y: str | None = None,
    metric: str = DEFAULT_METRIC,
    where: Sequence[str] = (),
    dpi: int = DPI,
) -> Figure:
    """The map of each sweep, side by side (see the module docstring). A `where` condition
    applies to the sweeps that have its axis (a sweep run with --perturb beside one without);
    one that names an axis of none of them is refused by the first."""
    sels = [select(s, x, y, metric, _own(s, sweeps, where)) for s in sweeps]
    panels = [[cells(s, sel, w) for w in sel.slices] for s, sel in zip(sweeps, sels)]
    heat = all(sel.y is not None for sel in sels)
    spread = [_spread(s, p) for s, p in zip(sweeps, panels)] if heat else [False] * len(sweeps)
    kinds = ["mean", *(["std"] if any(spread) else [])]
    slices = max(len(p) for p in panels)
    rows = [(k, i) for i in range(slices) for k in kinds]
    heights = [_height(panels, sels, i, heat) for _, i in rows]
    text_y = heat and any(not _numeric(sel.y.values) for sel in sels if sel.y)
    left = LEFT
    if text_y:  # the longest name, and the axis label beside it
        names = [str(v) for sel in sels if sel.y for v in sel.y.values]
        left = max(TEXT_LEFT, max(text_size(t, FONT)[0] for t in names) + TEXT_LABEL)
    axis_units = [units(s) for s in sweeps]
    right = RIGHT if heat else max(RIGHT, _legend_width(panels, axis_units) + 0.15)
    width = WIDTH + (left - LEFT) + (right - RIGHT)
    total_w = width * len(sweeps)
    note = textwrap.fill(_note(heat), width=int(18 * width * len(sweeps)))
    # the tick labels of a text x axis need room: upright ones as much as the longest
    axes_w = width - left - right
    room = max(
        (text_ticks(sel.x.values, axes_w)[1] for sel in sels if not _numeric(sel.x.values)),
        default=0.0,
    )
    extra = max(room - TICK_ROOM, 0.0)
    gap = GAP + extra
    bottom = BOTTOM + extra + 0.13 * note.count("\n")
    total_h = TOP + sum(heights) + gap * (len(rows) - 1) + bottom
    fig = new_figure(total_w, total_h, dpi)
    norms = {k: norm_of([getattr(c, k) for p in panels for c in p] if heat else []) for k in kinds}
    for col, (sweep, sel, cols) in enumerate(zip(sweeps, sels, panels)):
        fig.text(
            (col + 0.5) / len(sweeps),
            1 - 0.1 / total_h,
            describe(sweep),
            ha="center",
            va="top",
            fontsize=FONT + 1,
        )
        top = TOP
        for (kind, i), h in zip(rows, heights):
            rect = (
                (col * width + left) / total_w,
                1 - (top + h) / total_h,
                (width - left - right) / total_w,
                h / total_h,
            )
            top += h + gap
            ax = fig.add_axes(rect)
            ax.tick_params(labelsize=FONT)
            if i >= len(cols) or (kind == "std" and not spread[col]):
                _empty(ax, "one run a point: no spread" if kind == "std" else "no such slice")
                continue
            _panel(fig, ax, cols[i], sel, kind, norms, heat, axis_units[col])
    footnote(fig, note)
    return fig


def _panel(
    fig: Figure, ax, c: Cells, sel: Selection, kind: str, norms, heat: bool, axis_units: dict
) -> None:
    where = f" · {c.label}" if c.label else ""
    if heat:
        norm, log = norms[kind]
        ax.set_gid(f"map-{kind}")  # readers (tests, an SVG's) find the panels by it
        mesh = draw_map(ax, c, norm, getattr(c, kind), kind, axis_units)
        what = "mean over the seeds" if kind == "mean" else "std over the seeds (ddof 1)"
        ax.set_title(f"{_label(sel.metric)}: {what}{where}", fontsize=FONT + 0.5, loc="left")
        # in the margin, not taken from the map: draw_map sized its labels to the axes it had
        box, w = ax.get_position(), fig.get_figwidth()
        cax = fig.add_axes((box.x1 + BAR_PAD / w, box.y0, BAR / w, box.height))
        bar = fig.colorbar(mesh, cax=cax)
        bar.ax.tick_params(which="both", labelsize=FONT - 1)
        bar.set_label(_label(sel.metric) + (" (log scale)" if log else ""), fontsize=FONT - 0.5)
        return
    finite = c.mean[np.isfinite(c.mean)]
    log = finite.size > 0 and finite.min() > 0 and finite.max() / finite.min() >= 10
    ax.set_gid("line")
    draw_lines(ax, c, bool(log), axis_units)
    ax.set_ylabel(_label(sel.metric) + (" (log)" if log else ""), fontsize=FONT)
    ax.set_title(
        f"{_label(sel.metric)}: mean ± std over the seeds{where}", fontsize=FONT + 0.5, loc="left"
    )
    ax.grid(alpha=0.3, lw=0.5)


def _height(panels: list[list[Cells]], sels: list[Selection], i: int, heat: bool) -> float:
    if not heat:
        return LINE
    n = max((len(p[i].rows) for p in panels if i < len(p)), default=1)
    return max(MIN_MAP, CELL * n)


def _numeric(values) -> bool:
    return all(isinstance(v, (int, float)) for v in values)


def _empty(ax, text: str) -> None:
    ax.text(
        0.5,
        0.5,
        text,
        transform=ax.transAxes,
        ha="center",
        va="center",
        fontsize=FONT,
        color="#777777",
    )
    ax.axis("off")


def _note(heat: bool) -> str:
    if heat:
        return (
            "colour: the mean over the seeds that did not diverge; pink: every run diverged (its "
            "mean divergence time written); red dashed edge, k/n div.: k of n seeds diverged; —: "
            "no value (e.g. a steady window the horizon does not reach)"
        )
    return (
        "mean ± std (ddof 1) over the seeds that did not diverge; × at the foot: every run "
        f"diverged (the mean divergence time written with up to {MAX_TIMES} lines); red ring, "
        "k/n div.: k of n seeds diverged"
    )
