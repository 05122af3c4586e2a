"""Summary statistics of an error array, with evo's definitions (std is the population std)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

STAT_NAMES: tuple[str, ...] = ("rmse", "mean", "median", "std", "min", "max")


def statistics(errors: ArrayLike) -> dict[str, float]:
    """{rmse, mean, median, std, min, max} of a non-empty 1-D error array, in its own unit."""
    e = np.asarray(errors, dtype=np.float64).ravel()
    if e.size == 0:
        raise ValueError("statistics of an empty error array")
    return {
        "rmse": math.sqrt(float(np.mean(e * e))),
        "mean": float(np.mean(e)),
        "median": float(np.median(e)),
        "std": float(np.std(e)),
        "min": float(np.min(e)),
        "max": float(np.max(e)),
    }


class TransRotErrors:
    """Mixin of error results holding per-pose ``trans_m`` (M,) m and ``rot_deg`` (M,) degrees."""

    trans_m: NDArray[np.float64]
    rot_deg: NDArray[np.float64]

    @property
    def stats(self) -> dict[str, float]:
        """Translation error statistics, m."""
        return statistics(self.trans_m)

    @property
    def rot_stats(self) -> dict[str, float]:
        """Rotation-angle error statistics, degrees."""
        return statistics(self.rot_deg)
