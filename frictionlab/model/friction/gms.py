"""The generalized Maxwell-slip model (Al-Bender, Lampaert & Swevers, "The generalized
Maxwell-slip model: a novel model for friction simulation and compensation", IEEE TAC 50(11),
2005, Sec. II): N elementary slip-blocks in parallel, element i a spring k_i [N/m] carrying a force
F_i [N] of at most a_i g(v) (Σ a_i = 1), either stuck or slipping.

    stick:  F_i' = k_i v                               while |F_i| < a_i g(v)
    slip:   F_i' = sgn(v) C (a_i − F_i/s(v)),  s(v) = sgn(v) g(v),  i.e.  C (sgn(v) a_i − F_i/g(v))
    stick → slip when F_i v > 0 and |F_i| ≥ a_i g(v) (F_i set to sgn(v) a_i g(v));
    slip → stick when the velocity turns against the element's force (F_i v ≤ 0)
    F = Σ F_i + σ1 Σ F_i'/K + σ2 v,   K = Σ k_i

C [N/s] is the attraction towards the sliding force (default σ0 vs: the slip relaxation time
g/C equals LuGre's bristle time constant g/(σ0 |v|) at |v| = vs). σ1 Σ F_i'/K is the elements'
micro-damping σ_i ż_i with σ_i = σ1 k_i/K (Lampaert, Al-Bender & Swevers, PhysCon 2003); σ1 = 0 is
the bare model. States: F_1 … F_N, then the modes m_1 … m_N (0 stick, 1 slip), 2N in all; a mode
changes only in `update`, after a step, so every integrator is first order across a switch, and
within a step an element in slip whose stage velocity has already turned uses the stick law (the
slip law would pull F_i towards the opposite limit within the step). Steady state at constant
v ≠ 0: F_i = sgn(v) a_i g(v), F = sgn(v) g(v) + σ2 v. The record's `bristle` is Σ F_i / K.

Default elements: N break displacements Δ_i = a_i fs/k_i geometric over [0.1, 4] fs/σ0, the k_i
chosen so that the virgin presliding curve Σ min(k_i x, a_i fs) passes through LuGre's
quasi-static one, fs (1 − exp(−σ0 x/fs)), at every Δ_i and reaches fs at the last (the lab's
choice to make GMS comparable with LuGre; Al-Bender et al. identify them from data). Then
K = (1 − e^(−0.1))/0.1 σ0 = 0.952 σ0.
"""

from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field, model_validator

from frictionlab.model.component import Friction
from frictionlab.model.friction.curve import sgn, stribeck_curve
from frictionlab.model.friction.lugre import stiction_above_coulomb
from frictionlab.model.lugre import SIGMA0, SIGMA1, SIGMA2, stribeck
from frictionlab.model.registry import FRICTIONS
from frictionlab.model.vectors import like

COUNT, ATTRACTION, ELEMENTS = 7, 8, 9  # N, C [N/s], then k_1 … k_N, a_1 … a_N
SPREAD = (0.1, 4.0)  # the default break displacements, in units of fs/σ0


def default_elements(sigma0: float, fs: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(k_i [N/m], a_i) whose virgin curve interpolates fs (1 − exp(−σ0 x/fs)) (module doc)."""
    zs = fs / sigma0
    d = zs * np.geomspace(SPREAD[0], SPREAD[1], n) if n > 1 else np.array([zs])
    f = fs * (1.0 - np.exp(-d / zs))
    f[-1] = fs
    slopes = np.diff(f, prepend=0.0) / np.diff(d, prepend=0.0)
    k = slopes - np.append(slopes[1:], 0.0)
    return k, k * d / fs


@FRICTIONS.register
class GMS(Friction):
    """Generalized Maxwell-slip friction (Al-Bender et al. 2005): N elements, 2N states."""

    summary = "generalized Maxwell-slip (Al-Bender et al. 2005): N elements, 2N states"

    kind: Literal["gms"] = "gms"
    sigma0: float = Field(
        5.0, gt=0, description="σ0 of the LuGre presliding curve the default elements follow [N/m]"
    )
    sigma1: float = Field(4.47213595499958, ge=0, description="micro-damping σ1 [N s/m]")
    sigma2: float = Field(0.01, ge=0, description="viscous coefficient σ2 [N s/m]")
    fc: float = Field(1.0, gt=0, description="Coulomb level fc [N]")
    fs: float = Field(1.5, gt=0, description="stiction level fs [N]")
    vs: float = Field(0.1, gt=0, description="Stribeck velocity vs [m/s]")
    elements: int = Field(6, ge=1, le=200, description="N, the number of elements")
    attraction: float | None = Field(None, gt=0, description="C [N/s]; null: sigma0 vs")
    stiffness: list[float] | None = Field(
        None, description="k_1 … k_N [N/m], each > 0; null: the default elements"
    )
    weights: list[float] | None = Field(
        None, description="a_1 … a_N, each > 0, summing to 1; with stiffness"
    )

    @model_validator(mode="after")
    def _elements(self):
        stiction_above_coulomb(self.fc, self.fs)
        if (self.stiffness is None) != (self.weights is None):
            raise ValueError("stiffness: give stiffness and weights together, or neither")
        if self.stiffness is not None and self.weights is not None:
            for name, values in (("stiffness", self.stiffness), ("weights", self.weights)):
                if len(values) != self.elements:
                    raise ValueError(
                        f"{name}: need one per element ({self.elements}), got {len(values)}"
                    )
                if min(values) <= 0:
                    raise ValueError(f"{name}: each must be > 0 (got {min(values):g})")
            if abs(sum(self.weights) - 1.0) > 1e-9:
                raise ValueError(f"weights: must sum to 1 (got {sum(self.weights):.12g})")
        return self

    def element_values(self) -> tuple[np.ndarray, np.ndarray]:
        """(k_i [N/m], a_i)."""
        if self.stiffness is not None and self.weights is not None:
            return np.array(self.stiffness, dtype=float), np.array(self.weights, dtype=float)
        return default_elements(self.sigma0, self.fs, self.elements)

    def vector(self, mass: float) -> np.ndarray:
        k, a = self.element_values()
        c = self.sigma0 * self.vs if self.attraction is None else self.attraction
        head = [mass, float(k.sum()), self.sigma1, self.sigma2, self.fc, self.fs, self.vs]
        return np.array([*head, self.elements, c, *k, *a], dtype=np.float64)

    def initial_state(self, bristle: float) -> np.ndarray:
        """Every element deflected by `bristle`, its force clipped to a_i fs, all stuck."""
        k, a = self.element_values()
        forces = np.clip(k * bristle, -a * self.fs, a * self.fs)
        return np.concatenate([forces, np.zeros(self.elements)])

    def steady(self, v) -> np.ndarray:
        return stribeck_curve(self.vector(1.0), v)

    def lugre_equivalent(self) -> dict[str, float | None]:
        k, _ = self.element_values()
        return {"sigma0": float(k.sum()), "sigma1": self.sigma1, "sigma2": self.sigma2}


@njit(cache=True, inline="always")
def rates(p, v, u, s):
    n = int(p[COUNT])
    g = stribeck(p, v)
    sv = sgn(v)
    ds = np.empty(2 * n)
    for i in range(n):
        # slipping only while the velocity keeps the sign of the element's force: a stage whose
        # velocity has turned sees the element stuck already (its mode flips after the step)
        if s[n + i] == 0.0 or s[i] * v <= 0.0:
            ds[i] = p[ELEMENTS + i] * v
        else:
            ds[i] = p[ATTRACTION] * (sv * p[ELEMENTS + n + i] - s[i] / g)
        ds[n + i] = 0.0
    return like(ds, s)


@njit(cache=True, inline="always")
def force(p, v, u, s, ds):
    n = int(p[COUNT])
    f = 0.0
    df = 0.0
    for i in range(n):
        f += s[i]
        df += ds[i]
    return f + p[SIGMA1] * df / p[SIGMA0] + p[SIGMA2] * v


@njit(cache=True, inline="always")
def update(p, u, x):
    n = int(p[COUNT])
    v = x[1]
    g = stribeck(p, v)
    out = np.empty(2 + 2 * n)
    for i in range(2 + 2 * n):
        out[i] = x[i]
    for i in range(n):
        fi = out[2 + i]
        limit = p[ELEMENTS + n + i] * g
        if out[2 + n + i] == 0.0:
            if fi * v > 0.0 and abs(fi) >= limit:
                out[2 + n + i] = 1.0
                out[2 + i] = sgn(v) * limit
        elif fi * v <= 0.0:
            out[2 + n + i] = 0.0
    return like(out, x)


@njit(cache=True, inline="always")
def deflection(p, s):
    n = int(p[COUNT])
    f = 0.0
    for i in range(n):
        f += s[i]
    return f / p[SIGMA0]
