"""Constant-velocity segments of a record, found from its position alone (docs/friction.md).

The record is cut into windows of WINDOW seconds and a straight line is fitted to the position
in each: its slope is the window's velocity. A window is steady when its velocity differs from
the previous window's by at most STEADY × |v| + 4 q/WINDOW (q the encoder's step: a quantised
position's slope is known to about q/WINDOW); a run of steady windows at least LONGEST seconds
long is a segment. The first DROP of each segment is left out (the friction state's transient
after the step, a few fs/σ0 of travel); the segment's velocity is the slope of a line through the
rest of its positions, its force the mean of the rest of its forces.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from frictionlab.store.force_records import ForceRecord, quantum

WINDOW = 0.1  # [s]
STEADY = 0.02
LONGEST = 0.3  # [s]
DROP = 0.4


@dataclass(frozen=True)
class Segment:
    velocity: float  # [m/s]
    force: float  # [N]
    start: float  # [s] the part used
    stop: float  # [s]
    samples: int


def slope(t: np.ndarray, y: np.ndarray) -> float:
    """The least-squares slope of y against t."""
    tc = t - t.mean()
    return float(tc @ (y - y.mean()) / (tc @ tc))


def find_segments(record: ForceRecord) -> list[Segment]:
    t, y, f = record.time, record.position, record.force
    per = max(3, round(WINDOW / record.sample_time))
    count = t.size // per
    q = quantum(y)
    speeds = np.array(
        [slope(t[i * per : (i + 1) * per], y[i * per : (i + 1) * per]) for i in range(count)]
    )
    steady = np.zeros(count, dtype=bool)
    steady[1:] = np.abs(np.diff(speeds)) <= STEADY * np.abs(speeds[1:]) + 4 * q / WINDOW
    out = []
    i = 0
    while i < count:
        if not steady[i]:
            i += 1
            continue
        j = i
        while j + 1 < count and steady[j + 1]:
            j += 1
        first, last = (i - 1) * per if i > 0 else 0, (j + 1) * per  # the window before is in too
        if (last - first) * record.sample_time >= LONGEST and abs(speeds[i]) > 0:
            keep = first + int(DROP * (last - first))
            tt, yy = t[keep:last], y[keep:last]
            out.append(
                Segment(
                    slope(tt, yy),
                    float(np.mean(f[keep:last])),
                    float(tt[0]),
                    float(tt[-1]),
                    last - keep,
                )
            )
        i = j + 1
    return out
