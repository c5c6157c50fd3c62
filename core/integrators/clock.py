"""A monotonic clock readable from compiled (numba nopython, nogil) code, and wall-clock deadlines.

The integrators check a wall-clock deadline every CHECK_EVERY step attempts. numba has no clock
in nopython mode, and an objmode block would take the GIL at every check (up to the interpreter's
switch interval, 5 ms, when another thread runs Python), so :func:`monotonic_s` calls the C
library's clock_gettime(CLOCK_MONOTONIC) directly: about 40 ns through the vDSO, no GIL. It is
the clock of Python's time.monotonic() (and asyncio's loop.time()), so a deadline computed in
Python (:func:`deadline_after`) means the same instant in the kernel.

The intrinsic emits a call to the symbol ``clock_gettime`` by name; the JIT resolves it in the
process on every load, so numba's on-disk cache stays valid across processes. The function is a
few lines that will not change, so the caches of the kernels that inline it (in other files)
cannot go stale through it.
"""

import math
import time
from typing import Any

from llvmlite import ir  # type: ignore[import-untyped]  # numba's code generator; no type information
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

CLOCK_ID = time.CLOCK_MONOTONIC
"""The clock of time.monotonic() on POSIX systems (1 on Linux)."""

CHECK_EVERY = 256
"""Step attempts between two readings of the clock: ~0.3 ms of the plain rigid body (1.3 us per
attempt) and far less than a second for any accepted problem, at ~40 ns per reading (< 0.1 %)."""
CHECK_MASK = CHECK_EVERY - 1


@intrinsic
def _clock_gettime_s(typingctx):
    """clock_gettime(CLOCK_ID) as float seconds (struct timespec: two 64-bit integers on LP64)."""

    def codegen(context, builder, signature, args):
        i64 = ir.IntType(64)
        timespec = ir.LiteralStructType([i64, i64])
        fnty = ir.FunctionType(ir.IntType(32), [ir.IntType(32), timespec.as_pointer()])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "clock_gettime")
        ts = cgutils.alloca_once(builder, timespec)
        builder.call(fn, [ir.Constant(ir.IntType(32), CLOCK_ID), ts])
        sec = builder.load(cgutils.gep_inbounds(builder, ts, 0, 0))
        nsec = builder.load(cgutils.gep_inbounds(builder, ts, 0, 1))
        d = ir.DoubleType()
        return builder.fadd(builder.sitofp(sec, d), builder.fmul(builder.sitofp(nsec, d), ir.Constant(d, 1e-9)))

    return types.float64(), codegen


monotonic_s: Any = _clock_gettime_s
"""Seconds of the monotonic clock (float), callable in compiled code only."""


def deadline_after(max_wall_s: float | None) -> float:
    """The clock reading max_wall_s seconds from now (s); inf for None (no wall-clock budget)."""
    if max_wall_s is None:
        return math.inf
    return time.monotonic() + float(max_wall_s)
