"""exp(x) that rounds as the C library's does, written so that a loop over lanes calling it is
vectorised — and a self-test at import that says whether it does round so on this machine.

A loop that calls the C library's `exp` (what `math.exp` is in compiled code) cannot be turned
into vector instructions: the call is opaque. The batched kernel (frictionlab.loop.batched) runs
many points in lock-step, one lane each, and spends a large part of each lane's sample in exp (the
LuGre plant's Stribeck curve, four times per rk4 step, and the fuzzy basis, once per set). So it
calls this port of the library's algorithm instead, which must give the same bits as the library
for every argument, or a batched point would not be the run of that point alone.

The algorithm is glibc's (sysdeps/ieee754/dbl-64/e_exp.c since glibc 2.28, from Arm's
optimized-routines): with N = 128, k = round(x N / ln 2) and r = x − k ln2/N,

    exp(x) = 2^(k/N) · exp(r),   2^(k/N) = 2^⌊k/N⌋ · T[k mod N],   exp(r) ≈ 1 + r + C2 r² + … + C5 r⁵

T[i] = 2^(i/N) held as its rounded value and the relative error of that rounding (the `tail`),
both made here from their definition (`_table`). Matching the library bit for bit needs, beyond
the algorithm, the places where the library's compiler fused a multiply and an add into one
rounding (FMA): glibc's x86-64 build picks, on a CPU with FMA, a variant compiled with them, and
without them 1 in 1,500 results of the same algorithm differs in its last bit. The fused
operations below are those of that variant (glibc 2.36's `__exp_fma`):

    kd  = fma(x, N/ln2, shift)                     ki = bits of kd,  kd −= shift
    r   = fma(kd, −ln2lo/N, fma(kd, −ln2hi/N, x))
    tmp = fma(r²·r², fma(r, C5, C4), fma(fma(r, C3, C2), r², tail + r))
    y   = fma(scale, tmp, scale)                   (scale = 2^(k/N) as its bits)

and the library's special cases — |x| < 2^−54 (1 + x), |x| ≥ 1024, ±inf and NaN, 512 ≤ |x| < 1024
with its scaling by 2^±1009/1022 and the fix-up of subnormal results — are computed for every
argument and chosen by selects, so the function has no branch and its loop vectorises.

Where another C library or a CPU without FMA rounds otherwise, the port is not the library's exp.
So `SELF_TEST`, run when this module is imported, compares the two on SELF_TEST_INPUTS arguments
over the whole range of doubles (the special ranges, subnormal results, NaNs, infinities and the
edges included); `FAITHFUL` is whether every one matched, and `math` is the module the batched
kernel's blocks call `math.exp` through: this port when FAITHFUL, Python's `math` (the library's
exp, one call per lane) when not — the same bits either way, the speed differs. The sweep file
says which (`provenance`).
"""

from __future__ import annotations

import math as libm
import struct
import types
from decimal import Decimal, localcontext

import numpy as np
from llvmlite import ir
from numba import njit
from numba import types as nbtypes
from numba.extending import intrinsic

from frictionlab.base import cpu_target
from frictionlab.loop import cache_load

cpu_target.prefer_gathers()  # before this module's @njit: its self-test may be the first

N = 128  # table entries: exp(x) = 2^(k/N) exp(r)
INV_LN2N = float.fromhex("0x1.71547652b82fep+7")  # N / ln 2
NEG_LN2HI_N = float.fromhex("-0x1.62e42fefa0000p-8")  # −ln 2 / N, its high bits
NEG_LN2LO_N = float.fromhex("-0x1.cf79abc9e3b3ap-47")  # and the rest
C2 = float.fromhex("0x1.ffffffffffdbdp-2")  # exp(r) ≈ 1 + r + C2 r² + C3 r³ + C4 r⁴ + C5 r⁵
C3 = float.fromhex("0x1.555555555543cp-3")
C4 = float.fromhex("0x1.55555cf172b91p-5")
C5 = float.fromhex("0x1.1111167a4d017p-7")
SHIFT = float.fromhex("0x1.8p52")  # kd + SHIFT rounds kd to an integer held in the low bits
P1009, PM1022 = 2.0**1009, 2.0**-1022
SELF_TEST_INPUTS = 200_000


def _bits(x: float) -> int:
    return struct.unpack("<Q", struct.pack("<d", x))[0]


def _table() -> tuple[np.ndarray, np.ndarray]:
    """(tail[i], sbits[i]) for i < N: 2^(i/N) rounded to a double, whose bits less i·2^45 are
    sbits (the exponent k/N is added back to them), and tail = (2^(i/N) − that double) / that
    double, rounded — glibc's `__exp_data.tab`, from its definition (60 digits, then rounded)."""
    tail, sbits = np.empty(N), np.empty(N, dtype=np.uint64)
    with localcontext() as ctx:
        ctx.prec = 60
        ln2 = Decimal(2).ln()
        for i in range(N):
            exact = (ln2 * i / N).exp()
            scale = float(exact)
            tail[i] = float((exact - Decimal(scale)) / Decimal(scale))
            sbits[i] = _bits(scale) - (i << 45)
    return tail, sbits


TAIL, SBITS = _table()


@intrinsic
def _as_bits(typingctx, x):
    """The 64 bits of a double, as an unsigned integer."""

    def codegen(context, builder, sig, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return nbtypes.uint64(nbtypes.float64), codegen


@intrinsic
def _as_double(typingctx, u):
    """The double whose bits are `u`."""

    def codegen(context, builder, sig, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return nbtypes.float64(nbtypes.uint64), codegen


@intrinsic
def _fma(typingctx, a, b, c):
    """a·b + c rounded once (llvm.fma: the FMA instruction, or the library's fma where there is
    none)."""

    def codegen(context, builder, sig, args):
        return builder.fma(*args)

    return nbtypes.float64(nbtypes.float64, nbtypes.float64, nbtypes.float64), codegen


U = np.uint64


@njit(inline="always", error_model="numpy")
def exp(x):
    """e^x as the C library's exp rounds it (see the module docstring), without a branch."""
    ux = _as_bits(x)
    abstop = (ux >> U(52)) & U(0x7FF)  # the biased exponent of |x|
    # the main path, right for 2^-54 <= |x| < 512 and computed for every x
    kd = _fma(x, INV_LN2N, SHIFT)
    ki = _as_bits(kd)
    kd = kd - SHIFT
    r = _fma(kd, NEG_LN2LO_N, _fma(kd, NEG_LN2HI_N, x))
    idx = ki & U(N - 1)
    sbits = SBITS[idx] + (ki << U(45))
    r2 = r * r
    tmp = _fma(r2 * r2, _fma(r, C5, C4), _fma(_fma(r, C3, C2), r2, TAIL[idx] + r))
    scale = _as_double(sbits)
    y_main = _fma(scale, tmp, scale)
    # 512 <= |x| < 1024, k > 0: the scale 2^1009 smaller, the result times 2^1009 (may be inf)
    up = _as_double(sbits - U(1009 << 52))
    y_up = P1009 * _fma(up, tmp, up)
    # k < 0: the scale 2^1022 larger, the result times 2^-1022, rounded once where subnormal
    down = _as_double(sbits + U(1022 << 52))
    st = down * tmp
    yd = down + st
    lo = down - yd + st
    hi = 1.0 + yd
    lo = 1.0 - hi + yd + lo
    yf = (hi + lo) - 1.0
    yf = 0.0 if yf == 0.0 else yf  # +0, never −0
    yd = yf if yd < 1.0 else yd
    y_down = PM1022 * yd
    y_special = y_up if (ki & U(0x80000000)) == U(0) else y_down
    y = y_special if abstop == U(0x408) else y_main  # 0x408: the exponent of 512
    # |x| >= 1024, ±inf, NaN: overflow to inf, underflow to 0, NaN and +inf as 1 + x
    y_big = 0.0 if (ux >> U(63)) != U(0) else libm.inf
    y_big = (1.0 + x) if abstop == U(0x7FF) and ux != U(0xFFF0000000000000) else y_big
    y = y_big if abstop >= U(0x409) else y
    return (1.0 + x) if abstop < U(0x3C9) else y  # |x| < 2^-54


@njit(cache=True, error_model="numpy")
def _port(xs, out):
    for i in range(xs.size):
        out[i] = exp(xs[i])


@njit(cache=True, error_model="numpy")
def _library(xs, out):
    for i in range(xs.size):
        out[i] = libm.exp(xs[i])


def test_inputs(n: int, seed: int = 0) -> np.ndarray:
    """About n arguments over the range of doubles: uniform on [−760, 720] (both special ranges,
    the subnormal results, the overflow), on [−20, 20] and [−1, 1] (the loop's own), tiny ones
    around 2^−54, random bit patterns (every exponent, NaNs with payloads, infinities), the
    subnormal and the overflow edges, and the boundaries themselves."""
    rng = np.random.default_rng(seed)
    parts = [
        rng.uniform(-760.0, 720.0, n // 4 + n // 8),
        rng.uniform(-20.0, 20.0, n // 4),
        rng.uniform(-1.0, 1.0, n // 8),
        rng.uniform(-1.0, 1.0, n // 16) * 2.0 ** rng.integers(-70, -40, n // 16),
        rng.integers(0, 2**64, n // 16, dtype=np.uint64).view(np.float64),
        rng.uniform(-746.0, -707.0, n // 16),
        rng.uniform(705.0, 711.0, n // 16),
    ]
    edges = [0.0, -0.0, libm.inf, -libm.inf, libm.nan, 512.0, -512.0, 1024.0, -1024.0]
    edges += [709.782712893384, 709.7827128933841, -745.1332191019411, -745.1332191019412]
    edges += [-708.3964185322641, 2.0**-54, -(2.0**-54), 5e-324, -5e-324, 1.7976931348623157e308]
    payloads = np.array([0x7FF0000000000001, 0xFFF8000000000123], dtype=np.uint64)
    return np.concatenate(parts + [np.array(edges), payloads.view(np.float64)])


def mismatches(xs: np.ndarray) -> int:
    """How many of `xs` the port and the library's exp give different bits for."""
    port, library = np.empty_like(xs), np.empty_like(xs)
    cache_load.call(_port, xs, port)
    cache_load.call(_library, xs, library)
    return int(np.count_nonzero(port.view(np.uint64) != library.view(np.uint64)))


def _math_with(exp_function) -> types.ModuleType:
    """A stand-in for the `math` module whose exp is `exp_function` (numba resolves `math.exp`
    in a function through the module object its globals hold)."""
    module = types.ModuleType("math", "math, its exp rounded as the C library's, vectorisable")
    module.__dict__.update({k: v for k, v in vars(libm).items() if not k.startswith("__")})
    module.__dict__["exp"] = exp_function
    return module


SELF_TEST = mismatches(test_inputs(SELF_TEST_INPUTS))
FAITHFUL = SELF_TEST == 0
math = _math_with(exp) if FAITHFUL else libm


def provenance() -> str:
    """What the batched kernel's exp is on this machine, for a sweep file."""
    n = test_inputs(SELF_TEST_INPUTS).size
    if FAITHFUL:
        return f"vectorised port of the C library's exp (identical on {n:,} test arguments)"
    return (
        f"the C library's exp (the vectorised port differed on {SELF_TEST:,} of {n:,} test "
        "arguments here)"
    )
