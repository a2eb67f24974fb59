"""Registries: a dict of named components filled by a decorator.

Every pluggable block (reference, estimator, controller, integrator) is a pydantic model whose
class carries the facts the loop needs: its `kind` key, a one-line summary, and the module that holds
its compiled functions. Registering a class is all it takes to make it known to the scenario
validator, the kernel generator and `frictionlab list`; no switch statement lists them.

Outside packages add estimators through the entry-point group ``frictionlab.estimators``; each entry
point names a module (or callable) whose import registers its classes.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable, Iterator
from importlib import metadata
from typing import Generic, TypeVar

from frictionlab.errors import UserError

T = TypeVar("T", bound=type)


class Registry(Generic[T]):
    """A named mapping from `kind` keys to component classes."""

    def __init__(self, what: str, entry_point_group: str | None = None):
        self.what = what
        self.entry_point_group = entry_point_group
        self._entries: dict[str, T] = {}
        self._plugins_loaded = entry_point_group is None
        self.broken: dict[str, str] = {}  # entry point → why it did not load

    def register(self, kind: str) -> Callable[[T], T]:
        """Class decorator: make `cls` the entry for `kind`."""

        def decorate(cls: T) -> T:
            if kind in self._entries and self._entries[kind] is not cls:
                raise ValueError(f"{self.what} {kind!r} is registered twice")
            cls.kind_key = kind
            self._entries[kind] = cls
            return cls

        return decorate

    def _load_plugins(self) -> None:
        if self._plugins_loaded:
            return
        self._plugins_loaded = True
        for ep in metadata.entry_points(group=self.entry_point_group):
            # A broken plugin must not break the commands that do not use it: remember why, and
            # say so where its kind would be looked up (unknown-key messages, `frictionlab list`).
            try:
                loaded = ep.load()
                if callable(loaded) and not isinstance(loaded, type):
                    loaded()
            except Exception as err:
                dist = getattr(ep, "dist", None)
                where = f" from {dist.name} {dist.version}" if dist is not None else ""
                self.broken[ep.name] = f"{ep.value}{where}: {err.__class__.__name__}: {err}"

    def get(self, kind: str) -> T:
        """The entry for `kind`; an unknown key lists the known ones and the closest match."""
        self._load_plugins()
        if not isinstance(kind, str):
            raise UserError(f"expected a name, one of: {', '.join(sorted(self))} (got {kind!r})")
        try:
            return self._entries[kind]
        except KeyError:
            raise UserError(self.unknown_message(kind)) from None

    def unknown_message(self, kind: object) -> str:
        known = sorted(self)
        msg = f"unknown {self.what} {kind!r}; registered: {', '.join(known)}"
        close = difflib.get_close_matches(str(kind), known, n=1)
        msg += f" (did you mean {close[0]!r}?)" if close else ""
        for name, why in self.broken.items():
            msg += f"; plugin {name!r} failed to load ({why})"
        return msg

    def __contains__(self, kind: object) -> bool:
        self._load_plugins()
        return isinstance(kind, str) and kind in self._entries

    def __iter__(self) -> Iterator[str]:
        self._load_plugins()
        return iter(list(self._entries))

    def items(self) -> list[tuple[str, T]]:
        self._load_plugins()
        return list(self._entries.items())


REFERENCES: Registry = Registry("reference")
ESTIMATORS: Registry = Registry("estimator", entry_point_group="frictionlab.estimators")
CONTROLLERS: Registry = Registry("controller")
INTEGRATORS: Registry = Registry("integrator")

ALL = {
    "reference": REFERENCES,
    "estimator": ESTIMATORS,
    "controller": CONTROLLERS,
    "integrator": INTEGRATORS,
}
