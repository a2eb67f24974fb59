"""The search space of a tuning: `--param PATH=LOW:HIGH[:log]`, each a range of one scenario value.

    estimator.gamma=10:1e5:log      γ between 10 and 10⁵, sampled uniformly in log γ
    controller.kp=0.5:20            Kp between 0.5 and 20, sampled uniformly
    estimator.order=1:2:int         a whole number between 1 and 2

PATH is any numeric value of the scenario (`frictionlab validate SCENARIO --yaml` lists them):
an estimator's gains, the controller's (kp, kd, k0, k1, adaptation_gain), a plant's, the noise.
Both bounds are checked against the scenario before anything runs (the path exists, both ends are
valid values of it); a value between them is then validated as every run's scenario is.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

from frictionlab.base.errors import UserError
from frictionlab.base.formatting import clip
from frictionlab.scenario.loading import set_path, validate
from frictionlab.scenario.model import Scenario
from frictionlab.studies.sweep.grid import finite_number

PATH = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$")
SCALES = ("log", "int")
MAX_PARAMS = 32  # a search space of more dimensions than this is a typo, not a tuning


@dataclass(frozen=True)
class Param:
    """One tuned value: its dotted `path` in the scenario, its range [low, high], sampled in log
    (`log`) or as whole numbers (`integer`); `spec` is the option as typed."""

    path: str
    low: float
    high: float
    log: bool = False
    integer: bool = False
    spec: str = ""

    @property
    def option(self) -> str:
        return f"--param {clip(self.spec or self.path)}"

    def describe(self) -> dict:
        """The parameter as JSON-able data (what the study stores, to be resumed by its own)."""
        return {
            "path": self.path,
            "low": self.low,
            "high": self.high,
            "log": self.log,
            "integer": self.integer,
        }

    def value(self, x: float) -> float | int:
        """A sampled value as the scenario takes it."""
        return round(x) if self.integer else float(x)


def parse_param(spec: str) -> Param:
    """`PATH=LOW:HIGH[:log|:int]` → Param (see the module docstring)."""
    where = f"--param {clip(spec)}"
    path, eq, text = spec.partition("=")
    path = path.strip()
    if not eq or not path:
        raise UserError(f"{where}: expected PATH=LOW:HIGH[:log], e.g. estimator.gamma=10:1e5:log")
    if not PATH.match(path):
        raise UserError(f"{where}: {clip(repr(path))} is not a dotted path of keys")
    parts = [p.strip() for p in text.split(":")]
    if len(parts) not in (2, 3):
        raise UserError(f"{where}: expected PATH=LOW:HIGH[:log], e.g. estimator.gamma=10:1e5:log")
    scale = parts[2] if len(parts) == 3 else ""
    if len(parts) == 3 and scale not in SCALES:
        raise UserError(f"{where}: {clip(repr(scale))}: expected log or int after LOW:HIGH")
    low, high = finite_number(parts[0], where, "LOW"), finite_number(parts[1], where, "HIGH")
    if not low < high:
        raise UserError(f"{where}: LOW must be below HIGH (got {parts[0]} >= {parts[1]})")
    if scale == "log" and low <= 0:
        raise UserError(f"{where}: a log range needs LOW > 0 (got {parts[0]})")
    if scale == "int" and (low != int(low) or high != int(high)):
        raise UserError(f"{where}: an int range needs whole LOW and HIGH")
    return Param(path, low, high, scale == "log", scale == "int", spec)


def parse_space(specs: Sequence[str | Param], base: Scenario) -> list[Param]:
    """The parameters, each checked against `base`: a path given once, of a value that is there
    and numeric, whose LOW and HIGH are both valid values of it."""
    params = [p if isinstance(p, Param) else parse_param(p) for p in specs]
    if not params:
        raise UserError("give at least one --param PATH=LOW:HIGH[:log], e.g. estimator.k=1:1e3:log")
    if len(params) > MAX_PARAMS:
        raise UserError(f"{len(params)} --param: more than {MAX_PARAMS}; check the command")
    data = base.to_dict()
    for i, p in enumerate(params):
        for q in params[:i]:
            if q.path == p.path:
                raise UserError(f"{p.option}: {p.path} has a range already ({q.option})")
        current = _lookup(data, p)
        if isinstance(current, bool) or not isinstance(current, (int, float)):
            raise UserError(
                f"{p.option}: {p.path} is {clip(repr(current))} in the scenario, not a number"
            )
        for end in (p.low, p.high):
            validate(assign(data, {p.path: p.value(end)}), f"{p.option} (value {end:g})")
    return params


def _lookup(data: dict, p: Param):
    node = data
    keys = p.path.split(".")
    for i, key in enumerate(keys):
        if not isinstance(node, dict) or key not in node:
            known = ", ".join(sorted(node)) if isinstance(node, dict) else ""
            at = ".".join(keys[:i]) or "the scenario"
            hint = f" ({at} has: {clip(known)})" if known else ""
            raise UserError(f"{p.option}: no value {p.path} in the scenario{hint}")
        node = node[key]
    return node


def assign(data: dict, values: dict[str, float | int]) -> dict:
    """A copy of scenario `data` with each dotted path set to its value, as `--set` sets it."""
    out = _copy(data)
    for path, value in values.items():
        set_path(out, tuple(path.split(".")), value, f"--param {path}")
    return out


def _copy(data):
    if isinstance(data, dict):
        return {k: _copy(v) for k, v in data.items()}
    if isinstance(data, list):
        return [_copy(v) for v in data]
    return data
