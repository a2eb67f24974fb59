"""Small vectors as tuples in compiled code: the plant state x = (y, v, s…) and its rates.

A plant state of a fixed length is a tuple, which numba keeps in registers where an array would
live in memory: the loop on the paper's plant, x = (y, v, z), runs as fast as it did on three
scalars (docs/simulation.md, "Speed"), and a friction model with 2N states uses the same
integrators. numba has no element-wise arithmetic on tuples, so each function below is written
out for the tuple's length when a kernel is compiled (`numba.extending.overload`, inlined): the
arithmetic per element is the expression in its docstring, in that order, never a reassociated
form, so that a result does not depend on how it was vectorised. In plain Python (tests,
NUMBA_DISABLE_JIT=1) the same functions run element by element.
"""

from __future__ import annotations

import inspect
import math

from numba.extending import overload


def axpy(x, a, k):
    """x + a k: x[i] + a * k[i]."""
    return tuple(xi + a * ki for xi, ki in zip(x, k, strict=True))


def add(a, b):
    """a + b: a[i] + b[i]."""
    return tuple(ai + bi for ai, bi in zip(a, b, strict=True))


def scale(c, a):
    """c a: c * a[i]."""
    return tuple(c * ai for ai in a)


def states(x):
    """The friction model's states of a plant state: x[2], x[3], …"""
    return tuple(x[2:])


def join(y, v, s):
    """The plant state (y, v, s[0], s[1], …)."""
    return (y, v, *s)


def like(values, t):
    """The first len(t) entries of the array `values`, as a tuple (a model that computes its
    rates in an array returns them so)."""
    return tuple(values[i] for i in range(len(t)))


def all_finite(x):
    """Whether every entry is finite."""
    return all(math.isfinite(xi) for xi in x)


def _written_out(function, sized: str, element: str, start: int = 0, head: str = "", sep=", "):
    """Register the compiled form of `function`: `head` then `element` for i = start … len(sized)
    − 1, as a tuple (sep ", ") or joined by `sep`."""
    arguments = ", ".join(inspect.signature(function).parameters)
    position = list(inspect.signature(function).parameters).index(sized)

    def typing(*types) -> object:
        n = len(types[position])
        parts = [element.format(i=i) for i in range(start, n)]
        if sep == ", ":
            body = "(" + head + "".join(p + ", " for p in parts) + ")"
        else:
            body = sep.join(parts) or "True"
        namespace: dict = {"math": math}
        exec(f"def impl({arguments}):\n    return {body}\n", namespace)
        return namespace["impl"]

    # overload() reads the typing function's signature: give it the function's own
    namespace = {"typing": typing}
    exec(f"def entry({arguments}):\n    return typing({arguments})\n", namespace)
    overload(function, inline="always")(namespace["entry"])


_written_out(axpy, "x", "x[{i}] + a * k[{i}]")
_written_out(add, "a", "a[{i}] + b[{i}]")
_written_out(scale, "a", "c * a[{i}]")
_written_out(states, "x", "x[{i}]", start=2)
_written_out(join, "s", "s[{i}]", head="y, v, ")
_written_out(like, "t", "values[{i}]")
_written_out(all_finite, "x", "math.isfinite(x[{i}])", sep=" and ")
