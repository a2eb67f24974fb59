"""The time law of an open-loop drive (docs/model.md §11): a piecewise-linear table plus a sine
or a linear chirp,

    w(t) = P(t) + A sin(φ(t)),   φ(t) = 2π (f0 t + (f1 − f0) t²/(2T)) + φ0   for t ≤ T,
                                  continuing at f1 after T (φ' = 2π f1)

P passes through the points (t_j, w_j), linear between them and held at the end values outside;
a time given twice is a step (the later point holds from that time on). A ramp is two points, a
hold three, steps repeated times; f1 = f0 (the default) is a sine. The drive samples w at t_k and
holds it over the sample, as every controller's output is held (docs/simulation.md step 6).

Parameter vector (after the drive's own head): n, t_1 … t_n, w_1 … w_n, A, f0, f1, T, φ0.
"""

from __future__ import annotations

import itertools
import math
from functools import cached_property

import numpy as np
from numba import njit
from pydantic import Field, field_validator

from frictionlab.model.component import Section


class Profile(Section):
    """w(t) = P(t) + A sin(φ(t)) (module doc); the unit is the drive's (N, m/s)."""

    points: list[tuple[float, float]] = Field(
        [(0.0, 0.0)], min_length=1, description="(t [s], w) of the piecewise-linear part"
    )
    amplitude: float = Field(0.0, description="A of the sine or chirp")
    frequency: float = Field(1.0, ge=0, description="f0 [Hz] at t = 0")
    frequency_end: float | None = Field(None, ge=0, description="f1 [Hz] at t = T; null: f0")
    sweep: float | None = Field(None, gt=0, description="T [s] of the chirp; null: the run's")
    phase: float = Field(0.0, description="φ0 [rad]")

    @field_validator("points")
    @classmethod
    def _times_do_not_decrease(cls, points):
        for (t0, _), (t1, _) in itertools.pairwise(points):
            if t1 < t0:
                raise ValueError(f"time {t1:g} s comes after {t0:g} s; the times must not decrease")
        return points

    @cached_property
    def table(self) -> np.ndarray:
        """The points as an (n, 2) array (made once: a replayed record has one per sample)."""
        return np.asarray(self.points, dtype=np.float64).reshape(-1, 2)

    def vector(self, duration: float) -> np.ndarray:
        table = self.table
        f1 = self.frequency if self.frequency_end is None else self.frequency_end
        sweep = duration if self.sweep is None else self.sweep
        tail = [self.amplitude, self.frequency, f1, sweep, self.phase]
        return np.concatenate([[len(table)], table[:, 0], table[:, 1], tail]).astype(np.float64)


@njit(cache=True)
def evaluate(p, start, t):
    """w(t) of the profile whose vector begins at p[start]."""
    n = int(p[start])
    times = p[start + 1 : start + 1 + n]
    values = p[start + 1 + n : start + 1 + 2 * n]
    j = np.searchsorted(times, t, side="right") - 1
    if j < 0:
        w = values[0]
    elif j >= n - 1:
        w = values[n - 1]
    else:
        w = values[j] + (values[j + 1] - values[j]) * (t - times[j]) / (times[j + 1] - times[j])
    a, f0, f1, sweep, phase = p[start + 1 + 2 * n : start + 6 + 2 * n]
    if a == 0.0:
        return w
    if t <= sweep:
        cycles = f0 * t + (f1 - f0) * t * t / (2.0 * sweep)
    else:
        cycles = f0 * sweep + (f1 - f0) * sweep / 2.0 + f1 * (t - sweep)
    return w + a * math.sin(2.0 * math.pi * cycles + phase)
