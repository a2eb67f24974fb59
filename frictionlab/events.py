"""Structured records of what frictionlab does: events on the standard `logging` module.

An event is a log record at INFO of the module's logger (`logging.getLogger(__name__)`, so
"frictionlab.<module>") whose `extra` carries `event` (its name) and `fields` (a JSON-able dict).
Nothing is printed unless a handler is attached: the CLI's `--log FILE` attaches one that writes
each event as one JSON line with a timestamp. The library emits these events:

    command_start     argv, cwd, versions                  (the CLI)
    scenario_loaded   name, path, sha256
    kernel_ready      kernel, compiled (bool), seconds
    run_finished      scenario, status, diverged_at, metrics, wall_time, samples
    file_written      path, size, sha256, kind ("results", "estimates", "sweep", "recording")
    point_finished    index, values, seed, status, diverged_at, metrics, wall_time (sweep, compare)
    error             message, exit_status                 (the CLI)
"""

from __future__ import annotations

import logging
from typing import Any


def emit(logger: logging.Logger, event: str, **fields: Any) -> None:
    """Record `event` with its `fields` on `logger` (a no-op unless a handler listens)."""
    if logger.isEnabledFor(logging.INFO):
        logger.info(event, extra={"event": event, "fields": fields})
