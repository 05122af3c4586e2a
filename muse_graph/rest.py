"""Rest detection: the one place that decides when a log shows the robot standing still.

Every consumer asks :func:`find_rest`: the input check (accelerometer units), the front end's
calibration (whose rest and noise the smoother takes through the track, gyro-bias prior
included) and the GTSAM peers (constant IMU bias). It reads only the IMU (and optionally the
joint angles), never ground truth.

Rule. The IMU stream is averaged over sliding windows of ``window_s`` (0.1 s: well above the
white noise, far below a trot's 0.1–0.5 rad/s swings). A candidate rest starting at sample k
takes its reference from the samples in [t_k, t_k + min_s): the per-axis mean and standard
deviation σ of the gyro, the specific force and (if given) the joint angles. A window is *still*
when, for every channel and axis, its mean lies within ``n_sigma`` standard errors
(σ/√w, with a small floor for noise-free logs) of the reference mean, and when the absolute
gates hold: the window-mean gyro norm is below ``gyro_max`` and, when ``gravity`` is given, the
window-mean specific-force norm is within ``acc_tol`` of it. The rest runs from k up to the
sample before the first window that is not still (or the end of the log, or ``max_s``), and
counts when it lasts at least ``min_s``. The earliest start k with at most ``search_s`` s
after the first sample wins; ``search_s = 0`` (the default) asks for a rest at the very start.

Resolution: the ends are placed to within one window. The end is conservative (the rest stops
before the first window that holds motion). A start found by searching may take in the last
few samples of a motion that stops abruptly, since they inflate the reference's σ. (A robust
σ, from the median absolute deviation, halves that, but moves the smoother's rest by a few
samples and its ATE by up to 9e-7 m on the regression runs, so it is left for issue 18.)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]

WINDOW_S = 0.1  # s: averaging window of the stillness test
N_SIGMA = 6.0  # a still window's mean stays within this many standard errors of the rest's
GYRO_FLOOR = 1e-4  # rad/s: smallest standard error (noise-free logs)
ACC_FLOOR = 1e-3  # m/s² (or the log's unit): the same for the specific force
Q_FLOOR = 1e-4  # rad: the same for joint angles
GYRO_MAX = 0.1  # rad/s: a standing robot's 0.1-s mean gyro is bias and noise only (room for
# a poor gyro's zero-rate offset, ~6 deg/s; the relative test above rejects motion)


@dataclass(frozen=True, eq=False)
class Rest:
    """A stretch of the log where the robot stands still.

    start, stop: sample indices, the rest is samples [start, stop) of the arrays given.
    t0_ns, t1_ns: stamps of its first and last sample, ns. duration_s = (t1_ns − t0_ns)·1e-9.
    acc_mean, acc_std (3,): mean and standard deviation of the specific force over the rest, in
    the frame and unit of the input (m/s² for an IMU in SI); gyro_mean, gyro_std (3,): the same
    for the angular rate, rad/s. At rest the gyro mean is the gyro bias (plus the earth's rate).
    """

    start: int
    stop: int
    t0_ns: int
    t1_ns: int
    acc_mean: F64
    acc_std: F64
    gyro_mean: F64
    gyro_std: F64

    @property
    def duration_s(self) -> float:
        """Time from the first to the last sample of the rest, s."""
        return (self.t1_ns - self.t0_ns) * 1e-9


def find_rest(
    t_ns: I64,
    acc: F64,
    gyro: F64,
    *,
    q: F64 | None = None,
    min_s: float = 0.5,
    max_s: float | None = None,
    search_s: float | None = 0.0,
    gravity: float | None = None,
    gyro_max: float = GYRO_MAX,
    acc_tol: float = 0.3,
    window_s: float = WINDOW_S,
    n_sigma: float = N_SIGMA,
) -> Rest | None:
    """The earliest rest of at least ``min_s`` s starting within ``search_s`` s of the first
    sample (None: anywhere), or None when there is none (rule in the module docstring).

    t_ns (N,) int64 increasing stamps, ns; acc (N, 3) specific force, m/s² (any unit when
    ``gravity`` is None); gyro (N, 3) angular rate, rad/s; q (N, J) joint angles on the same
    stamps, rad, optional. max_s: cut the rest after this long (its samples within max_s of its
    start), e.g. to average over a fixed span. gravity: the expected specific-force norm at
    rest, m/s², or None to skip that gate (a log whose units are still unknown).
    gyro_max: bound on the window-mean gyro norm, rad/s; acc_tol: on | |f| − gravity |, m/s².
    """
    t_ns = np.asarray(t_ns, dtype=np.int64)
    n = int(t_ns.size)
    if n < 2:
        return None
    t = (t_ns - t_ns[0]) * 1e-9
    w = max(1, round(window_s / float(np.median(np.diff(t)))))
    if n < w:
        return None
    chans = [(np.asarray(gyro, float), GYRO_FLOOR), (np.asarray(acc, float), ACC_FLOOR)]
    if q is not None:
        chans.append((np.asarray(q, float).reshape(n, -1), Q_FLOOR))
    kernel = np.ones(w) / w
    means = [
        np.stack([np.convolve(x[:, i], kernel, "valid") for i in range(x.shape[1])], axis=1)
        for x, _ in chans
    ]
    gate = np.linalg.norm(means[0], axis=1) > gyro_max  # (N - w + 1,) fails an absolute gate
    if gravity is not None:
        gate |= np.abs(np.linalg.norm(means[1], axis=1) - gravity) > acc_tol
    ctx = _Ctx(t, chans, means, gate, w, n_sigma, min_s)
    last = n - 1 if search_s is None else int(np.searchsorted(t, search_s, side="right")) - 1
    found = _earliest(ctx, min(last, n - 2))
    if found is None:
        return None
    k, stop = found
    if max_s is not None:
        stop = min(stop, int(np.searchsorted(t_ns, t_ns[k] + round(max_s * 1e9), "right")))
    a, g = chans[1][0][k:stop], chans[0][0][k:stop]
    return Rest(
        start=k,
        stop=stop,
        t0_ns=int(t_ns[k]),
        t1_ns=int(t_ns[stop - 1]),
        acc_mean=a.mean(axis=0),
        acc_std=a.std(axis=0),
        gyro_mean=g.mean(axis=0),
        gyro_std=g.std(axis=0),
    )


@dataclass(frozen=True, eq=False)
class _Ctx:
    t: F64  # (N,) s from the first sample
    chans: list[tuple[F64, float]]  # (N, d) samples and their standard-error floor
    means: list[F64]  # (N - w + 1, d) window means per channel
    gate: NDArray[np.bool_]  # (N - w + 1,) window fails an absolute gate
    w: int
    n_sigma: float
    min_s: float


def _rest_from(c: _Ctx, k: int, full: bool) -> int | None:
    """Stop index of the rest starting at sample k, or None if it is shorter than min_s.

    With ``full`` False only the windows needed to decide the min_s test are examined and the
    stop index is not final (a cheap test while searching).
    """
    n = c.t.size
    n_probe = int(np.searchsorted(c.t, c.t[k] + c.min_s)) - k
    if n - k < max(c.w, n_probe, 2):
        return None
    n_win = c.gate.size - k if full else min(c.gate.size - k, n_probe + 1)
    moving = c.gate[k : k + n_win].copy()
    for (x, floor), m in zip(c.chans, c.means, strict=True):
        ref = x[k : k + n_probe]
        tol = c.n_sigma * np.maximum(ref.std(axis=0) / np.sqrt(c.w), floor)
        moving |= (np.abs(m[k : k + n_win] - ref.mean(axis=0)) > tol).any(axis=1)
    # Window j covers samples j..j+w-1: the rest ends before the first moving window.
    stop = k + int(np.argmax(moving)) if moving.any() else (n if full else k + n_win)
    # Half a sample of slack: a rest of exactly min_s counts at any rate.
    half = 0.5 * float(c.t[min(k + 1, n - 1)] - c.t[k])
    if stop - k < 2 or c.t[stop - 1] - c.t[k] < c.min_s - half:
        return None
    return stop


def _earliest(c: _Ctx, last: int) -> tuple[int, int] | None:
    """(start, stop) of the rest with the earliest start in [0, last], or None.

    Every start is tried, those that cannot pass cheaply ruled out first (:func:`_maybe`).
    """
    ks = np.arange(last + 1) if last < 1 else np.flatnonzero(_maybe(c, last))
    for k in ks.tolist():
        if _rest_from(c, k, full=False) is not None:
            stop = _rest_from(c, k, full=True)
            assert stop is not None  # the same windows decide both
            return k, stop
    return None


def _maybe(c: _Ctx, last: int) -> NDArray[np.bool_]:
    """(last + 1,) False for starts whose first min_s surely fails the test of :func:`_rest_from`.

    A necessary condition, vectorised over the starts: the reference mean and σ from prefix
    sums, and the extreme window means over the fewest windows any start must pass (a subset
    of each start's own), against a tolerance widened by 1 % for the prefix sums' rounding.
    """
    from scipy.ndimage import maximum_filter1d, minimum_filter1d

    n = c.t.size
    k = np.arange(last + 1)
    end = np.searchsorted(c.t, c.t[k] + c.min_s)  # each start's reference is [k, end)
    ok = (end - k >= 2) & (n - k >= c.w)
    span = int(max(1, (end - k)[ok].min())) if ok.any() else 1
    n_win = c.gate.size
    k = np.minimum(k, n_win - 1)
    lim = np.minimum(k + span, n_win)  # windows [k, lim] are each start's first span + 1
    bad = np.concatenate([[0], np.cumsum(c.gate)])
    ok &= bad[lim] == bad[k]  # no absolute gate failed (windows k .. lim - 1)
    count = np.maximum(end - k, 1)[:, None]
    for (x, floor), m in zip(c.chans, c.means, strict=True):
        x0 = x - x.mean(axis=0)  # centred: smaller prefix sums, less rounding
        s1 = np.concatenate([np.zeros((1, x.shape[1])), np.cumsum(x0, axis=0)])
        s2 = np.concatenate([np.zeros((1, x.shape[1])), np.cumsum(x0**2, axis=0)])
        mean = (s1[end] - s1[k]) / count
        var = np.maximum((s2[end] - s2[k]) / count - mean**2, 0.0)
        tol = 1.01 * c.n_sigma * np.maximum(np.sqrt(var / c.w), floor) + 1e-9 * np.abs(x).max()
        m0 = m - x.mean(axis=0)
        size = span + 1  # max / min over windows [k, k + span]
        hi = maximum_filter1d(m0, size, axis=0, mode="nearest", origin=-(size // 2))[k]
        lo = minimum_filter1d(m0, size, axis=0, mode="nearest", origin=-(size // 2))[k]
        ok &= ((hi - mean <= tol) & (mean - lo <= tol)).all(axis=1)
    return ok
