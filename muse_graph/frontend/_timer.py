"""A monotonic nanosecond clock callable from numba-compiled code (for per-step timings).

It calls the C library's ``clock_gettime`` by symbol name, so functions using it can still be
cached on disk (a ctypes pointer would disable numba's cache).
"""

from __future__ import annotations

import time
from typing import Any

from llvmlite import ir  # type: ignore[import-untyped]
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

_CLOCK = int(time.CLOCK_MONOTONIC)


def _monotonic_ns(typingctx: Any) -> Any:
    sig = types.int64()

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        i64 = ir.IntType(64)
        i32 = ir.IntType(32)
        ts_t = ir.ArrayType(i64, 2)  # struct timespec {time_t tv_sec; long tv_nsec;} on LP64
        fnty = ir.FunctionType(i32, [i32, ts_t.as_pointer()])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "clock_gettime")
        ts = cgutils.alloca_once(builder, ts_t)
        builder.call(fn, [ir.Constant(i32, _CLOCK), ts])
        zero = ir.Constant(i32, 0)
        sec = builder.load(builder.gep(ts, [zero, zero]))
        nsec = builder.load(builder.gep(ts, [zero, ir.Constant(i32, 1)]))
        return builder.add(builder.mul(sec, ir.Constant(i64, 1_000_000_000)), nsec)

    return sig, codegen


#: int64 nanoseconds of CLOCK_MONOTONIC, callable inside numba nopython code only.
monotonic_ns: Any = intrinsic(_monotonic_ns)
