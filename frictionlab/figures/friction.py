"""Figures of the friction experiments (docs/friction.md): the 1995 validation suite on each
friction model, the step each needs, identification's recovery and the compensator's tracking
under mismatched plants. Each function takes numbers (measures of runs, made in
frictionlab.studies) and returns a matplotlib `Figure` on the Agg canvas."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from frictionlab.figures.style import FONT, colour, new_figure

Series = Mapping[str, tuple[Any, Any]]  # label → (x, y): arrays or lists


def _style(ax, title: str, xlabel: str, ylabel: str) -> None:
    ax.set_title(title, fontsize=FONT + 1)
    ax.set_xlabel(xlabel, fontsize=FONT)
    ax.set_ylabel(ylabel, fontsize=FONT)
    ax.tick_params(labelsize=FONT)
    ax.grid(True, lw=0.3, color="#cccccc")


def _legend(ax) -> None:
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=FONT - 1, frameon=False)


def panels(count: int, width: float = 4.2, height: float = 3.2) -> tuple[Figure, list]:
    """A row of `count` panels."""
    fig = new_figure(width * count, height)
    axes = [fig.add_subplot(1, count, i + 1) for i in range(count)]
    fig.subplots_adjust(left=0.08, right=0.98, bottom=0.16, top=0.86, wspace=0.32)
    return fig, axes


def validation_figure(
    presliding: Series,
    lag: Series,
    breakaway: Series,
    stick: Series,
    paper_rates: tuple,
    reach: float | None = None,
) -> Figure:
    """The four phenomena: presliding u against y [µm] (within ±`reach` [m] when given: a model
    that slides leaves the panel); frictional lag F against v [mm/s]; break-away force against the
    force rate (the 1995 range shaded); stick-slip v(t)."""
    fig, (a, b, c, d) = panels(4)
    for i, (label, (y, u)) in enumerate(presliding.items()):
        a.plot(1e6 * y, u, lw=0.9, color=colour(i), label=label)
    if reach is not None:
        a.set_xlim(-1e6 * reach, 1e6 * reach)
    _style(a, "presliding displacement", "y [µm]", "u [N]")
    for i, (label, (v, f)) in enumerate(lag.items()):
        b.plot(1e3 * v, f, lw=0.9, color=colour(i), label=label)
    _style(b, "frictional lag", "v [mm/s]", "F [N]")
    for i, (label, (rates, forces)) in enumerate(breakaway.items()):
        c.semilogx(rates, forces, "o-", ms=3, lw=0.9, color=colour(i), label=label)
    c.axvspan(min(paper_rates), max(paper_rates), color="#eeeeee", zorder=0)
    _style(c, "varying break-away force", "force rate γ [N/s]", "break-away force [N]")
    for i, (label, (t, v)) in enumerate(stick.items()):
        d.plot(t, v, lw=0.8, color=colour(i), label=label)
    _style(d, "stick-slip", "t [s]", "v [m/s]")
    for ax in (a, b, c, d):
        _legend(ax)
    return fig


def critical_figure(pulls: Sequence[float], counts: Sequence[int], v_crit: float) -> Figure:
    """Stick phases in the second half of the run against the pull velocity, v_crit marked."""
    fig, (ax,) = panels(1, 5.0, 3.0)
    ax.plot(pulls, counts, "o-", ms=3, lw=0.9, color=colour(0))
    ax.axvline(v_crit, color="#d62728", lw=0.8, ls="--", label=f"v_crit = {v_crit:.4g} m/s")
    _style(ax, "stick-slip and the pull velocity", "v_p [m/s]", "stick phases")
    _legend(ax)
    return fig


def convergence_figure(
    studies: Mapping[str, Mapping[str, tuple[Sequence[float], Sequence[float]]]],
) -> Figure:
    """Per experiment, |q(h) − q(h_finest)| / |q(h_finest)| against the step h, one line per
    integrator (a change of 0 is drawn at 1e-16, the double precision's floor)."""
    fig, axes = panels(len(studies), 3.6, 3.2)
    for ax, (title, lines) in zip(axes, studies.items(), strict=True):
        for i, (integrator, (steps, values)) in enumerate(lines.items()):
            h, q = np.asarray(steps, float), np.asarray(values, float)
            ref = q[np.argmin(h)]
            error = np.abs(q - ref) / abs(ref) if ref else np.abs(q)
            keep = h != h.min()
            shown = np.where(np.isfinite(error[keep]), np.maximum(error[keep], 1e-16), 1.0)
            ax.loglog(h[keep], shown, "o-", ms=3, lw=0.9, color=colour(i), label=integrator)
        _style(ax, title, "h [s]", "relative change")
        _legend(ax)
    return fig


def recovery_figure(
    cases: Mapping[str, Mapping[str, float]], tolerance: Mapping[str, float]
) -> Figure:
    """Identification: |relative error| of each parameter (bars, log scale) per case."""
    names = list(next(iter(cases.values())))
    fig, (ax,) = panels(1, 7.5, 3.4)
    width = 0.8 / max(1, len(cases))
    x = np.arange(len(names))
    for i, (case, errors) in enumerate(cases.items()):
        values = [max(abs(errors[n]), 1e-16) if math.isfinite(errors[n]) else 1.0 for n in names]
        ax.bar(x + (i - (len(cases) - 1) / 2) * width, values, width, color=colour(i), label=case)
    for i, tol in enumerate(tolerance.values()):
        ax.axhline(tol, color=colour(i), lw=0.7, ls="--")
    ax.set_yscale("log")
    ax.set_xticks(x, names)
    _style(ax, "identification: relative error of each parameter", "", "|relative error|")
    _legend(ax)
    return fig


def mismatch_figure(
    rows: Sequence[str], columns: Sequence[str], values: np.ndarray, title: str, bound: float
) -> Figure:
    """A map of rms_error_steady [m]: plant models × nominal mismatches (log colour), cells above
    `bound` (no tracking) outlined, diverged cells (NaN) grey."""
    fig = new_figure(1.3 * len(columns) + 2.6, 0.45 * len(rows) + 1.6)
    ax = fig.add_axes((0.22, 0.18, 0.62, 0.68))
    shown = np.log10(np.where(np.isfinite(values), values, np.nan))
    image = ax.imshow(shown, cmap="viridis", aspect="auto")
    ax.set_xticks(range(len(columns)), columns, fontsize=FONT - 1, rotation=20)
    ax.set_yticks(range(len(rows)), rows, fontsize=FONT - 1)
    for i in range(len(rows)):
        for j in range(len(columns)):
            v = values[i, j]
            text = "div." if not math.isfinite(v) else f"{v:.2g}"
            ax.text(j, i, text, ha="center", va="center", fontsize=FONT - 1.5, color="white")
            if not math.isfinite(v) or v > bound:
                ax.add_patch(
                    _rectangle(j - 0.5, i - 0.5, "#d62728" if math.isfinite(v) else "#999999")
                )
    bar = fig.colorbar(image, ax=ax, fraction=0.05)
    bar.set_label("log10 rms_error_steady [m]", fontsize=FONT - 1)
    bar.ax.tick_params(labelsize=FONT - 1)
    ax.set_title(title, fontsize=FONT + 1)
    return fig


def _rectangle(x: float, y: float, color: str) -> Rectangle:
    return Rectangle((x, y), 1, 1, fill=False, edgecolor=color, lw=1.6)
