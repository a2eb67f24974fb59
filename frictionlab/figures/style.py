"""How the figures look: sizes, colours, the symbol and unit of each signal, titles.

Figures are matplotlib `Figure`s on the Agg canvas, made without pyplot, so no display, GUI toolkit
or GPU is ever asked for (a CI job, a report or an ssh session draws them alike).
"""

from __future__ import annotations

import math
import re
import textwrap
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from frictionlab.store.index import estimator_defaults

# A fixed layout, in inches: matplotlib's constrained layout would measure every label of every
# panel at each save (1.5 s of a 2 s figure of 16 panels); these margins hold the labels we draw.
COLUMN_WIDTH = 6.4  # one run's column
LEFT, RIGHT = 0.75, 0.2  # a column's margins: y tick labels and label; a gap to the next column
ROW_HEIGHT = 1.75  # one panel with its title above and its tick labels below
GAP = 0.42  # the part of a row between two axes (panel title, x tick labels)
TOP, BOTTOM = 0.62, 0.62  # column titles (two lines); the last x label and the footnote
TITLE_LINE = 0.16  # a column title's line of text beyond the two TOP holds
NOTE_LINE, NOTE_CHARS = 0.13, 18  # a footnote's line beyond the first [in]; its characters an inch
AXES_FRACTION = (COLUMN_WIDTH - LEFT - RIGHT) / COLUMN_WIDTH  # the axes' share of a column
DPI = 100  # PNG pixels per inch; also what decimation counts pixel columns with
FONT = 8.0

# symbol (matplotlib mathtext) and role of each signal; the role gives the colour and line style
SERIES = {
    "position": ("$y$", "truth"),
    "position_ref": ("$y_d$", "reference"),
    "position_measured": ("$y_m$", "measured"),
    "velocity": ("$v$", "truth"),
    "velocity_estimate": (r"$\hat v$", "estimate"),
    "velocity_ref": ("$y_d'$", "reference"),
    "control": ("$u$", "truth"),
    "applied_force": ("$u_a$", "estimate"),  # what an actuator gave of u
    "load_force": ("$d$", "reference"),
    "friction": ("$F$", "truth"),
    "friction_estimate": (r"$\hat F$", "estimate"),
    "bristle": ("$z$", "truth"),
    "bristle_estimate": (r"$\hat z$", "estimate"),
    "estimator/theta": (r"$\hat\theta_T$", "truth"),
    "estimator/epsilon": (r"$\hat\varepsilon_T$", "estimate"),
    "estimator/filter_error": ("$e_T$", "truth"),
}
ROLE = {
    "truth": {"color": "#1f77b4", "lw": 1.0, "zorder": 3},  # over a noisy estimate
    "estimate": {"color": "#ff7f0e", "lw": 1.0, "zorder": 2},
    "reference": {"color": "#555555", "lw": 0.9, "ls": "--", "zorder": 4},
    "measured": {"color": "#9ecae1", "lw": 0.6, "zorder": 1},
}
# more lines in one panel (estimators in an estimate file, weights, a sweep's lines): matplotlib's
# tab10 less grey (the reference's), then the same hues dashed, dotted, dash-dotted: 36 distinct lines
PALETTE = [
    "#1f77b4",
    "#ff7f0e",
    "#2ca02c",
    "#d62728",
    "#9467bd",
    "#8c564b",
    "#e377c2",
    "#bcbd22",
    "#17becf",
]
DASHES = ["-", "--", ":", "-."]
DIVERGED = "#d62728"  # the divergence marker and a diverged run's title
TRUTH = "#000000"  # the true derivative in an estimate figure


def new_figure(width: float, height: float, dpi: int = DPI) -> Figure:
    """A figure on the Agg (raster, headless) canvas."""
    fig = Figure(figsize=(width, height), dpi=dpi)
    FigureCanvasAgg(fig)
    return fig


def grid(
    rows: int,
    columns: int,
    dpi: int = DPI,
    column_width: float = COLUMN_WIDTH,
    right: float = RIGHT,
    title_lines: int = 2,
    note_lines: int = 1,
) -> tuple[Figure, list[list[Any]]]:
    """A figure of `rows` × `columns` panels in the fixed layout above (columns `column_width`
    wide, `right` of each for a legend, column titles of `title_lines` lines, a footnote of
    `note_lines`); axes[row][column]."""
    width = column_width * columns
    top = TOP + TITLE_LINE * max(title_lines - 2, 0)
    bottom = BOTTOM + NOTE_LINE * max(note_lines - 1, 0)
    height = top + ROW_HEIGHT * rows - GAP + bottom
    fig = new_figure(width, height, dpi)
    axes: list[list[Any]] = [[None] * columns for _ in range(rows)]
    for j in range(columns):
        spec = fig.add_gridspec(
            rows,
            1,
            left=(j * column_width + LEFT) / width,
            right=((j + 1) * column_width - right) / width,
            top=1 - top / height,
            bottom=bottom / height,
            hspace=GAP / (ROW_HEIGHT - GAP),
        )
        for i in range(rows):
            axes[i][j] = fig.add_subplot(spec[i, 0])
    return fig, axes


def column_title(fig: Figure, index: int, columns: int, text: str, color: str = "black") -> None:
    """The title above column `index` of `columns`."""
    x = (index + 0.5) / columns
    fig.text(
        x,
        1 - 0.08 / fig.get_figheight(),
        text,
        ha="center",
        va="top",
        fontsize=FONT + 1,
        color=color,
    )


def wrap_note(text: str, width: float) -> str:
    """A footnote folded into lines that fit a figure `width` inches wide."""
    return textwrap.fill(text, width=int(NOTE_CHARS * width))


def footnote(fig: Figure, text: str) -> None:
    """A line of small print under the figure (how its lines were drawn)."""
    fig.text(
        0.5,
        0.06 / fig.get_figheight(),
        text,
        ha="center",
        va="bottom",
        fontsize=FONT - 1,
        color="#555555",
    )


def symbol(name: str) -> str:
    """The symbol of a signal in a legend; its name when it has none, as plain text (outside
    mathtext an underscore is an underscore: `velocity_variance`, no escape)."""
    return SERIES.get(name, (plain(name.rsplit("/", 1)[-1]), "truth"))[0]


def plain(text: str) -> str:
    """`text` as matplotlib draws it literally: a `$` would start mathtext, so it is escaped."""
    return text.replace("$", r"\$")


def line_style(name: str) -> dict[str, Any]:
    """matplotlib line keywords of a signal, by its role."""
    return dict(ROLE[SERIES.get(name, ("", "truth"))[1]])


def colour(index: int) -> str:
    return PALETTE[index % len(PALETTE)]


def cycle(index: int) -> dict[str, str]:
    """The colour and line style of line `index` of a panel: PALETTE's hues solid, then dashed,
    dotted, dash-dotted, so that no two of the first len(PALETTE) × len(DASHES) look alike."""
    n = len(PALETTE)
    return {"color": PALETTE[index % n], "ls": DASHES[(index // n) % len(DASHES)]}


_POWER = re.compile(r"\^(\{[^}]*\}|[-+]?[0-9.]+)")


def unit_text(units: str) -> str:
    """A unit as a label shows it: the results layout's `m^2/s^2` as mathtext superscripts
    (m²/s²); anything else as plain text."""
    return _POWER.sub(lambda m: "$^{" + m.group(1).strip("{}") + "}$", plain(units))


def axis_label(quantity: str, units: str) -> str:
    """`quantity [units]` (units typeset by unit_text), or the quantity alone for a
    dimensionless one."""
    return f"{quantity} [{unit_text(units)}]" if units else quantity


def number(x: float) -> str:
    """A parameter as people write it: 1, 0.5, 1000, 1e+04."""
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return str(x)
    if not math.isfinite(x):
        return str(x)
    return f"{x:.4g}"


def estimator_label(section: dict) -> str:
    """`kind (key = value, …)` of an estimator section: its scalar fields that are set (not 0,
    null or false), e.g. `adaptive (k = 1, gamma = 0.5)`, and its choices (text fields) that are
    not the kind's default (`discretisation = exact`); nested sections (initial values) are
    left out."""
    kind = str(section.get("kind", "?"))
    defaults = estimator_defaults(kind)
    fields = [
        f"{key} = {number(value)}"
        for key, value in section.items()
        if key != "kind"
        and not isinstance(value, (dict, list))
        and value not in (None, False, 0, 0.0, "")
        and not (isinstance(value, str) and defaults.get(key) == value)
    ]
    return f"{kind} ({', '.join(fields)})" if fields else kind
