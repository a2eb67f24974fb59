"""The axes of a sweep: `--grid PATH=VALUES` parsed into a dotted path and its values.

    estimator.gamma=1,10,100          a comma list, each item read as a YAML scalar
    estimator.k=lin:1:100:5           5 values evenly spaced from 1 to 100 (numpy.linspace)
    estimator.gamma=log:1:1e4:5       5 values evenly spaced in log10 from 1 to 1e4 (numpy.geomspace)
    estimator=kalman,levant:order=2   estimator variants, as `compare --estimator` takes them

`--perturb REL` adds one more axis, `perturb`, with the values 0, +REL and −REL: each point is run
as it is and as two copies with every real-valued grid value multiplied by (1 + REL) and (1 − REL)
(`perturbation`), to show which results are properties of the point and which are roundoff-level
chance (frictionlab.studies.conditioning).

Range values are rounded to 12 significant digits, so that log:1:1e4:5 gives 1000, not
999.9999999999998, and a point is the run of `--set estimator.gamma=1000`. A comma list of
variants splits on commas outside brackets; an item with `=` and no `:` continues the variant
before it (`levant:order=2,lipschitz=1` is one variant), as a kind never holds an `=`.
Every error is a UserError naming the grid.
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import yaml

from frictionlab.base.errors import UserError
from frictionlab.base.formatting import clip
from frictionlab.scenario.loading import load_yaml
from frictionlab.scenario.variants import Variant, parse_variant, split_list

PATH = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$")
MAX_POINTS = 1_000_000  # beyond this a typo (lin:1:10:10000 twice) is more likely than intent
ESTIMATOR = "estimator"
PERTURB = "perturb"  # the axis of the copies of --perturb REL (not a scenario path)
MAX_PERTURB = 0.1  # a relative change beyond this is another point, not a perturbation


@dataclass(frozen=True)
class Axis:
    """One grid axis: the dotted `path` it sets, its `values` (Variants for the estimator axis),
    how they were given (`scale`: "list", "lin" or "log") and the option as typed (`spec`)."""

    path: str
    values: tuple[Any, ...]
    scale: str = "list"
    spec: str = ""
    option: str = ""  # how errors name it: "--grid estimator.k=1,10"; compare: "--estimator"
    perturbs: tuple[str, ...] = ()  # the perturb axis: the paths its values multiply

    @property
    def is_estimator(self) -> bool:
        return self.path == ESTIMATOR

    @property
    def is_perturbation(self) -> bool:
        return self.path == PERTURB

    @property
    def numeric(self) -> bool:
        """Whether every value is a number (a float column; else text labels)."""
        return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in self.values)

    def label(self, value: Any) -> str:
        """A value as text: a variant's label, or the YAML scalar."""
        if isinstance(value, Variant):
            return value.label
        return yaml_text(value)

    def slug(self, value: Any) -> str:
        """A value in a file name: a variant's slug, or `<last key><value>` (gamma1000)."""
        if isinstance(value, Variant):
            return value.slug
        text = re.sub(r"[^A-Za-z0-9.+-]+", "", yaml_text(value)) or "x"
        return f"{self.path.rsplit('.', 1)[-1]}{text}"

    def where(self, value: Any) -> str:
        """What an error about this value names: the option and the value."""
        if isinstance(value, Variant) and not self.spec:
            return value.option  # compare's --estimator KIND:…
        return f"{self.option} (value {clip(self.label(value))})"

    def describe(self) -> dict:
        """The axis as JSON-able data (what the sweep file stores)."""
        numeric = self.numeric
        described = {
            "path": self.path,
            "scale": self.scale,
            "spec": self.spec,
            "values": [v if numeric else self.label(v) for v in self.values],
        }
        if self.is_perturbation:
            described["perturbs"] = list(self.perturbs)
        return described


def perturbation(rel: float, paths: Sequence[str]) -> Axis:
    """The axis of `--perturb REL`: 0 (the point), +REL, −REL, multiplying `paths` by (1 + value)."""
    option = f"--perturb {rel:g}"
    if not (math.isfinite(rel) and 0 < rel <= MAX_PERTURB):
        raise UserError(
            f"{option}: REL must be > 0 and <= {MAX_PERTURB:g} (a roundoff-level copy: 1e-12 … "
            "1e-9)"
        )
    if not paths:
        raise UserError(
            f"{option}: no grid of real-valued parameters to perturb (give a --grid of one, e.g. "
            "estimator.gamma=1,10)"
        )
    return Axis(PERTURB, (0.0, rel, -rel), "list", f"{PERTURB}={rel!r}", option, tuple(paths))


def yaml_text(value: Any) -> str:
    """`value` as a YAML scalar (what `--set path=…` would take); floats exactly (repr)."""
    if isinstance(value, str):
        return value
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else yaml_text_special(value)
    text = yaml.safe_dump(value, default_flow_style=True, width=1 << 20).strip()
    return text.removesuffix("...").strip()


def yaml_text_special(value: float) -> str:
    return ".nan" if math.isnan(value) else (".inf" if value > 0 else "-.inf")


def _round(x: float) -> float:
    return float(f"{x:.12g}")


def finite_number(text: str, where: str, what: str) -> float:
    """`text` as a finite float, or a UserError naming `where` and `what` (the text clipped)."""
    try:
        x = float(text)
    except ValueError:
        raise UserError(f"{where}: {what} {clip(text)!r} is not a number") from None
    if not math.isfinite(x):
        raise UserError(f"{where}: {what} must be finite (got {clip(text)})")
    return x


def _range(kind: str, rest: str, where: str) -> tuple[float, ...]:
    parts = rest.split(":")
    if len(parts) != 3:
        raise UserError(f"{where}: expected {kind}:START:STOP:NUM, e.g. {kind}:1:1000:4")
    start = finite_number(parts[0], where, "START")
    stop = finite_number(parts[1], where, "STOP")
    digits = parts[2].strip()
    if not re.fullmatch(r"[+-]?[0-9]+", digits):
        raise UserError(f"{where}: NUM {clip(parts[2])!r} is not a whole number")
    if len(digits.lstrip("+-0")) > 12 and not digits.startswith("-"):  # refused by its size,
        raise UserError(  # before anything is made of it (int() of 5,000 digits would fail)
            f"{where}: NUM = {clip(digits, 40)} values; a grid has at most {MAX_POINTS:,} points"
        )
    num = int(digits)
    if num < 1:
        raise UserError(f"{where}: an empty range (NUM = {clip(digits, 40)}; give NUM >= 1)")
    if num > MAX_POINTS:
        raise UserError(f"{where}: NUM = {num:,} values; a grid has at most {MAX_POINTS:,} points")
    if num == 1 and start != stop:
        raise UserError(f"{where}: NUM = 1 with START != STOP: give NUM >= 2 or one value")
    if kind == "log" and (start <= 0 or stop <= 0):
        raise UserError(f"{where}: a log range needs START and STOP > 0")
    with np.errstate(all="ignore"):  # an overflow is said below, not warned of
        values = np.geomspace(start, stop, num) if kind == "log" else np.linspace(start, stop, num)
    if not np.isfinite(values).all():
        raise UserError(
            f"{where}: the range overflows float64 (STOP − START beyond 1.8e308); narrow it"
        )
    return tuple(_round(float(v)) for v in values)


def _variants(text: str, where: str) -> tuple[Variant, ...]:
    specs: list[str] = []
    items = split_list(text)
    if len(items) > MAX_POINTS:
        raise UserError(f"{where}: {len(items):,} values; a grid has at most {MAX_POINTS:,} points")
    for item in items:
        if specs and "=" in item and ":" not in item.split("=", 1)[0]:
            specs[-1] += "," + item  # a further key=value of the variant before
        else:
            specs.append(item)
    out = []
    for spec in specs:
        if not spec.strip():
            raise UserError(f"{where}: an empty value (two commas, or one at an end)")
        try:
            out.append(parse_variant(spec))
        except UserError as err:
            raise UserError(f"{where}: {str(err).removeprefix('--estimator ')}") from None
    return tuple(out)


def _items(text: str, where: str) -> tuple[Any, ...]:

    items = split_list(text)
    if len(items) > MAX_POINTS:
        raise UserError(f"{where}: {len(items):,} values; a grid has at most {MAX_POINTS:,} points")
    values = []
    for item in items:
        if not item.strip():
            raise UserError(f"{where}: an empty value (two commas, or one at an end)")
        try:
            values.append(load_yaml(item, where))
        except yaml.YAMLError:
            raise UserError(
                f"{where}: {clip(item.strip())!r} is not a YAML scalar or list"
            ) from None
    return tuple(values)


def parse_grid(spec: str) -> Axis:
    """`PATH=VALUES` → Axis (see the module docstring); the values are checked against the
    scenario later, by the plan."""
    where = f"--grid {clip(spec)}"
    path, eq, text = spec.partition("=")
    path = path.strip()
    if not eq or not path:
        raise UserError(f"{where}: expected PATH=VALUES, e.g. estimator.gamma=log:1:1e4:5")
    if not PATH.match(path):
        raise UserError(f"{where}: {clip(path)!r} is not a dotted path of keys")
    text = text.strip()
    if not text:
        raise UserError(f"{where}: no values")
    kind, _, rest = text.partition(":")
    if path == ESTIMATOR:
        values: tuple[Any, ...] = _variants(text, where)
        scale = "list"
    elif kind in ("lin", "log") and rest:
        values, scale = _range(kind, rest, where), kind
    else:
        values, scale = _items(text, where), "list"
    labels = [yaml_text(v) if not isinstance(v, Variant) else v.slug for v in values]
    seen: set[str] = set()
    repeated = None
    for label in labels:  # a set: linear (a list's count() was 140 s for 1e5 values)
        if label in seen:
            repeated = label
            break
        seen.add(label)
    if repeated is not None:
        raise UserError(f"{where}: the value {clip(repeated)} is given twice")
    return Axis(path, values, scale, spec, where)


def check_axes(axes: Sequence[Axis], zip_: bool) -> None:
    """Distinct paths, no path inside another's section, equal lengths for --zip, a sane size."""
    if not axes:
        raise UserError("give at least one --grid PATH=VALUES, e.g. estimator.gamma=log:1:1e4:5")
    for a in axes:
        if a.is_perturbation and not a.perturbs:
            raise UserError(f"{a.option}: {PERTURB} is the axis of --perturb, not a scenario path")
    if zip_ and any(a.is_perturbation for a in axes):
        raise UserError("--perturb does not combine with --zip (its copies multiply every point)")
    for a, b in itertools.combinations(axes, 2):
        if a.path == b.path:
            raise UserError(f"{b.option}: {b.path} has a grid already ({a.option})")
        first, second = sorted((a, b), key=lambda x: len(x.path))
        if second.path.startswith(first.path + "."):
            raise UserError(
                f"{second.option}: {second.path} is inside {first.path}, which {first.option} "
                "replaces"
            )
    if zip_:
        lengths = {len(a.values) for a in axes}
        if len(lengths) > 1:
            sizes = ", ".join(f"{a.path} has {len(a.values)}" for a in axes)
            raise UserError(f"--zip pairs grids of equal length ({sizes} values)")
    if points(axes, zip_) > MAX_POINTS:
        raise UserError(f"{points(axes, zip_):,} points: more than {MAX_POINTS:,}; check the grids")


def points(axes: Sequence[Axis], zip_: bool) -> int:
    """The number of points of the grids (product, or the common length with --zip)."""
    if zip_:
        return len(axes[0].values) if axes else 0
    return math.prod(len(a.values) for a in axes)


def combinations(axes: Sequence[Axis], zip_: bool) -> list[tuple[int, ...]]:
    """The points as indices into each axis' values: the product (the first axis varies
    slowest), or the i-th values together with --zip."""
    if zip_:
        return [(i,) * len(axes) for i in range(len(axes[0].values))]
    return list(itertools.product(*(range(len(a.values)) for a in axes)))
