"""Terrain: a height field over the world xy plane with stairs, rocks and slippery patches.

Heights are metres above the flat ground (world z = 0). Features lie along world x and span
|y| < half_width. Rocks are smooth bumps combined by their maximum, so the field stays within
the configured rock heights; stairs are exact steps (vertical risers).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import RegularGridInterpolator

from muse_graph.simulate.config import TerrainConfig

F64 = NDArray[np.float64]


@dataclass(frozen=True)
class Terrain:
    """Height field and friction map.

    stair_edges: x of every riser (M,), m, with stair_levels (M+1,) the tread heights between
    them. rocks: (K, 4) rows of (x, y, height, radius), m: each is the dome
    height·(1 − d²/radius²)³ for d < radius (smooth, compact); overlapping rocks take the max.
    slippery: (x0, x1) ranges of the slippery patches.
    """

    half_width: float = 6.0
    stair_edges: F64 = field(default_factory=lambda: np.zeros(0))
    stair_levels: F64 = field(default_factory=lambda: np.zeros(1))
    rocks: F64 = field(default_factory=lambda: np.zeros((0, 4)))
    rocks_range: tuple[float, float] | None = None
    slippery: tuple[tuple[float, float], ...] = ()
    ground_friction: float = 0.8
    slippery_friction: float = 0.1

    @classmethod
    def from_config(cls, cfg: TerrainConfig, rng: np.random.Generator) -> Terrain:
        """Build the terrain of ``cfg``; rock positions and sizes are drawn from ``rng``."""
        edges: list[float] = []
        levels = [0.0]
        if cfg.stairs_start is not None:
            x = cfg.stairs_start
            for i in range(cfg.stair_count):
                edges.append(x + i * cfg.stair_depth)
                levels.append((i + 1) * cfg.stair_height)
            top_end = x + (cfg.stair_count - 1) * cfg.stair_depth + cfg.landing_length
            for i in range(cfg.stair_count):
                edges.append(top_end + i * cfg.stair_depth)
                levels.append((cfg.stair_count - 1 - i) * cfg.stair_height)
        rocks = np.zeros((0, 4))
        rocks_range = None
        if cfg.rocks_start is not None and cfg.rocks_length > 0:
            x0, x1 = cfg.rocks_start, cfg.rocks_start + cfg.rocks_length
            rocks_range = (x0, x1)
            area = (x1 - x0) * 2 * cfg.terrain_half_width
            k = round(cfg.rock_density * area)
            r = rng.uniform(cfg.rock_min_radius, cfg.rock_max_radius, k)
            # keep each bump inside the field, so the field starts and ends at ground level
            xs = rng.uniform(x0 + r, np.maximum(x1 - r, x0 + r))
            ys = rng.uniform(-cfg.terrain_half_width, cfg.terrain_half_width, k)
            hs = rng.uniform(cfg.rock_min_height, cfg.rock_max_height, k)
            rocks = np.column_stack([xs, ys, hs, r])
        slippery: tuple[tuple[float, float], ...] = ()
        if cfg.slippery_start is not None and cfg.slippery_length > 0:
            slippery = ((cfg.slippery_start, cfg.slippery_start + cfg.slippery_length),)
        return cls(
            half_width=cfg.terrain_half_width,
            stair_edges=np.asarray(edges, dtype=float),
            stair_levels=np.asarray(levels, dtype=float),
            rocks=rocks,
            rocks_range=rocks_range,
            slippery=slippery,
            ground_friction=cfg.ground_friction,
            slippery_friction=cfg.slippery_friction,
        )

    def height(self, xy: ArrayLike) -> F64:
        """Terrain height (...,) in m at world points xy (..., 2)."""
        p = np.asarray(xy, dtype=float)
        h = np.array(self.stair_levels[np.searchsorted(self.stair_edges, p[..., 0], side="right")])
        if len(self.rocks):
            flat = p.reshape(-1, 2)
            rough = self.is_rough(flat)
            if rough.any():
                hr = h.reshape(-1)
                hr[rough] += _rock_heights(flat[rough], self.rocks)
                h = hr.reshape(h.shape)
        return np.asarray(h, dtype=float)

    @cached_property
    def _rock_raster(self) -> RegularGridInterpolator | None:
        """Rock heights on a 1 cm grid, for the many smoothed-height look-ups of the base path."""
        if self.rocks_range is None or not len(self.rocks):
            return None
        x0, x1 = self.rocks_range
        res = 0.01
        xs = np.arange(x0 - res, x1 + 2 * res, res)
        ys = np.arange(-self.half_width - res, self.half_width + 2 * res, res)
        grid = np.zeros((xs.size, ys.size))
        for x, y, hgt, r in self.rocks:
            i0, i1 = np.searchsorted(xs, [x - r, x + r])
            j0, j1 = np.searchsorted(ys, [y - r, y + r])
            gx, gy = np.meshgrid(xs[i0:i1], ys[j0:j1], indexing="ij")
            bump = _dome(hgt, r, (gx - x) ** 2 + (gy - y) ** 2)
            grid[i0:i1, j0:j1] = np.maximum(grid[i0:i1, j0:j1], bump)
        return RegularGridInterpolator((xs, ys), grid, bounds_error=False, fill_value=0.0)

    def height_fast(self, xy: ArrayLike) -> F64:
        """Like :meth:`height` but rocks come from a 1 cm raster (error < 1 mm); for smoothing."""
        p = np.asarray(xy, dtype=float)
        h = np.array(self.stair_levels[np.searchsorted(self.stair_edges, p[..., 0], side="right")])
        raster = self._rock_raster
        if raster is not None:
            h = h + raster(p.reshape(-1, 2)).reshape(h.shape)
        return np.asarray(h, dtype=float)

    def normal(self, xy: ArrayLike, eps: float = 1e-4) -> F64:
        """Unit surface normal (..., 3) in the world at points xy (..., 2) (central differences)."""
        p = np.asarray(xy, dtype=float)
        ex = np.array([eps, 0.0])
        ey = np.array([0.0, eps])
        gx = (self.height(p + ex) - self.height(p - ex)) / (2 * eps)
        gy = (self.height(p + ey) - self.height(p - ey)) / (2 * eps)
        n = np.stack([-gx, -gy, np.ones_like(gx)], axis=-1)
        return n / np.linalg.norm(n, axis=-1, keepdims=True)

    def friction(self, xy: ArrayLike) -> F64:
        """Friction coefficient (...,) at points xy (..., 2)."""
        p = np.asarray(xy, dtype=float)
        mu = np.full(p.shape[:-1], self.ground_friction)
        slip = self.is_slippery(p)
        mu[slip] = self.slippery_friction
        return mu

    def is_slippery(self, xy: ArrayLike) -> NDArray[np.bool_]:
        """True (...,) where a point lies on a slippery patch."""
        p = np.asarray(xy, dtype=float)
        out = np.zeros(p.shape[:-1], dtype=bool)
        for x0, x1 in self.slippery:
            out |= (p[..., 0] >= x0) & (p[..., 0] < x1) & (np.abs(p[..., 1]) < self.half_width)
        return out

    def is_rough(self, xy: ArrayLike) -> NDArray[np.bool_]:
        """True (...,) where a point lies in the rock field."""
        p = np.asarray(xy, dtype=float)
        if self.rocks_range is None:
            return np.zeros(p.shape[:-1], dtype=bool)
        x0, x1 = self.rocks_range
        return (p[..., 0] >= x0) & (p[..., 0] < x1) & (np.abs(p[..., 1]) < self.half_width)

    def mean_height(self, xy: ArrayLike, window: float) -> F64:
        """Height (...,) averaged over ``window`` m along x (a staircase becomes its ramp)."""
        p = np.asarray(xy, dtype=float)
        offs = np.linspace(-0.5 * window, 0.5 * window, 15)
        pts = np.repeat(p[..., None, :], offs.size, axis=-2)
        pts[..., 0] += offs
        return np.asarray(self.height_fast(pts).mean(axis=-1), dtype=float)

    def safe_foothold(self, xy: ArrayLike, margin: float) -> F64:
        """Footholds (..., 2) moved along x to keep ``margin`` m from any stair edge."""
        p = np.array(xy, dtype=float)
        if not self.stair_edges.size or margin <= 0:
            return p
        x = p[..., 0]
        for e in self.stair_edges:
            d = x - e
            near = np.abs(d) < margin
            # move to the nearer side of the edge
            x = np.where(near & (d >= 0), e + margin, x)
            x = np.where(near & (d < 0), e - margin, x)
        p[..., 0] = x
        return p


def _dome(h: F64 | float, r: F64 | float, d2: F64) -> F64:
    return np.asarray(h * np.clip(1.0 - d2 / np.square(r), 0.0, None) ** 3, dtype=float)


def _rock_heights(pts: F64, rocks: F64) -> F64:
    """Max over rocks (K, 4) of their domes at points (P, 2); chunked to bound memory."""
    out = np.zeros(len(pts))
    for a in range(0, len(pts), 4096):
        q = pts[a : a + 4096]
        d2 = (q[:, None, 0] - rocks[None, :, 0]) ** 2 + (q[:, None, 1] - rocks[None, :, 1]) ** 2
        out[a : a + 4096] = _dome(rocks[None, :, 2], rocks[None, :, 3], d2).max(axis=1)
    return out
