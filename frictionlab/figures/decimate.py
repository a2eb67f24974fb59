"""What is drawn of a long signal, and the y-range of a signal that blew up.

Decimation for drawing: a line of n samples in an axes c pixels wide cannot show more than about
2c distinct values. `envelope` splits the samples into c runs of equal length (one per pixel
column, as the samples are equally spaced in time) and keeps each run's minimum and maximum in the
order they occur, so every peak and every spike of the full signal is still on the figure, and a
300,000-sample run is drawn from 2,000 points (the figure says so). Only the drawing is thinned:
nothing here feeds a number.

The y-range of a diverged run: the last samples before the divergence limit grow without bound
(10⁵ N of control a few ms before |y| passes 10⁶ m), and an axis scaled to them shows the run as a
flat line and a wall. `before_blow_up` gives the time from which a signal left the range it had: the
first sample whose magnitude exceeds GROWTH times the largest magnitude of the first half of the
record. The axes are scaled to the samples before it; the rest runs off the axis towards the
divergence marker.
"""

from __future__ import annotations

import math

import numpy as np

GROWTH = 10.0  # a diverged signal has blown up once it is this many times its first half's range


def envelope(t: np.ndarray, y: np.ndarray, columns: int) -> tuple[np.ndarray, np.ndarray]:
    """(t, y) thinned to the minimum and maximum of each of `columns` equal runs of samples, in
    time order; unchanged when there are no more than 2 × `columns` samples. Non-finite values
    are NaN (a gap in the line); a run with none finite gives a gap."""
    y = np.where(np.isfinite(y), y, np.nan)
    n = y.size
    if columns < 1 or n <= 2 * columns:
        return t, y
    m = -(-n // columns)  # samples per run
    full = n // m
    keep = [_extremes(y[: full * m].reshape(full, m), 0)]
    if full * m < n:  # the last, shorter run
        keep.append(_extremes(y[full * m :].reshape(1, -1), full * m))
    idx = np.concatenate(keep)
    return t[idx], y[idx]


def _extremes(block: np.ndarray, offset: int) -> np.ndarray:
    """Indices (into the whole signal) of each row's min and max, in order of occurrence."""
    finite = np.isfinite(block)
    lo = np.where(finite, block, np.inf).argmin(axis=1)
    hi = np.where(finite, block, -np.inf).argmax(axis=1)
    base = offset + np.arange(block.shape[0]) * block.shape[1]
    return (base[:, None] + np.sort(np.stack([lo, hi], axis=1), axis=1)).ravel()


def before_blow_up(t: np.ndarray, values: list[np.ndarray], diverged_at: float) -> float:
    """The first time at which any of `values` (signals on the times `t`) exceeds GROWTH times
    the largest magnitude of all of them over t ≤ diverged_at / 2 (at least the first sample);
    +inf if none does. A run whose signals are all zero there gets +inf too."""
    if t.size == 0 or not values:
        return math.inf
    first_half = max(int(np.searchsorted(t, 0.5 * diverged_at, side="right")), 1)
    scale = 0.0
    for v in values:
        head = np.abs(v[:first_half])
        head = head[np.isfinite(head)]
        if head.size:
            scale = max(scale, float(head.max()))
    if scale == 0.0:
        return math.inf
    first = math.inf
    for v in values:
        with np.errstate(invalid="ignore"):
            out = np.flatnonzero(~(np.abs(v) <= GROWTH * scale))  # NaN and inf count as out
        if out.size:
            first = min(first, float(t[out[0]]))
    return first


def data_range(values: list[np.ndarray], mask: np.ndarray | None = None) -> tuple[float, float]:
    """(min, max) over the finite values (where `mask`), padded by 5 % of the span (of
    max(1, |value|) around a constant); (nan, nan) when there are none."""
    lo, hi = math.inf, -math.inf
    for v in values:
        w = v if mask is None else v[mask]
        w = w[np.isfinite(w)]
        if w.size:
            lo, hi = min(lo, float(w.min())), max(hi, float(w.max()))
    if lo > hi:
        return math.nan, math.nan
    pad = 0.05 * ((hi - lo) if hi > lo else max(1.0, abs(lo)))
    return lo - pad, hi + pad
