"""Gait timing and world-frame foot trajectories: stance footholds, swings and slips.

Each leg's timeline is a list of segments: stance (foot fixed in the world, or sliding on a
slippery patch) and swing (quintic in every axis plus a lift bump). Lift-off and touch-down
happen half-way between two encoder samples, slip onset and end a quarter sample away from one,
so no sample and no finite-difference stencil around a sample straddles a switch: a sample is
either exactly still, or moving by more than the 0.01 m/s slip threshold.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from muse_graph.errors import ConfigError
from muse_graph.simulate.config import GaitConfig, TerrainConfig
from muse_graph.simulate.smooth import lift, quintic, smoothstep
from muse_graph.simulate.terrain import Terrain
from muse_graph.simulate.trajectory import MARGIN, BaseTrajectory

F64 = NDArray[np.float64]
BoolA = NDArray[np.bool_]

SWING_DELAY = 0.15  # fraction of a swing spent lifting before (and lowering after) moving on
SLIP_LABEL_SPEED = 0.01  # m/s: a foot in contact sliding faster than this is labelled slipping


def gait_phases(feet_xy_b: F64, gait: str) -> F64:
    """Phase offset (L,) in cycles of each leg, from where its foot sits on the body.

    trot: front-left and rear-right together, the other diagonal half a cycle later.
    crawl: rear-left, front-left, rear-right, front-right (one foot in swing at a time).
    """
    front, left = feet_xy_b[:, 0] > 0, feet_xy_b[:, 1] > 0
    if gait == "stand":
        return np.zeros(len(feet_xy_b))
    if (
        len(feet_xy_b) != 4
        or len({(bool(f), bool(le)) for f, le in zip(front, left, strict=True)}) != 4
    ):
        raise ConfigError(f"gait {gait!r} needs four legs, one per body corner")
    if gait == "trot":
        return np.where(front == left, 0.0, 0.5)
    order = {(False, True): 0.0, (True, True): 0.25, (False, False): 0.5, (True, False): 0.75}
    return np.array([order[(bool(f), bool(le))] for f, le in zip(front, left, strict=True)])


@dataclass(frozen=True)
class LegPlan:
    """One leg's segments, S of them, in time order (arrays of length S).

    kind: 0 stance, 1 swing. t0, t1: segment start and end, s. p0, p1: (S, 3) world positions
    at the start and end (they differ in a stance only by the slip displacement). height: swing
    lift, m. slip_on, slip_off: sliding interval, s (NaN without slip); slip_v: peak speed, m/s;
    slip_dir: (S, 3) unit sliding direction in the world.
    """

    kind: NDArray[np.int64]
    t0: F64
    t1: F64
    p0: F64
    p1: F64
    height: F64
    slip_on: F64
    slip_off: F64
    slip_v: F64
    slip_dir: F64
    ramp: float

    def _seg(self, t: F64) -> NDArray[np.intp]:
        return np.clip(np.searchsorted(self.t0, t, side="right") - 1, 0, len(self.t0) - 1)

    def _slip(self, i: NDArray[np.intp], t: F64) -> tuple[F64, F64]:
        """Slide distance (N,) m and speed (N,) m/s of stance segments i at times t."""
        on, off, vmax, tr = self.slip_on[i], self.slip_off[i], self.slip_v[i], self.ramp
        has = np.isfinite(on)
        on = np.where(has, on, 0.0)
        off = np.where(has, off, 0.0)
        vmax = np.where(has, vmax, 0.0)
        tau = np.clip(t - on, 0.0, None)
        dur = off - on
        k = 0.5 * np.pi / tr
        # speed: quarter-sine rise over tr, hold, quarter-sine fall over tr
        rise = tau < tr
        fall_t = np.clip(tau - (dur - tr), 0.0, tr)
        speed = np.where(
            rise,
            vmax * np.sin(k * np.minimum(tau, tr)),
            np.where(tau < dur, vmax * np.cos(k * fall_t), 0.0),
        )
        d_rise = vmax / k * (1 - np.cos(k * np.minimum(tau, tr)))
        d_hold = vmax * np.clip(np.minimum(tau, dur - tr) - tr, 0.0, None)
        d_fall = np.where(tau > dur - tr, vmax / k * np.sin(k * fall_t), 0.0)
        dist = d_rise + d_hold + d_fall
        speed = np.where(tau >= dur, 0.0, speed)
        return np.where(has, dist, 0.0), np.where(has, speed, 0.0)

    def evaluate(self, t: ArrayLike) -> tuple[F64, F64, BoolA, BoolA]:
        """Foot position (N, 3) and velocity (N, 3) in the world, contact (N,), slip (N,)."""
        tt = np.asarray(t, dtype=float)
        i = self._seg(tt)
        stance = self.kind[i] == 0
        p0, p1 = self.p0[i], self.p1[i]
        dur = self.t1[i] - self.t0[i]
        s = (tt - self.t0[i]) / dur
        fz, dfz, _ = quintic(s)
        # horizontal travel starts late and ends early: the foot is up before it moves over an edge
        fh, dfh, _ = quintic((s - SWING_DELAY) / (1 - 2 * SWING_DELAY))
        dfh = dfh / (1 - 2 * SWING_DELAY)
        h = self.height[i]
        sc = np.clip(s, 0, 1)
        dlift = 64.0 * 3 * sc**2 * (1 - sc) ** 2 * (1 - 2 * sc)
        pos_sw = p0 + (p1 - p0) * fh[:, None]
        pos_sw[:, 2] = p0[:, 2] + (p1[:, 2] - p0[:, 2]) * fz + h * lift(s)
        vel_sw = (p1 - p0) * (dfh / dur)[:, None]
        vel_sw[:, 2] = (p1[:, 2] - p0[:, 2]) * dfz / dur + h * dlift / dur
        dist, speed = self._slip(i, tt)
        d = self.slip_dir[i]
        pos_st = p0 + d * dist[:, None]
        vel_st = d * speed[:, None]
        pos = np.where(stance[:, None], pos_st, pos_sw)
        vel = np.where(stance[:, None], vel_st, vel_sw)
        slip = stance & (speed > SLIP_LABEL_SPEED)
        return pos, vel, stance, slip

    def load_weight(self, t: ArrayLike, load_time: float) -> F64:
        """Share weight (N,) in [0, 1] of the foot in the load distribution (0 in swing).

        It ramps smoothly in after touch-down and out before lift-off over ``load_time`` s.
        """
        tt = np.asarray(t, dtype=float)
        i = self._seg(tt)
        t0, t1 = self.t0[i], self.t1[i]
        tau = np.minimum(load_time, 0.25 * (t1 - t0))
        w = smoothstep((tt - t0) / tau) * smoothstep((t1 - tt) / tau)
        return np.where(self.kind[i] == 0, w, 0.0)


def _snap_half(t: float, dt: float) -> float:
    """The nearest time half-way between two samples of period dt."""
    return float((np.floor(t / dt) + 0.5) * dt)


@dataclass
class _Seg:
    kind: int
    t0: float
    t1: float
    p0: F64
    p1: F64
    height: float = 0.0
    slip_on: float = float("nan")
    slip_off: float = float("nan")
    slip_v: float = float("nan")
    slip_dir: F64 = field(default_factory=lambda: np.zeros(3))


def slip_distance(v_peak: float, duration: float, ramp: float) -> float:
    """Total slide (m) of a slip with peak speed v_peak (m/s) lasting duration s."""
    return v_peak * (duration - 2.0 * ramp + 4.0 * ramp / np.pi)


def plan_feet(
    traj: BaseTrajectory,
    terrain: Terrain,
    gait: GaitConfig,
    tcfg: TerrainConfig,
    feet_xy_b: F64,
    duration: float,
    sample_dt: float,
    rng: np.random.Generator,
) -> list[LegPlan]:
    """Foot timelines for every leg (in the order of feet_xy_b (L, 2)).

    Footholds are the nominal foot points (feet_xy_b, in the base at base height) at mid-stance,
    moved off stair edges and dropped onto the terrain. A stance that lands on a slippery patch
    slides with probability ``slip_probability`` at a peak speed drawn in
    [slip_speed_min, slip_speed_max], roughly backwards, for ``slip_fraction`` of the stance.
    """
    if tcfg.slip_speed_max < tcfg.slip_speed_min:
        raise ConfigError("slip_speed_max must not be below slip_speed_min")
    phases = gait_phases(feet_xy_b, gait.gait)
    period = gait.cycle_time
    t_swing = (1.0 - gait.duty_factor) * period
    t_end = duration + MARGIN
    ramp = min(tcfg.slip_ramp_time, 10.0 * sample_dt)
    if 2 * ramp + 2 * sample_dt > tcfg.slip_fraction * gait.duty_factor * period:
        raise ConfigError("stance too short for the slip ramps: lower slip_ramp_time")

    def foothold(leg: int, t: float) -> F64:
        st = traj.state(np.array([t]))
        pw = st.p[0] + st.R[0] @ np.array([feet_xy_b[leg, 0], feet_xy_b[leg, 1], 0.0])
        xy = terrain.safe_foothold(pw[:2], gait.edge_margin)
        return np.array([xy[0], xy[1], float(terrain.height(xy))])

    def stance(t0: float, t1: float, p: F64) -> _Seg:
        seg = _Seg(0, t0, t1, p, p)
        if not (terrain.is_slippery(p[:2]) and rng.random() < tcfg.slip_probability):
            return seg
        margin = 0.5 * (1 - tcfg.slip_fraction) * (t1 - t0)
        # a quarter sample after / before a sample: see the module docstring
        seg.slip_on = (np.ceil((t0 + margin) / sample_dt) + 0.25) * sample_dt
        seg.slip_off = (np.floor((t1 - margin) / sample_dt) - 0.25) * sample_dt
        seg.slip_v = float(rng.uniform(tcfg.slip_speed_min, tcfg.slip_speed_max))
        yaw = float(traj.state(np.array([t0])).rpy[0, 2])
        ang = yaw + np.pi + rng.uniform(-np.pi / 3, np.pi / 3)
        seg.slip_dir = np.array([np.cos(ang), np.sin(ang), 0.0])
        dist = slip_distance(seg.slip_v, seg.slip_off - seg.slip_on, ramp)
        seg.p1 = p + dist * seg.slip_dir
        return seg

    plans: list[LegPlan] = []
    for leg in range(len(feet_xy_b)):
        lifts: list[float] = []
        if gait.gait != "stand":
            n = 0
            while (t_lo := gait.stand_time + (phases[leg] + n) * period) <= t_end:
                lifts.append(_snap_half(t_lo, sample_dt))
                n += 1
        p_first = foothold(leg, 0.0)
        segs = [_Seg(0, -MARGIN - 1.0, lifts[0] if lifts else t_end + 1.0, p_first, p_first)]
        for k, t_lo in enumerate(lifts):
            t_td = _snap_half(t_lo + t_swing, sample_dt)
            t_next = lifts[k + 1] if k + 1 < len(lifts) else t_end + 1.0
            target = foothold(leg, 0.5 * (t_td + min(t_next, t_td + gait.duty_factor * period)))
            p = segs[-1].p1
            height = gait.swing_height + 0.75 * abs(target[2] - p[2])
            segs.append(_Seg(1, t_lo, t_td, p, target, height))
            segs.append(stance(t_td, t_next, target))
        plans.append(
            LegPlan(
                kind=np.array([s.kind for s in segs], dtype=np.int64),
                t0=np.array([s.t0 for s in segs]),
                t1=np.array([s.t1 for s in segs]),
                p0=np.array([s.p0 for s in segs]),
                p1=np.array([s.p1 for s in segs]),
                height=np.array([s.height for s in segs]),
                slip_on=np.array([s.slip_on for s in segs]),
                slip_off=np.array([s.slip_off for s in segs]),
                slip_v=np.array([s.slip_v for s in segs]),
                slip_dir=np.array([s.slip_dir for s in segs]),
                ramp=ramp,
            )
        )
    return plans
