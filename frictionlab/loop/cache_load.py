"""Compiled code loaded from numba's cache without numba's target refresh: a faster start.

The first call of a function compiled with `cache=True` in a process loads its machine code from
numba's cache — after numba has "refreshed" its CPU target (`Cache.load_overload` →
`BaseContext.refresh`): imported about forty of its modules (the implementations of numpy's
functions, linear algebra, the random generators, typed containers, …) and installed their
lowerings and types. That is what compiling new code needs, and it is 0.2–0.3 s of CPU (the
import of `numba.np.arraymath` and the registries), a fifth of a `frictionlab run` whose loop
takes a millisecond; machine code already compiled needs none of it.

`load(dispatcher, args)` (and `call(dispatcher, *args)`, which calls it after) does what numba's dispatcher does on a cache hit (`Dispatcher.compile`:
the index entry for the arguments' types, the library rebuilt, the function registered and added
as an overload) with, of the refresh, only what compiled code needs when it runs: numba's runtime
(NRT: its C functions made known to the JIT linker, its atomic operations compiled) and the
symbols of Python's hash secret (`numba.cpython.hashing`, for code that hashes strings). The
other symbols compiled code links to — the C helpers, the math library's functions, Python's
exceptions — numba installs when its target context is created, not in the refresh; a cached
parallel function's thread pool is started by the rebuild itself (its `reload_init`). After it,
the call runs the loaded code; the next compile of anything in the process refreshes as ever.

On a miss (nothing cached for these types, this CPU or this version of the source), for an
object-mode function, under NUMBA_DISABLE_JIT, or where numba's internals are not what this
expects, it loads nothing and says so: the first call then goes numba's own way, compiling or
loading with the refresh (numba's BLAS probe deferred in either case: frictionlab.loop.blas_probe).
The names of numba's this reads are private (numba 0.59–0.68:
`Dispatcher._cache` with its `_index_key`, `_cache_file.load` and `_impl.rebuild`, and
`numba.core.runtime.rtsys`); tests/test_startup.py checks after an upgrade that a run loads its
kernel this way and imports none of the refresh's modules.
"""

from __future__ import annotations

import importlib
from typing import Any


def call(dispatcher: Any, *args: Any) -> Any:
    """`dispatcher(*args)`, its compiled code loaded first by `load` if it is cached."""
    load(dispatcher, args)
    return dispatcher(*args)


def load(dispatcher: Any, args: tuple) -> bool:
    """Load `dispatcher`'s compiled code for the types of `args` from numba's cache, without the
    target refresh (see the module docstring); True if it is loaded (now or before)."""
    try:
        return _load(dispatcher, args)
    except Exception:  # numba's internals moved, or an entry it would reject: numba's own way
        return False


def _load(dispatcher: Any, args: tuple) -> bool:
    cache = getattr(dispatcher, "_cache", None)
    if cache is None or not getattr(cache, "_enabled", False):  # no JIT, or no cache=True
        return False
    sig = tuple(dispatcher.typeof_pyval(a) for a in args)
    if sig in dispatcher.overloads:
        return True
    lock: Any = importlib.import_module("numba.core.compiler_lock").global_compiler_lock
    with lock:
        ctx = dispatcher.targetctx
        data = cache._cache_file.load(cache._index_key(sig, ctx.codegen()))
        if data is None:
            return False
        _runtime(ctx)
        cres = cache._impl.rebuild(ctx, data)
        if cres.objectmode:  # numba's path registers such code otherwise
            return False
        ctx.insert_user_function(cres.entry_point, cres.fndesc, [cres.library])
        dispatcher.add_overload(cres)
        dispatcher._cache_hits[sig] += 1
    return True


def _runtime(ctx: Any) -> None:
    """What compiled code needs of numba's refresh: the runtime and the hash secret's symbols."""
    rtsys: Any = importlib.import_module("numba.core.runtime").rtsys
    rtsys.initialize(ctx)
    importlib.import_module("numba.cpython.hashing")
