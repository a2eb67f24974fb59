"""What made a file: frictionlab's version and those of the libraries and machine under it."""

from __future__ import annotations

import json
import platform
from datetime import UTC, datetime

import numpy as np


def versions() -> dict[str, str]:
    """The versions that made a result."""
    import h5py
    import numba
    import pydantic
    import scipy

    import frictionlab

    return {
        "frictionlab": frictionlab.__version__,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": numba.__version__,
        "scipy": scipy.__version__,
        "h5py": h5py.__version__,
        "hdf5": h5py.version.hdf5_version,
        "pydantic": pydantic.__version__,
    }


def stamp(f, format_: str, version: int) -> None:
    """The root attributes every frictionlab file carries: its format and version, who made it
    and when (ISO 8601, UTC)."""
    made_by = versions()
    f.attrs.update(
        {
            "format": format_,
            "format_version": version,
            "frictionlab_version": made_by["frictionlab"],
            "created": datetime.now(UTC).isoformat(timespec="seconds"),
            "versions": json.dumps(made_by),
        }
    )
