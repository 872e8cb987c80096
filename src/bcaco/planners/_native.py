"""What a long-running kernel needs from outside nopython code: a clock and Ctrl-C, and with them the
poll of the run's termination condition (:func:`poll`, :func:`spent`; :mod:`.termination`).

Both are numba intrinsics that call C functions by symbol name — libc's ``clock_gettime`` and CPython's
``PyErr_CheckSignals`` — so a kernel that uses them is cached like any other (numba's ``objmode``, which
is compiled again in every process: a large part of a cold BC-ACO run).

- :func:`monotonic` reads ``CLOCK_MONOTONIC`` in seconds (~35 ns). On Linux it is the clock of
  ``time.perf_counter``; :func:`kernel_time` converts a ``perf_counter`` time to it on any platform.
- :func:`signal_raised` takes the GIL for a moment, runs Python's pending signal handlers (only in the
  main thread, as Python does) and returns whether one raised — e.g. the KeyboardInterrupt of Ctrl-C. The
  exception is cleared (a nopython kernel cannot carry it); the caller returns and raises
  KeyboardInterrupt in Python. A kernel that calls it is called with the GIL released (``nogil=True``).

Platforms without ``time.clock_gettime`` (Windows) have :data:`NATIVE` False: there :func:`tick` stays in
numba's object mode (``time.perf_counter``; Ctrl-C then reaches a kernel through a
:class:`~.termination.StopFlag` only), compiled again in each process.
"""

from __future__ import annotations

import time

from llvmlite import ir
from numba import njit, objmode, types
from numba.core import cgutils
from numba.extending import intrinsic

from .termination import CLOCK_ID as _CLOCK_ID
from .termination import INTERRUPT, NATIVE_CLOCK, POLL_WORK, TIME_LIMIT, kernel_time

#: Whether :func:`monotonic` can be compiled here (POSIX: ``clock_gettime`` and ``CLOCK_MONOTONIC``).
NATIVE = NATIVE_CLOCK

__all__ = ["NATIVE", "kernel_time", "monotonic", "poll", "signal_raised", "spent", "tick"]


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


if NATIVE:

    @njit(cache=True, nogil=True, _nrt=False)
    def tick():
        """(the kernels' clock, whether a signal handler raised, e.g. Ctrl-C's KeyboardInterrupt), by
        symbol calls that keep the caller cacheable."""
        return monotonic(), signal_raised()

else:  # no clock_gettime (Windows): numba's object mode, compiled again in each process

    @njit(cache=True)
    def tick():
        """(``time.perf_counter()``, False), in numba's object mode."""
        with objmode(t="float64"):
            t = time.perf_counter()
        return t, False


@njit(cache=True, nogil=True, _nrt=False)
def poll(stop):
    """Look at the termination condition ``stop`` (:class:`~.termination.KernelStop`) now: its flag, the
    clock and Python's pending signals. Returns the reason code to stop (0: run on), which it also writes
    to ``stop.state[0]`` (the first reason stays), with ``stop.state[1] = 1`` when a signal handler
    raised (its exception cleared: the caller's Python side raises it again)."""
    if stop.state[0] != 0:
        return stop.state[0]
    t, raised = tick()
    code = 0
    if raised:
        stop.state[1] = 1
        code = INTERRUPT
    elif stop.flag[0] != 0:
        code = INTERRUPT
    elif t - stop.t0 >= stop.limit:
        code = TIME_LIMIT
    stop.state[0] = code
    return code


@njit(cache=True, nogil=True, inline="always")
def spent(stop, work):
    """Count ``work`` units against ``stop``'s budget and :func:`poll` once :data:`~.termination.POLL_WORK`
    of them are spent: True when the run must stop. One subtraction and a predictable branch a call."""
    left = stop.state[2] - work
    if left > 0:
        stop.state[2] = left
        return False
    stop.state[2] = POLL_WORK
    return poll(stop) != 0
