"""How numbers are shown: one rule per medium for a number that is not there.

A metric can be NaN (a run that diverged before the steady window, an estimate without ground
truth) or infinite (a run that blew up). Text shows such a number as "—"; JSON, which has neither
NaN nor infinity, shows null.
"""

from __future__ import annotations

import math
from typing import Any

MISSING = "—"


def json_number(x: Any) -> Any:
    """A NaN or an infinity → None, for JSON; anything else as it is."""
    return None if isinstance(x, float) and not math.isfinite(x) else x


def jsonable(data: Any) -> Any:
    """`data` with every non-finite float replaced by None, through dicts, lists and tuples (and
    numpy arrays and scalars, as lists and numbers)."""
    if isinstance(data, dict):
        return {k: jsonable(v) for k, v in data.items()}
    if isinstance(data, (list, tuple)):
        return [jsonable(v) for v in data]
    if hasattr(data, "tolist"):  # numpy
        return jsonable(data.tolist())
    return json_number(data)


def number(x: float, spec: str = ".4g", unit: str = "") -> str:
    """`x` formatted by `spec` (and `unit`), or MISSING when it is not a finite number."""
    if not isinstance(x, (int, float)) or not math.isfinite(x):
        return MISSING
    return f"{x:{spec}}{unit}"
