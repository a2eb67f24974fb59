"""The compiled simulation loop, generated once per combination of blocks and cached on disk.

numba does not cache a kernel that receives jitted functions as arguments, so the loop is written
out as a small module per combination of blocks (`Blocks`: reference, estimator, controller, friction model,
integrator, the stages of the sensor, actuator and disturbance chains, where the noise goes, what
the controller drives) that imports each block's compiled functions as module globals; numba then
inlines them and caches the kernel in that module's cache. The plant's right-hand side
(frictionlab.model.plant) and the integrator's `advance` call the friction model, so their source
is written into the module (`EMITTED`, `PLANT`), where the friction's functions are globals: any
friction model runs with any integrator, compiled and cached, and the plant state is one array
x = (y, v, s…) a tuple of the length the model has (frictionlab.model.vectors), kept in
registers, so that the paper's plant runs as fast as on its three scalars. The module's name carries a hash of every source file the kernel
calls, so editing any block yields a new module and a fresh compile.

The families are registered in tables: `FAMILIES` (one block each, the names its contract's
functions take in the loop), `EMITTED` (one block each, whose functions are written out) and `CHAINS` (stages in order, the variable each chain carries, what
it starts from). A chain that has no stage writes no code: a scenario without a sensor, actuator
or disturbance runs the loop it always ran, bit for bit. The stages' parameter and state vectors
reach the kernel as two tuples of arrays, `stage_p[i]`, `stage_s[i]` for the i-th stage over the
chains in order.

Generated modules live in `cache_dir()`: $FRICTIONLAB_CACHE_DIR, else $XDG_CACHE_HOME/frictionlab,
else ~/.cache/frictionlab. Numba's cache is in a folder per version of the package's sources
(frictionlab.loop.cache), so that an unchanged block cannot bring back a changed helper's old code.
"""

from __future__ import annotations

import importlib
import importlib.util
import inspect
import os
import re
import sys
import tempfile
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from types import ModuleType

import frictionlab
from frictionlab.base.errors import UserError
from frictionlab.loop import blas_probe, inlining
from frictionlab.loop.cache import cache_dir, files_digest, mark_cache
from frictionlab.loop.metrics import ACCUMULATORS
from frictionlab.model.record import CORE_SIGNALS, RIG_SIGNALS

STATUS = {0: "ok", 1: "diverged", 2: "diverged", 3: "diverged"}
REASONS = {
    0: "",
    1: "a plant or controller state, or the force, became non-finite",
    2: "|y| exceeded simulation.divergence_limit",
    3: "a sum the metrics are made of (of e², (v_hat − v)², (F_hat − F)², u² or |Δu|) "
    "overflowed float64: errors or forces beyond about 1e154",
}

LOOP = '''
@njit(cache=True, nogil=True, error_model="numpy")
def simulate(k_start, k_stop, row0, ts, substeps, every, limit, steady_after,
             plant_p, ref_p, est_p, ctl_p, stage_p, noise, x, est_s, ctl_s, stage_s,
             est_out, ctl_out, rec, acc):
    """Samples k_start … k_stop−1 of docs/simulation.md; returns (status, samples done).

    noise[k − k_start] is the noise of sample k; the kept sample k (row r = k / every) goes to
    rec[r − row0], so that `rec` may hold the whole record (row0 = 0) or one block of it. All
    state lives in the arrays passed in (x, est_s, ctl_s, stage_s, acc), so consecutive calls
    over consecutive ranges give the same bits as one call over the whole range. The plant state
    x = [y, v, s…] is a tuple while it runs, written back to x at the end."""
    xs = {unpack}  # the plant state as a tuple: kept in registers
    y, v = xs[0], xs[1]
    n_est, n_ctl, n_ctl_s = est_out.size, ctl_out.size, ctl_s.size
    # accumulators in locals: the compiler keeps them in registers
{load_accumulators}
    status = 0
    k = k_start
    # the next kept sample (a multiple of every) and its row, counted: no division per sample
    keep = -(-k_start // every) * every
    r = keep // every - row0
    while k < k_stop:
        t = k * ts
        yd, yd1, yd2 = reference(ref_p, t)
{measurement}{sensor}        if k == 0:
            estimator_init(est_p, est_s, ym)
        vhat = estimator_update(est_p, est_s, ym, v, ts, est_out)
        u = controller_update(ctl_p, ctl_s, t, {yd_controller}, yd1, yd2, ym, vhat, ts, ctl_out)
{actuator}{disturbance}{drive_in}        rates, f = derivatives(plant_p, {plant_force}, xs)
{drive_out}
        if k == keep:
            z = friction_deflection(plant_p, states(xs))
{record_core}
            for j in range(n_est):
                rec[r, {n_core} + j] = est_out[j]
            for j in range(n_ctl):
                rec[r, {n_core} + n_est + j] = ctl_out[j]
            r += 1
            keep += every

        e = yd - y
        sum_e2 += e * e
        max_abs_e = max(max_abs_e, abs(e))
        if t >= steady_after:
            sum_e2_steady += e * e
            n_steady += 1.0
        sum_dv2 += (vhat - v) ** 2
        sum_df2 += (ctl_out[0] - f) ** 2
        sum_u2 += u * u
        if k > 0:
            sum_abs_du += abs(u - u_prev)
        u_prev = u

        xs = {advance}
        y, v = xs[0], xs[1]
        k += 1
        # x·0 is ±0 for a finite x and NaN for ±inf or NaN: one test per sample for all of them
        zero = {zero_state} + u * 0.0
        for j in range(n_ctl_s):
            zero += ctl_s[j] * 0.0
        # a sum of the metrics that overflowed would make them inf: the run is out of range
        sums = sum_e2 * 0.0 + sum_dv2 * 0.0 + sum_df2 * 0.0 + sum_u2 * 0.0 + sum_abs_du * 0.0
        if not (zero == 0.0 and abs(y) <= limit and sums == 0.0):
            if not zero == 0.0:
                status = 1
            elif abs(y) > limit:
                status = 2
            else:
                status = 3
            break
    {pack} = xs
{store_accumulators}
    return status, k
'''


@dataclass(frozen=True)
class Blocks:
    """The block modules that select a kernel: one per family of `FAMILIES` and `EMITTED`, the
    stages' modules (in their order) per chain of `CHAINS`, what the noise is added to, and what
    the controller's output drives (`PLANT`: a force, or the contact's velocity)."""

    reference: str
    estimator: str
    controller: str
    integrator: str
    friction: str = "frictionlab.model.friction.lugre"
    size: int = 3  # of the plant state x = [y, v, s…]: the friction model's states and two
    sensor: tuple[str, ...] = ()
    actuator: tuple[str, ...] = ()
    disturbance: tuple[str, ...] = ()
    noise_on: str = "measurement"
    drive: str = "force"

    def modules(self) -> tuple[str, ...]:
        return tuple(getattr(self, f) for f in (*FAMILIES, *EMITTED)) + tuple(
            m for c in CHAINS for m in getattr(self, c)
        )


@dataclass(frozen=True)
class ChainSlot:
    """A chain's place in the loop: the variable it carries and the value it starts from (None:
    the line before it has set the variable)."""

    variable: str
    start: str | None


# The families of one block each whose functions the loop imports → {contract function: its
# name in the loop}.
FAMILIES = {
    "reference": {"evaluate": "reference"},
    "estimator": {"init": "estimator_init", "update": "estimator_update"},
    "controller": {"update": "controller_update"},
    "friction": {
        "rates": "friction_rates",
        "force": "friction_force",
        "update": "friction_update",
        "deflection": "friction_deflection",
    },
}
# The families whose functions' source is written into the loop's module, so that they call the
# plant's right-hand side of this kernel's friction model as module globals (numba caches a
# kernel whose callees are globals, never one that takes them as arguments).
EMITTED = {"integrator": ("advance", "advance_from")}
# The plant's right-hand side, emitted as `derivatives` (frictionlab.model.plant): the force
# balance, or the contact moved by a velocity drive (Controller.plant_input).
PLANT = {"force": "derivatives", "velocity": "kinematic"}
# The chains, in the loop's order (docs/simulation.md steps 2, 4a, 4b): the sensor reads y_m from
# y (+ n_k), the actuator turns u into the applied force u_a, the loads add up to d.
CHAINS = {
    "sensor": ChainSlot("ym", None),
    "actuator": ChainSlot("ua", "u"),
    "disturbance": ChainSlot("d", "0.0"),
}
# the measurement line: the noise on y_m (the paper's reading) or on the controller's y_d
MEASUREMENT = {
    "measurement": ("        ym = y + noise[k - k_start]\n", "yd"),
    "reference": ("        ym = y\n        ydc = yd + noise[k - k_start]\n", "ydc"),
}
INDENT = " " * 8
# A velocity drive's u_k is the contact's velocity over the sample; the force the drive then
# applies, F, is what the loop records and scores as u (docs/model.md §11).
DRIVE = {
    "force": ("", ""),
    "velocity": (f"{INDENT}v = u\n{INDENT}xs = join(xs[0], v, states(xs))\n", f"{INDENT}u = f\n"),
}


def chain_code(
    family: str,
    count: int,
    first: int,
    slot: ChainSlot,
    args: str = "stage_p[{i}], stage_s[{i}]",
    at_first: str = "k == 0",
) -> str:
    """The loop's lines of a chain of `count` stages, the first being stage `first` overall:
    `slot`'s variable through each stage, each initialised where `at_first` holds. `args` are a
    stage's parameters and state, {i} its number overall (the batched kernel's differ)."""
    x = slot.variable
    lines = [] if slot.start is None or not count else [f"{INDENT}{x} = {slot.start}"]
    for j in range(count):
        stage = args.format(i=first + j)
        lines += [
            f"{INDENT}if {at_first}:",
            f"{INDENT}    {family}_init_{j}({stage}, {x})",
            f"{INDENT}{x} = {family}_{j}({stage}, t, {x})",
        ]
    return "".join(line + "\n" for line in lines)


def loop_source(blocks: Blocks) -> str:
    """The loop's text for `blocks`: the chains' stages, the record's core and rig columns
    (frictionlab.model.record) and the metrics' accumulators (frictionlab.loop.metrics) written
    out."""
    indent = " " * 12
    measurement, yd_controller = MEASUREMENT[blocks.noise_on]
    chains, first = {}, 0
    for family, slot in CHAINS.items():
        count = len(getattr(blocks, family))
        chains[family] = chain_code(family, count, first, slot)
        first += count
    core = CORE_SIGNALS + tuple(s for f, s in RIG_SIGNALS.items() if getattr(blocks, f))
    force = "ua" if blocks.actuator else "u"
    if blocks.disturbance:
        force += " + d"
    drive_in, drive_out = DRIVE[blocks.drive]
    # the rates at x_k are the first step's: computed once, for F_k and the step (a velocity
    # drive passes the drive's force to the step, not the velocity the rates were taken at)
    advance = (
        f"advance_from(plant_p, xs, {force}, ts, substeps, rates)"
        if blocks.drive == "force"
        else f"advance(plant_p, xs, {force}, ts, substeps)"
    )
    return LOOP.format(
        unpack="(" + "".join(f"x[{i}], " for i in range(blocks.size)) + ")",
        pack=", ".join(f"x[{i}]" for i in range(blocks.size)),
        zero_state=" + ".join(f"xs[{i}] * 0.0" for i in range(blocks.size)),
        measurement=measurement,
        yd_controller=yd_controller,
        plant_force=force,
        drive_in=drive_in,
        drive_out=drive_out,
        advance=advance,
        record_core="\n".join(f"{indent}rec[r, {i}] = {s.local}" for i, s in enumerate(core)),
        load_accumulators="\n".join(f"    {a} = acc[{i}]" for i, a in enumerate(ACCUMULATORS)),
        store_accumulators="\n".join(f"    acc[{i}] = {a}" for i, a in enumerate(ACCUMULATORS)),
        n_core=len(core),
        **chains,
    )


def header(blocks: Blocks, digest: str) -> str:
    """The generated module's docstring and imports: each family's functions under their loop
    names, each stage's as <family>_init_<j> and <family>_<j>, each bound to its inlined copy;
    then the plant's right-hand side and the emitted families' functions, compiled here against
    this friction model."""
    lines = [
        f'"""Generated by frictionlab.loop.kernel: {", ".join(blocks.modules())}; noise on '
        f"{blocks.noise_on}; the controller drives the {blocks.drive}. Sources hash {digest}. "
        'Do not edit."""',
        "import numpy as np",
        "from numba import njit",
        "",
        "from frictionlab.model.vectors import add, all_finite, axpy, join, scale, states",
    ]
    for family, names in FAMILIES.items():
        imported = ", ".join(f"{fn} as {name}" for fn, name in names.items())
        lines.append(f"from {getattr(blocks, family)} import {imported}")
    loop_names = [n for names in FAMILIES.values() for n in names.values()]
    for family in CHAINS:
        for j, module in enumerate(getattr(blocks, family)):
            lines.append(f"from {module} import init as {family}_init_{j}, apply as {family}_{j}")
            loop_names += [f"{family}_init_{j}", f"{family}_{j}"]
    # each one a copy that LLVM always inlines into the loop (frictionlab.loop.inlining)
    lines += ["from frictionlab.loop.inlining import inlined", ""]
    lines += [f"{name} = inlined({name})" for name in loop_names]
    plant = importlib.import_module("frictionlab.model.plant")
    parts = ["\n".join(lines), function_source(getattr(plant, PLANT[blocks.drive]), "derivatives")]
    for family, functions in EMITTED.items():
        module = importlib.import_module(getattr(blocks, family))
        parts += [function_source(getattr(module, fn), fn) for fn in functions]
    return "\n\n".join(parts) + "\n"


def function_source(function, name: str) -> str:
    """The source of a compiled function (decorator included), its `def` named `name`."""
    source = inspect.getsource(getattr(function, "py_func", function))
    return re.sub(r"^def \w+\(", f"def {name}(", source, count=1, flags=re.M)


# the modules every kernel calls, whatever its blocks
CORE_SOURCES = (
    "frictionlab.model.lugre",
    "frictionlab.model.friction.lugre",
    "frictionlab.model.vectors",
    "frictionlab.model.plant",
    "frictionlab.model.fuzzy",
    "frictionlab.model.component",
    "frictionlab.model.record",
    "frictionlab.model.piecewise",
    "frictionlab.loop.kernel",
    "frictionlab.loop.metrics",
    "frictionlab.loop.inlining",
)


def _module_file(name: str) -> Path:
    spec = importlib.util.find_spec(name)
    if spec is None or spec.origin is None:
        raise ImportError(f"cannot find the source of {name}")
    return Path(spec.origin)


def source_digest(modules: tuple[str, ...]) -> str:
    """Hash of every source the kernel can reach: the blocks, their packages' helpers, the core."""
    files = {_module_file(name) for name in CORE_SOURCES}
    for name in modules:
        path = _module_file(name)
        files.add(path)
        if (path.parent / "__init__.py").exists():
            files.update(path.parent.glob("*.py"))  # sibling helpers a block may import
    return files_digest(files, lambda path: path.name.encode(), frictionlab.__version__.encode())


def _write_once(path: Path, text: str) -> None:
    """Write `text` atomically unless the file exists (its timestamp keys numba's cache)."""
    if path.exists():
        return
    mark_cache(cache_dir())
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=".py")
    with os.fdopen(fd, "w") as f:
        f.write(text)
    os.chmod(tmp, 0o644)
    os.replace(tmp, path)


def load_generated(name: str, text: str) -> ModuleType:
    """Import the generated module `name` with source `text` from `cache_dir()/kernels`, writing
    it first if it is not there (its name carries the hash of what it depends on)."""
    path = cache_dir() / "kernels" / f"{name}.py"
    try:
        _write_once(path, text)
    except OSError as err:
        raise UserError(
            f"{cache_dir()}: cannot keep compiled kernels there ({err.__class__.__name__}: "
            f"{err.strerror or err}); set FRICTIONLAB_CACHE_DIR to a folder you can "
            "write"
        ) from None
    blas_probe.defer()  # before numba imports its probing module: no scipy.linalg for it
    inlining.raise_thresholds()  # before the kernel compiles, if it does
    spec = importlib.util.spec_from_file_location(f"frictionlab_kernels.{name}", path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot import the generated kernel {path}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def _tail(module: str) -> str:
    return re.sub(r"\W", "", module.rsplit(".", 1)[-1])


@cache
def kernel_module(blocks: Blocks) -> ModuleType:
    """The generated module for one combination of block modules (imported once per process)."""
    digest = source_digest(blocks.modules())
    words = [_tail(getattr(blocks, f)) for f in (*FAMILIES, *EMITTED)]
    for family in CHAINS:
        stages = getattr(blocks, family)
        if stages:
            words.append(family[0] + "".join(_tail(m)[:4] for m in stages))
    if blocks.noise_on != "measurement":
        words.append("nref")
    if blocks.drive != "force":
        words.append(blocks.drive)
    if blocks.size != 3:
        words.append(f"x{blocks.size}")
    text = header(blocks, digest) + loop_source(blocks)
    return load_generated(f"kernel_{'_'.join(words)}_{digest}", text)


def is_cached(module: ModuleType, function: str = "simulate") -> bool:
    """Whether the kernel's compiled code is already on disk (no compile on first call)."""
    dispatcher = getattr(module, function)
    if dispatcher.__class__.__name__ != "CPUDispatcher":  # NUMBA_DISABLE_JIT: nothing to compile
        return True
    if dispatcher.signatures:
        return True
    try:
        cache = dispatcher._cache
        index = Path(cache._cache_path) / cache._cache_file._index_name
        return index.exists()
    except AttributeError:  # numba internals moved: assume a compile is coming
        return False
