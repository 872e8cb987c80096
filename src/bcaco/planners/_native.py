"""The two things a long-running kernel needs from outside nopython code: a clock and Ctrl-C.

Both are numba intrinsics that call C functions by symbol name — libc's ``clock_gettime`` and CPython's
``PyErr_CheckSignals`` — so a kernel that uses them is cached like any other (numba's ``objmode``, which
did this before, is compiled again in every process: 0.5–0.8 s of a cold BC-ACO run, issue 12).

- :func:`monotonic` reads ``CLOCK_MONOTONIC`` in seconds (~35 ns). On Linux it is the clock of
  ``time.perf_counter``; :func:`kernel_time` converts a ``perf_counter`` time to it on any platform.
- :func:`signal_raised` takes the GIL for a moment, runs Python's pending signal handlers (only in the
  main thread, as Python does) and returns whether one raised — e.g. the KeyboardInterrupt of Ctrl-C. The
  exception is cleared (a nopython kernel cannot carry it); the caller returns and raises
  KeyboardInterrupt in Python. A kernel that calls it is called with the GIL released (``nogil=True``).

Platforms without ``time.clock_gettime`` (Windows) have :data:`NATIVE` False: there
:func:`.bcaco_walk._tick` stays in numba's object mode (``time.perf_counter`` and the CLI's interrupt
flag), compiled again in each process.
"""

from __future__ import annotations

import time

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

#: Whether :func:`monotonic` can be compiled here (POSIX: ``clock_gettime`` and ``CLOCK_MONOTONIC``).
NATIVE = hasattr(time, "clock_gettime") and hasattr(time, "CLOCK_MONOTONIC")
_CLOCK_ID = int(getattr(time, "CLOCK_MONOTONIC", 1))


def kernel_time(perf_t: float) -> float:
    """The :func:`monotonic` reading at the moment ``time.perf_counter()`` read ``perf_t``."""
    if not NATIVE:
        return perf_t
    return perf_t + (time.clock_gettime(_CLOCK_ID) - time.perf_counter())


@intrinsic
def monotonic(typingctx):
    """``clock_gettime(CLOCK_MONOTONIC)`` in seconds, as a float64."""

    def codegen(context, builder, signature, args):
        i32, i64, f64 = ir.IntType(32), ir.IntType(64), ir.DoubleType()
        timespec = ir.LiteralStructType([i64, i64])  # struct timespec on LP64: tv_sec, tv_nsec
        fnty = ir.FunctionType(i32, [i32, timespec.as_pointer()])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "clock_gettime")
        ts = cgutils.alloca_once(builder, timespec)
        builder.call(fn, [ir.Constant(i32, _CLOCK_ID), ts])
        sec = builder.load(cgutils.gep_inbounds(builder, ts, 0, 0))
        nsec = builder.load(cgutils.gep_inbounds(builder, ts, 0, 1))
        frac = builder.fmul(builder.sitofp(nsec, f64), ir.Constant(f64, 1e-9))
        return builder.fadd(builder.sitofp(sec, f64), frac)

    return types.float64(), codegen


@intrinsic
def signal_raised(typingctx):
    """Run Python's pending signal handlers (``PyErr_CheckSignals`` under the GIL); True when one raised
    (its exception cleared)."""

    def codegen(context, builder, signature, args):
        i32 = ir.IntType(32)
        pyapi = context.get_python_api(builder)
        gil = pyapi.gil_ensure()
        fn = pyapi._get_function(ir.FunctionType(i32, []), name="PyErr_CheckSignals")
        raised = builder.icmp_signed("!=", builder.call(fn, []), ir.Constant(i32, 0))
        with builder.if_then(raised):
            pyapi.err_clear()
        pyapi.gil_release(gil)
        return raised

    return types.boolean(), codegen
