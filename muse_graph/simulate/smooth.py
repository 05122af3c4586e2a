"""Smooth scalar building blocks: a C-infinity step and quintic blends."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

F64 = NDArray[np.float64]


def _bump(x: F64) -> F64:
    out = np.zeros_like(x)
    pos = x > 0
    out[pos] = np.exp(-1.0 / x[pos])
    return out


def smoothstep(s: ArrayLike) -> F64:
    """C-infinity step (...,): 0 for s <= 0, 1 for s >= 1, every derivative zero at both ends.

    Used for speed ramps, turns and envelopes: an interpolating spline through it does not ring.
    """
    x = np.asarray(s, dtype=float)
    a = _bump(x)
    b = _bump(1.0 - x)
    return np.asarray(a / (a + b), dtype=float)


def quintic(s: ArrayLike) -> tuple[F64, F64, F64]:
    """Quintic blend 10s³ − 15s⁴ + 6s⁵ on s in [0, 1] (clipped), and its 1st and 2nd derivative.

    Zero velocity and acceleration at both ends: swing feet touch down and lift off gently.
    """
    x = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
    f = x**3 * (10 - 15 * x + 6 * x**2)
    df = 30 * x**2 * (1 - x) ** 2
    ddf = 60 * x * (1 - x) * (1 - 2 * x)
    return f, df, ddf


def lift(s: ArrayLike) -> F64:
    """Swing-height profile 64 s³(1 − s)³ (peak 1 at s = 0.5, flat to 2nd order at both ends)."""
    x = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
    return np.asarray(64.0 * x**3 * (1 - x) ** 3, dtype=float)
