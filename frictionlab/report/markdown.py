"""Markdown pieces of the report: tables whose cells may hold any text, numbers, code."""

from __future__ import annotations

import math
from collections.abc import Sequence


def cell(text: object) -> str:
    """A table cell: `|` escaped (|y| in prose), line breaks as <br>."""
    return str(text).replace("|", r"\|").replace("\n", "<br>")


def table(head: list[str], rows: Sequence[Sequence[object]], align: str | None = None) -> str:
    """A GitHub markdown table; `align` one letter per column (l, r), default all left."""
    align = align or "l" * len(head)
    rule = ["---:" if a == "r" else "---" for a in align]
    lines: list[list[str]] = [head, rule] + [[cell(c) for c in row] for row in rows]
    return "\n".join("| " + " | ".join(line) + " |" for line in lines)


def num(x: float, digits: int = 3) -> str:
    """A number to `digits` significant digits; "—" when it is not a finite number."""
    if not isinstance(x, (int, float)) or not math.isfinite(x):
        return "—"
    return f"{x:.{digits}g}"


def pct(x: float) -> str:
    """A ratio as a percentage to two significant digits, whole above 10 %: 0.0143 → 1.4 %,
    1.23 → 123 %."""
    if not isinstance(x, (int, float)) or not math.isfinite(x):
        return "—"
    p = 100 * x
    return f"{p:.0f} %" if abs(p) >= 10 else f"{p:.2g} %"


def times(x: float) -> str:
    """A factor to two significant digits, whole above 10: 3.7, 180."""
    if not isinstance(x, (int, float)) or not math.isfinite(x):
        return "—"
    return f"{x:.0f}" if abs(x) >= 10 else f"{x:.2g}"


def code(text: str) -> str:
    return f"`{text}`"
