"""Identification of a LuGre friction model from records of force and position
(`frictionlab identify`, docs/friction.md).

    >>> from frictionlab.store.force_records import load_force_record
    >>> from frictionlab.studies.identify import identify, plant_section
    >>> result = identify(load_force_record("steps.csv"), load_force_record("chirp.csv"), mass=1.0)
    >>> result.values, result.curve.spread, result.presliding.interval
    >>> plant_section(result)          # {"mass": …, "friction": {"kind": "lugre", …}}

Two experiments, as the presets configs/identify/*.yaml run them on a simulated plant:

1. the Stribeck curve (fc, fs, vs, σ2) from constant-velocity segments of a velocity-driven
   record (frictionlab.studies.identify.segments, .curve);
2. σ0, σ1 from a force-driven presliding record, by output error with the curve held
   (frictionlab.studies.identify.presliding).

The mass is known (given, or the record's results file says it). The uncertainty of each value
is the spread of refits: on the curve's residuals resampled (the segments are independent), and
on re-simulated presliding experiments (its residuals are not); the Jacobian std is given beside
it, and it understates σ0, σ1 (measured, docs/friction-report.md). A package of its own in `studies`:
it runs simulations (the presliding fit replays the record through the compiled loop), and its
parts — the segments, the curve, the output-error fit, the least squares — are each a small
module a notebook can use alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from frictionlab.base.errors import UserError
from frictionlab.store.force_records import ForceRecord
from frictionlab.studies.identify import curve, presliding
from frictionlab.studies.identify.fits import Fit
from frictionlab.studies.identify.segments import LONGEST, Segment, find_segments
from frictionlab.studies.statistics import LEVEL

ORDER = ("sigma0", "sigma1", "sigma2", "fc", "fs", "vs")  # as the plant section writes them


@dataclass
class Identification:
    mass: float
    curve: Fit | None = None
    presliding: Fit | None = None
    segments: list[Segment] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def fits(self) -> list[Fit]:
        return [f for f in (self.presliding, self.curve) if f is not None]

    @property
    def values(self) -> dict[str, float]:
        out: dict[str, float] = {}
        for f in self.fits:
            out.update(f.values)
        return {k: out[k] for k in ORDER if k in out}


def identify(
    curve_record: ForceRecord,
    presliding_record: ForceRecord | None = None,
    *,
    mass: float | None = None,
    trials: int = 20,
    seed: int = 1,
    substeps: int = presliding.SUBSTEPS,
) -> Identification:
    """Fit the curve to `curve_record`'s constant-velocity segments, then σ0, σ1 to
    `presliding_record` (if given) with the plant's `mass` (default: the records' own); `trials`
    refits each for the spread (0: the Jacobian std alone), from numpy PCG64(`seed`)."""
    mass = mass if mass is not None else (presliding_record or curve_record).mass
    if presliding_record is not None and mass is None:
        raise UserError("identify: give the plant's mass (--mass): the record does not say it")
    found = find_segments(curve_record)
    try:
        fitted = curve.fit_curve(found)
    except ValueError as err:
        raise UserError(
            f"{curve_record.path}: {err}; the velocity must be held constant for at least "
            f"{LONGEST:g} s at several speeds (configs/identify/velocity-steps.yaml)"
        ) from None
    if trials:
        curve.resample(found, fitted, trials, seed)
    result = Identification(float(mass) if mass is not None else float("nan"), fitted, None, found)
    if curve_record.drive and curve_record.drive != "velocity-drive":
        result.notes.append(
            f"{curve_record.path}: a {curve_record.drive} run; the curve's segments need a "
            "held velocity (a velocity drive)"
        )
    if presliding_record is not None and mass is not None:
        values = {k: fitted.values[k] for k in ("sigma2", "fc", "fs", "vs")}
        pre = presliding.fit_presliding(presliding_record, mass, values, substeps)
        if trials:
            presliding.trials(presliding_record, mass, values, pre, trials, seed, substeps)
        result.presliding = pre
    return result


def plant_section(result: Identification) -> dict:
    """The scenario's `plant` section of the identified model: LuGre when σ0, σ1 were fitted,
    else the static Stribeck curve (docs/model.md §10)."""
    values = {k: float(v) for k, v in result.values.items()}
    if result.presliding is None:
        values = {k: values[k] for k in ("sigma2", "fc", "fs", "vs")}
    values["fs"] = max(
        values["fs"], values["fc"]
    )  # within the fit's error of a curve without a drop
    kind = "lugre" if result.presliding is not None else "stribeck"
    return {"mass": result.mass, "friction": {"kind": kind, **values}}


UNITS = {"sigma0": "N/m", "sigma1": "N s/m", "sigma2": "N s/m", "fc": "N", "fs": "N", "vs": "m/s"}


def rows(result: Identification) -> list[dict]:
    """One row per parameter: value, unit, Jacobian std, the refits' std and interval."""
    out = []
    for f in result.fits:
        for name in ORDER:
            if name not in f.values:
                continue
            low, high = f.interval.get(name, (float("nan"), float("nan")))
            out.append(
                {
                    "parameter": name,
                    "value": f.values[name],
                    "unit": UNITS[name],
                    "jacobian_std": f.jacobian_std[name],
                    "std": f.spread.get(name, float("nan")),
                    "low": low,
                    "high": high,
                    "method": f.method,
                }
            )
    return sorted(out, key=lambda r: ORDER.index(r["parameter"]))


def section_text(result: Identification, command: str = "") -> str:
    """The plant section as YAML, each value with its uncertainty in a comment."""
    section = plant_section(result)
    spread = {r["parameter"]: r for r in rows(result)}
    lines = [
        "# Identified by frictionlab identify (docs/friction.md)"
        + (f": {command}" if command else "")
    ]
    for f in result.fits:
        if f.method:
            lines.append(
                f"# spread: {f.method}; ± is one std of the refits, [ ] their {LEVEL:.0%} interval"
            )
    lines += [
        "plant:",
        f"  mass: {section['mass']!r}",
        "  friction:",
        f"    kind: {section['friction']['kind']}",
    ]
    for name, value in section["friction"].items():
        if name == "kind":
            continue
        r = spread[name]
        note = f"[{UNITS[name]}]"
        if math.isfinite(r["std"]):
            note += f" ± {r['std']:.3g} [{r['low']:.6g}, {r['high']:.6g}]"
        note += f"; Jacobian std {r['jacobian_std']:.3g}"
        lines.append(f"    {name}: {value!r:<24} # {note}")
    return "\n".join(lines) + "\n"
