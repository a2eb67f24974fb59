"""Registries: a dict of named components filled by a decorator.

Every pluggable block (reference, estimator, controller, integrator, and the stages of the
sensor, actuator and disturbance chains) is a pydantic model whose
class carries the facts the loop needs: its `kind` key (the default of its `kind` field, the one
place it is spelled), a one-line summary, and the module that holds its compiled functions.
Registering a class is all it takes to make it known to the scenario validator, the kernel
generator and `frictionlab list`; no switch statement lists them.

A block's module must define the compiled functions of its contract (frictionlab.model.component:
`functions`). They are defined after the class, so they are checked on the registry's first use
after the module is imported: a block whose module lacks one, or has one with other arguments or
not compiled by numba, is not registered, and asking for it is one line naming the block, its
module and what is missing.

frictionlab's own block packages are imported module by module as their kinds are asked for
(`Registry.add_package`): a `frictionlab run` of the paper's example imports the modules of the
five blocks its scenario names and the two helpers they import, 7 of the 46 block modules, each
a pydantic model or more to build (0.18 s of the start-up on a slow host, docs/scaling.md). A module is found by the kinds its source declares (`kind: Literal["key"]`), read
from the file, not imported; a kind not found so, and any listing of the registry, imports every
module of the package first, so that the laziness changes what is known by no kind.

Outside packages add estimators through the entry-point group ``frictionlab.estimators``; each entry
point names a module (or callable) whose import registers its classes.
"""

from __future__ import annotations

import difflib
import dis
import importlib
import inspect
import pkgutil
import re
import typing
from collections.abc import Iterable, Iterator
from importlib import metadata
from pathlib import Path
from typing import Any, Generic, TypeVar

import numba

from frictionlab.base.errors import UserError
from frictionlab.base.formatting import clip

T = TypeVar("T", bound=type)


def kind_of(cls: type) -> str:
    """The key of a block class: the default of its `kind: Literal["key"] = "key"` field."""
    field = getattr(cls, "model_fields", {}).get("kind")
    if field is None or not isinstance(field.default, str):
        raise TypeError(
            f'{cls.__qualname__}: a block declares its key as kind: Literal["key"] = "key"'
        )
    if typing.get_args(field.annotation) != (field.default,):
        raise TypeError(
            f"{cls.__qualname__}: its kind field is {field.annotation} with default "
            f"{field.default!r}; declare kind: Literal[{field.default!r}] = {field.default!r}"
        )
    return field.default


def contract_problem(cls: Any) -> str | None:
    """What is wrong with the compiled functions of block `cls`'s module, or None."""
    name = cls.module_name()
    try:
        module = importlib.import_module(name)
    except Exception as err:
        return f"its module {name} does not import ({err.__class__.__name__}: {err})"
    problems = []
    for function, params in cls.functions.items():
        wanted = f"{function}({', '.join(params)})"
        fn = getattr(module, function, None)
        if fn is None:
            problems.append(f"no function {wanted}")
            continue
        python = getattr(fn, "py_func", fn)
        if not callable(python):
            problems.append(f"{function} is not a function; expected {wanted}")
            continue
        if not getattr(numba.config, "DISABLE_JIT", False) and not hasattr(fn, "py_func"):
            problems.append(f"{function} is not compiled: decorate it with @numba.njit(cache=True)")
            continue
        try:
            count = len(inspect.signature(python).parameters)
        except (TypeError, ValueError):
            count = -1
        if count != len(params):
            problems.append(f"{function} takes {count} argument(s); expected {wanted}")
    emitted = getattr(cls, "emitted", None)
    if emitted is not None and not problems:
        problems += emitted_problems(module, cls.functions, emitted)
    return "; ".join(problems) or None


def emitted_problems(module: Any, functions: Iterable[str], allowed: frozenset[str]) -> list[str]:
    """The globals each function of `module` calls beyond `allowed`: its source is written into the
    generated loop module (frictionlab.loop.kernel), where only those names are defined."""
    problems = []
    for function in functions:
        python = getattr(getattr(module, function), "py_func", getattr(module, function))
        names = {
            i.argval
            for i in dis.get_instructions(python)
            if i.opname in ("LOAD_GLOBAL", "LOAD_NAME")
        }
        extra = sorted(names - allowed)
        if extra:
            problems.append(
                f"{function} uses {', '.join(extra)}: its source runs in the loop's module, "
                f"where only {', '.join(sorted(allowed))} are defined"
            )
    return problems


def import_modules(package: str, path: Iterable[str]) -> None:
    """Import every module of the block package `package` (its `__path__`): a module there
    registers its blocks on import, so a new block is one new file and no list to edit."""
    for module in pkgutil.iter_modules(path):
        importlib.import_module(f"{package}.{module.name}")


# a block's key where its class declares it: kind: Literal["key"] (kind_of)
DECLARED_KIND = re.compile(r"""\bkind\s*:\s*Literal\[\s*["']([^"']+)["']\s*\]""")


def declared_kinds(package: str, path: Iterable[str]) -> dict[str, frozenset[str] | None]:
    """Each module of the package `package` (its `__path__`) and the kinds its source declares
    (DECLARED_KIND), read from its file; None where there is no source file to read."""
    modules: dict[str, frozenset[str] | None] = {}
    for info in pkgutil.iter_modules(path):
        folder = getattr(info.module_finder, "path", None)
        kinds = None
        if folder is not None and not info.ispkg:
            try:
                text = (Path(folder) / f"{info.name}.py").read_text(encoding="utf-8")
                kinds = frozenset(DECLARED_KIND.findall(text))
            except (OSError, UnicodeDecodeError):  # bytecode alone, or unreadable: import it
                kinds = None
        modules[f"{package}.{info.name}"] = kinds
    return modules


class Registry(Generic[T]):
    """A named mapping from `kind` keys to component classes."""

    def __init__(self, what: str, entry_point_group: str | None = None):
        self.what = what
        self.entry_point_group = entry_point_group
        self._entries: dict[str, T] = {}
        self._unchecked: list[str] = []
        self._plugins_loaded = entry_point_group is None
        # modules of its block packages not imported yet → the kinds their sources declare
        self._pending: dict[str, frozenset[str] | None] = {}
        self.broken: dict[str, str] = {}  # entry point → why it did not load
        self.invalid: dict[str, str] = {}  # kind → what its module lacks

    def register(self, cls_or_kind: T | str | None = None) -> Any:
        """Class decorator: make `cls` the entry for its kind (`@R.register`). The older form
        `@R.register("key")` is accepted when the key is the class's kind."""
        if isinstance(cls_or_kind, type):
            return self._add(cls_or_kind, None)

        def decorate(cls: T) -> T:
            return self._add(cls, cls_or_kind)

        return decorate

    def _add(self, cls: T, key: str | None) -> T:
        kind = kind_of(cls)
        if key is not None and key != kind:
            raise TypeError(f"{cls.__qualname__}: registered as {key!r} but its kind is {kind!r}")
        if kind in self._entries and self._entries[kind] is not cls:
            raise ValueError(f"{self.what} {kind!r} is registered twice")
        cls.kind_key = kind  # type: ignore[attr-defined]
        self._entries[kind] = cls
        self.invalid.pop(kind, None)
        self._unchecked.append(kind)
        return cls

    def add_package(self, package: str, path: Iterable[str]) -> None:
        """The block package `package` (its `__path__`, from its `__init__`) holds blocks of this
        registry: its modules are imported when they are needed — the one whose source declares
        a kind when that kind is asked for, all of them when a kind is not found so or the
        registry is listed (see the module docstring)."""
        self._pending.update(declared_kinds(package, path))

    def _import_pending(self, kind: str | None) -> None:
        """Import the package modules not imported yet that declare `kind` (or may: no source),
        or all of them for None; then, if `kind` is still not registered, all of them."""
        while self._pending:
            names = [
                name
                for name, kinds in self._pending.items()
                if kind is None or kinds is None or kind in kinds
            ]
            for name in names:
                del self._pending[name]
                importlib.import_module(name)
            if kind is None or kind in self._entries or kind in self.invalid:
                return
            kind = None  # not where its source said: every module, as if listed

    def _ready(self, kind: str | None = None) -> None:
        """Import the package modules that `kind` needs (every one for None), load the plugins
        (once) and check the blocks registered since the last use."""
        if self._pending and (kind is None or kind not in self._entries):
            self._import_pending(kind)
        if not self._plugins_loaded and self.entry_point_group is not None:
            self._plugins_loaded = True
            for ep in metadata.entry_points(group=self.entry_point_group):
                # A broken plugin must not break the commands that do not use it: remember why,
                # and say so where its kind is looked up (unknown-key messages, `frictionlab list`).
                try:
                    loaded = ep.load()
                    if callable(loaded) and not isinstance(loaded, type):
                        loaded()
                except Exception as err:
                    dist = getattr(ep, "dist", None)
                    where = f" from {dist.name} {dist.version}" if dist is not None else ""
                    self.broken[ep.name] = f"{ep.value}{where}: {err.__class__.__name__}: {err}"
        while self._unchecked:
            kind = self._unchecked.pop()
            cls = self._entries.get(kind)
            problem = contract_problem(cls) if cls is not None else None
            if problem is not None:
                del self._entries[kind]
                self.invalid[kind] = f"{cls.module_name()}: {problem}"  # type: ignore[union-attr]

    def get(self, kind: str) -> T:
        """The entry for `kind`; an unknown key lists the known ones and the closest match."""
        self._ready(kind if isinstance(kind, str) else None)
        if not isinstance(kind, str):
            raise UserError(f"expected a name, one of: {', '.join(sorted(self))} (got {kind!r})")
        if kind in self.invalid:
            raise UserError(
                f"{self.what} {kind!r} cannot be used ({self.invalid[kind]}); fix the block"
            )
        try:
            return self._entries[kind]
        except KeyError:
            raise UserError(self.unknown_message(kind)) from None

    def unknown_message(self, kind: object) -> str:
        known = sorted(self)

        msg = f"unknown {self.what} {clip(repr(kind))}; registered: {', '.join(known)}"
        close = difflib.get_close_matches(str(kind), known, n=1)
        msg += f" (did you mean {close[0]!r}?)" if close else ""
        for name, why in self.broken.items():
            msg += f"; plugin {name!r} failed to load ({why})"
        return msg

    def __contains__(self, kind: object) -> bool:
        if not isinstance(kind, str):
            return False
        self._ready(kind)
        return kind in self._entries

    def __iter__(self) -> Iterator[str]:
        self._ready()
        return iter(list(self._entries))

    def items(self) -> list[tuple[str, T]]:
        self._ready()
        return list(self._entries.items())


REFERENCES: Registry = Registry("reference")
ESTIMATORS: Registry = Registry("estimator", entry_point_group="frictionlab.estimators")
CONTROLLERS: Registry = Registry("controller")
INTEGRATORS: Registry = Registry("integrator")
FRICTIONS: Registry = Registry("friction model")
SENSORS: Registry = Registry("sensor stage")
ACTUATORS: Registry = Registry("actuator stage")
LOADS: Registry = Registry("disturbance")

ALL: dict[str, Registry] = {
    "reference": REFERENCES,
    "estimator": ESTIMATORS,
    "controller": CONTROLLERS,
    "integrator": INTEGRATORS,
    "friction model": FRICTIONS,
    "sensor": SENSORS,
    "actuator": ACTUATORS,
    "disturbance": LOADS,
}
