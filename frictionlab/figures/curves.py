"""Panels of curves over time, one panel per quantity, every curve labelled: what the report
draws of signals computed from runs (the Lyapunov functions of frictionlab.studies.lyapunov).

A curve is decimated to its min/max per pixel column when it is long (frictionlab.figures.
decimate), so a 300 s run at 1 kHz draws as a 640-pixel-wide band, not 300,000 points. A panel
on a log scale drops the values that are not positive.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from matplotlib.figure import Figure

from frictionlab.figures.decimate import envelope
from frictionlab.figures.style import COLUMN_WIDTH, DPI, FONT, ROW_HEIGHT, colour, new_figure


@dataclass(frozen=True)
class Curve:
    label: str
    time: np.ndarray
    values: np.ndarray


@dataclass(frozen=True)
class Panel:
    title: str
    ylabel: str
    curves: Sequence[Curve]
    log: bool = False


def curves_figure(panels: Sequence[Panel], width: float = 1.6 * COLUMN_WIDTH) -> Figure:
    """One row per panel, sharing the time axis [s]."""
    fig = new_figure(width, ROW_HEIGHT * 1.35 * len(panels) + 0.4)
    axes = fig.subplots(len(panels), 1, squeeze=False)[:, 0]
    pixels = int(width * DPI)
    for ax, panel in zip(axes, panels):
        for i, c in enumerate(panel.curves):
            t, y = np.asarray(c.time, float), np.asarray(c.values, float)
            if panel.log:
                keep = y > 0
                t, y = t[keep], y[keep]
            if t.size > 2 * pixels:
                t, y = envelope(t, y, pixels)
            ax.plot(t, y, color=colour(i), lw=0.8, label=c.label)
        if panel.log:
            ax.set_yscale("log")
        ax.set_title(panel.title, fontsize=FONT + 1, loc="left")
        ax.set_ylabel(panel.ylabel, fontsize=FONT)
        ax.tick_params(labelsize=FONT)
        ax.grid(True, lw=0.3, alpha=0.5)
        ax.legend(fontsize=FONT - 0.5, loc="best")
    axes[-1].set_xlabel("t [s]", fontsize=FONT)
    fig.tight_layout()
    return fig
