"""Registries: a block's key comes from its `kind` field, its module's contract is checked, and
every registered block (references, estimators, controllers, integrators, the chains' stages)
keeps its contract. The references' derivatives: tests/test_references.py."""

import importlib
import sys
import textwrap
from typing import Literal

import numpy as np
import pytest

import frictionlab.scenario.model  # noqa: F401  (fills the registries)
from frictionlab.base.errors import UserError
from frictionlab.model.component import Estimator
from frictionlab.model.registry import ALL, ESTIMATORS, Registry, kind_of
from tests.conftest import scenario

BLOCKS = [(what, kind) for what, registry in ALL.items() for kind in sorted(registry)]


@pytest.mark.parametrize(("what", "kind"), BLOCKS)
def test_every_block_keeps_its_contract(what, kind):
    cls = ALL[what].get(kind)
    assert cls.kind_key == kind == kind_of(cls)
    assert cls.summary, f"{what} {kind} has no summary for `frictionlab list`"
    module = importlib.import_module(cls.module_name())
    for function in cls.functions:
        assert callable(getattr(module, function)), (kind, function)
    assert not ALL[what].invalid and not ALL[what].broken


def test_there_is_a_block_of_each_sort():
    assert {what for what, _ in BLOCKS} == set(ALL)


def test_the_key_is_taken_from_the_kind_field():
    registry = Registry("estimator")

    @registry.register
    class Plain(Estimator):
        kind: Literal["plain"] = "plain"

    assert Plain.kind_key == "plain" and registry._entries["plain"] is Plain
    with pytest.raises(TypeError, match="registered as 'other' but its kind is 'plain'"):
        registry.register("other")(Plain)
    with pytest.raises(TypeError, match='kind: Literal\\["key"\\] = "key"'):

        @registry.register
        class Keyless(Estimator):
            pass


CONTRACT_CASES = {
    "no update": ("init", None, "no function update(p, s, ym, v, ts, out)"),
    "wrong arguments": ("init", "def update(p, s, ym, ts, out):", "update takes 5 argument(s)"),
    "not compiled": ("init", "plain", "update is not compiled: decorate it with @numba.njit"),
}


@pytest.mark.parametrize("case", sorted(CONTRACT_CASES))
def test_a_block_that_breaks_its_contract_is_one_line_naming_block_module_and_what(
    case, tmp_path, monkeypatch
):
    """A block whose module lacks a contract function is refused when first asked for, in one
    line, instead of failing inside the generated kernel."""
    _, update, expected = CONTRACT_CASES[case]
    body = {
        None: "",
        "plain": "def update(p, s, ym, v, ts, out):\n    return 0.0\n",
    }.get(update, f"@njit(cache=True)\n{update}\n    return 0.0\n")
    name = f"broken_block_{case.replace(' ', '_')}"
    (tmp_path / f"{name}.py").write_text(
        textwrap.dedent(
            f'''
            from typing import Literal
            from numba import njit
            from frictionlab.model.component import Estimator
            from frictionlab.model.registry import ESTIMATORS

            @ESTIMATORS.register
            class Broken(Estimator):
                summary = "broken on purpose"
                kind: Literal["{name}"] = "{name}"

            @njit(cache=True)
            def init(p, s, ym0):
                pass

            '''
        )
        + body
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(ESTIMATORS, "_entries", dict(ESTIMATORS._entries))
    monkeypatch.setattr(ESTIMATORS, "invalid", dict(ESTIMATORS.invalid))
    importlib.import_module(name)
    try:
        assert name not in ESTIMATORS
        with pytest.raises(UserError) as err:
            scenario("full-state", f"estimator.kind={name}")
        message = str(err.value)
        assert len(message.splitlines()) == 1
        assert f"estimator {name!r} cannot be used ({name}: {expected}" in message
    finally:
        sys.modules.pop(name, None)


def test_blocks_signals_are_distinct_from_the_core():
    sc = scenario("paper")
    names = [s.name for s in sc.layout().signals]
    assert len(names) == len(set(names))
    assert np.sum([s.width for s in sc.layout().signals]) == sc.layout().width


def test_a_block_package_imports_every_module_in_it(tmp_path, monkeypatch):
    """A new block is one new file: the package's modules are imported (and so registered)."""
    from frictionlab.model.registry import import_modules

    package = tmp_path / "blocks_pkg"
    package.mkdir()
    (package / "__init__.py").write_text("")
    for name in ("one", "two"):
        (package / f"{name}.py").write_text(f"import builtins\nbuiltins.SEEN_{name.upper()} = 1\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    import builtins

    import blocks_pkg

    import_modules("blocks_pkg", blocks_pkg.__path__)
    try:
        assert builtins.SEEN_ONE == builtins.SEEN_TWO == 1
    finally:
        for name in ("blocks_pkg", "blocks_pkg.one", "blocks_pkg.two"):
            sys.modules.pop(name, None)
        del builtins.SEEN_ONE, builtins.SEEN_TWO


LAZY_BLOCK = """
from typing import Literal

from frictionlab.model.component import Estimator
from blocks_lazy import REGISTRY


@REGISTRY.register
class Block(Estimator):
    summary = "a test block"
    kind: Literal[{kind!r}] = {kind!r}
{hidden}
"""

# a block whose kind its source does not spell as `kind: Literal["key"]`
HIDDEN = """

KIND = "hid" + "den"


@REGISTRY.register
class Hidden(Estimator):
    summary = "a test block"
    kind: Literal[KIND] = KIND
"""


@pytest.fixture
def lazy_package(tmp_path, monkeypatch):
    """A block package `blocks_lazy` added to a registry of its own, modules `one` (kind "one"),
    `two` (kind "two") and `three` (kind "three", and a kind "hidden" its source does not
    declare); the registry and the names of the package's modules imported so far."""
    package = tmp_path / "blocks_lazy"
    package.mkdir()
    (package / "__init__.py").write_text(
        "from frictionlab.model.registry import Registry\n"
        'REGISTRY = Registry("estimator")\n'
        "REGISTRY.add_package(__name__, __path__)\n"
    )
    for name in ("one", "two", "three"):
        hidden = HIDDEN if name == "three" else ""
        (package / f"{name}.py").write_text(LAZY_BLOCK.format(kind=name, hidden=hidden))
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr("frictionlab.model.registry.contract_problem", lambda cls: None)
    import blocks_lazy

    def imported() -> list[str]:
        return sorted(m.split(".")[1] for m in sys.modules if m.startswith("blocks_lazy."))

    try:
        yield blocks_lazy.REGISTRY, imported
    finally:
        for name in [m for m in sys.modules if m.startswith("blocks_lazy")]:
            sys.modules.pop(name)


def test_a_block_package_imports_the_module_of_the_kind_asked_for(lazy_package):
    """A kind's module is found from its source and imported alone; the others on need."""
    registry, imported = lazy_package
    assert imported() == []
    assert registry.get("two").kind_key == "two"
    assert "one" not in imported() and imported() == ["two"]
    assert "three" in registry and imported() == ["three", "two"]


def test_a_kind_its_source_does_not_declare_imports_every_module(lazy_package):
    """`hidden` is not spelled as a Literal in any source: every module is imported to find
    it, as before the laziness; an unknown kind lists every registered one."""
    registry, imported = lazy_package
    assert registry.get("hidden").kind_key == "hidden"
    assert imported() == ["one", "three", "two"]
    with pytest.raises(UserError, match="registered: hidden, one, three, two"):
        registry.get("four")


def test_listing_a_block_package_imports_every_module(lazy_package):
    registry, imported = lazy_package
    assert sorted(registry) == ["hidden", "one", "three", "two"]
    assert imported() == ["one", "three", "two"]


def test_an_unknown_kind_imports_every_module_to_say_so(lazy_package):
    registry, imported = lazy_package
    assert "four" not in registry
    assert imported() == ["one", "three", "two"]
