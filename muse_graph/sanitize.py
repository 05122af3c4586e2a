"""Input sanitising: turn messy logs into a valid Recording, or stop with one clear message.

Two stages (README "When things go wrong" lists what each message means):

- :func:`clean_samples`, which readers call on one stream's raw arrays before the stream is
  built. Timestamps that go backwards are an error naming the stream and the index, or are
  sorted (stably) when ``dataset.sort`` is true. Samples that repeat a timestamp are dropped
  (the first one is kept) and counted. Samples holding NaN or inf are dropped and counted while
  they are at most ``dataset.max_bad_fraction`` of the stream, otherwise it is an error.
- :func:`check_recording` on the built Recording, before any estimator runs. The run keeps
  only the time span where both imu and joints have data. IMU and joint gaps longer than
  ``dataset.max_gap_s`` are an error naming the time. Stale samples (:func:`drop_stale`: a
  driver's burst repeating the last value after a stall) are dropped from every stream but the
  ground truth and counted, so every estimator sees the stall as the gap it is. Shorter gaps,
  and gaps or missing ends of feet and ground truth, become warnings. The mean accelerometer
  norm at rest (:func:`muse_graph.rest.find_rest`, anywhere in the log) must lie in
  [9.0, 10.6] m/s² (a log in g or in mg fails here with a units hint), and a gyro that reads
  deg/s instead of rad/s fails with a hint (:func:`gyro_units_evidence`;
  ``dataset.gyro_units_check: false`` turns it off).

Times in messages are seconds from the start of the run (the first IMU sample, or the start of
the imu/joints overlap when the streams start apart).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal, TypeVar

import numpy as np
from numpy.typing import NDArray

from muse_graph.errors import RecordingError
from muse_graph.recording import ImuStream, Recording, Stream
from muse_graph.rest import Rest, find_rest

if TYPE_CHECKING:
    from muse_graph.config import DatasetConfig

I64 = NDArray[np.int64]
K = TypeVar("K")
S = TypeVar("S", bound=Stream)
Stamp = int | np.integer[Any]

ACC_REST_RANGE = (9.0, 10.6)  # m/s²: g is 9.78-9.83 on Earth; the band allows a scale error
GAP_PERIODS = 3.0  # an interval this many median periods long means samples are missing
BURST_PERIODS = 0.5  # an interval shorter than this many median periods is a burst's
REST_WINDOW_S = 0.5  # length of the quiet stretch that counts as rest, s
# Gyro units. Windows (length, accelerometer smoothing), s: 0.2 s follows a trot's body sway,
# 0.5 s slow swaying; longer windows span whole gait cycles, whose tilt change nets to ~0.
GYRO_WINDOWS_S = ((0.2, 0.1), (0.5, 0.2))
GYRO_MIN_CORR = 0.5  # tilt seen by gyro and accelerometer must correlate this well to compare
# Tilt-change ratio accelerometer/gyro: 1 in rad/s, pi/180 = 0.0175 in deg/s; this splits the
# two on a log scale (sqrt(0.0175) = 0.13), so a 5x scale error either way is still classified.
GYRO_DEG_RATIO_MAX = 0.13
GYRO_PEAK_MAX = 10.0  # rad/s: 99th percentile of |ω| above this is no legged base (570 deg/s)


@dataclass(frozen=True)
class InputPolicy:
    """How lenient the checks are (the ``dataset`` keys of the same names).

    max_gap_s: longest tolerated interval in the imu and joints streams, s.
    max_bad_fraction: largest fraction of a stream's samples that may hold NaN or inf (dropped).
    sort: sort a stream whose timestamps go backwards instead of stopping.

    gyro_units_check: stop when the gyro looks like deg/s (see :func:`gyro_units_evidence`).
    """

    max_gap_s: float = 2.0
    max_bad_fraction: float = 0.01
    sort: bool = False
    gyro_units_check: bool = True

    @classmethod
    def from_dataset(cls, ds: DatasetConfig) -> InputPolicy:
        """The policy that a config's ``dataset`` section sets."""
        return cls(
            max_gap_s=ds.max_gap_s,
            max_bad_fraction=ds.max_bad_fraction,
            sort=ds.sort,
            gyro_units_check=ds.gyro_units_check,
        )


def clean_samples(
    stream: str,
    t_ns: I64,
    columns: Mapping[K, np.ndarray],
    policy: InputPolicy,
    notes: list[str],
    skip_all_nan: bool = False,
) -> tuple[I64, dict[K, np.ndarray]]:
    """One stream's stamps (N,) int64 ns and per-sample arrays (N, ...) made strictly increasing
    and finite (see the module docstring); what was changed is appended to ``notes``.

    stream: the name used in messages (e.g. ``imu.csv`` or ``topic /imu``).
    skip_all_nan: a float column that is NaN in every sample is a "not logged" marker (ROS
    normal-force-only wrenches) and does not make samples bad.
    Raises RecordingError for backwards timestamps (unless ``policy.sort``) and for a share of
    non-finite samples over ``policy.max_bad_fraction``.
    """
    t = np.asarray(t_ns, dtype=np.int64)
    cols = {k: np.asarray(v) for k, v in columns.items()}
    n = int(t.size)
    if n == 0:
        return t, cols
    back = np.flatnonzero(np.diff(t) < 0)
    if back.size:
        i = int(back[0]) + 1
        if not policy.sort:
            raise RecordingError(
                f"{stream}: timestamps go backwards at index {i} ({int(t[i - 1])} ns then "
                f"{int(t[i])} ns); set dataset.sort: true to sort them"
            )
        order = np.argsort(t, kind="stable")
        moved = int((order != np.arange(n)).sum())
        t = t[order]
        cols = {k: v[order] for k, v in cols.items()}
        notes.append(
            f"{stream}: timestamps went backwards at {back.size} place(s), first at index {i}; "
            f"sorted ({moved} samples moved)"
        )
    dup = np.zeros(n, dtype=bool)
    dup[1:] = np.diff(t) == 0
    bad = np.zeros(n, dtype=bool)
    for v in cols.values():
        if v.dtype.kind not in "fc" or v.shape[:1] != (n,):
            continue
        flat = v.reshape(n, -1)
        nonfinite = ~np.isfinite(flat)
        if skip_all_nan:
            nonfinite &= ~np.isnan(flat).all(axis=0)
        bad |= nonfinite.any(axis=1)
    n_bad = int(bad.sum())
    if n_bad:
        frac = n_bad / n
        first = int(np.argmax(bad))
        if frac > policy.max_bad_fraction:
            raise RecordingError(
                f"{stream}: {n_bad} of {n} samples ({frac:.1%}) hold NaN or inf, first at index "
                f"{first}; more than dataset.max_bad_fraction = {policy.max_bad_fraction:g}"
            )
        notes.append(
            f"{stream}: {n_bad} sample(s) holding NaN or inf dropped ({frac:.2%} of {n}, first "
            f"at index {first})"
        )
    if dup.any():
        notes.append(
            f"{stream}: {int(dup.sum())} sample(s) with a duplicated timestamp dropped (first at "
            f"index {int(np.argmax(dup))})"
        )
    drop = dup | bad
    if drop.any():
        keep = ~drop
        t = t[keep]
        cols = {k: (v[keep] if v.shape[:1] == (n,) else v) for k, v in cols.items()}
    return t, cols


def _period_s(s: Stream) -> float:
    """Median sample interval of a stream with >= 2 samples, s."""
    return float(np.median(np.diff(s.t_ns))) * 1e-9


def check_recording(
    rec: Recording, policy: InputPolicy | None = None
) -> tuple[Recording, list[str]]:
    """The part of ``rec`` an estimator can use, and warnings about what is missing.

    Raises RecordingError when imu or joints have fewer than 2 samples or do not overlap, when
    either has a gap over ``policy.max_gap_s``, and when the accelerometer norm at rest is
    outside [9.0, 10.6] m/s², and when the gyro looks like deg/s (unless
    ``policy.gyro_units_check`` is false).
    """
    policy = policy or InputPolicy()
    warnings: list[str] = []
    imu, js = rec.imu, rec.joints
    for s in (imu, js):
        if len(s) < 2:
            raise RecordingError(f"{s.name}: {len(s)} sample(s); a run needs at least 2")
    origin = int(imu.t_ns[0])

    def at(t: Stamp) -> float:
        return (int(t) - origin) * 1e-9

    lo = max(int(imu.t_ns[0]), int(js.t_ns[0]))
    hi = min(int(imu.t_ns[-1]), int(js.t_ns[-1]))
    spans = (
        f"imu {at(imu.t_ns[0]):.3f}–{at(imu.t_ns[-1]):.3f} s, "
        f"joints {at(js.t_ns[0]):.3f}–{at(js.t_ns[-1]):.3f} s"
    )
    if hi <= lo:
        raise RecordingError(f"imu and joints do not overlap in time ({spans})")
    tol = round(2 * max(_period_s(imu), _period_s(js)) * 1e9)
    starts = min(int(imu.t_ns[0]), int(js.t_ns[0]))
    ends = max(int(imu.t_ns[-1]), int(js.t_ns[-1]))
    if lo - starts > tol or ends - hi > tol:
        warnings.append(
            f"imu and joints overlap over {at(lo):.3f}–{at(hi):.3f} s only ({spans}, from the "
            "first IMU sample): the run uses that span, whose start is t=0 in later messages"
        )
        rec = rec.slice(lo, hi + 1)
        origin = lo

    rec = _without_stale(rec, at, warnings)
    for s in (rec.imu, rec.joints):
        if len(s) < 2:
            raise RecordingError(f"{s.name}: fewer than 2 samples where imu and joints overlap")
        d = np.diff(s.t_ns) * 1e-9
        over = np.flatnonzero(d > policy.max_gap_s)
        if over.size:
            i = int(over[0])
            raise RecordingError(
                f"{s.name}: gap of {d[i]:.3f} s at t={at(s.t_ns[i]):.3f} s (after sample {i}) is "
                f"longer than dataset.max_gap_s = {policy.max_gap_s:g} s"
            )
    for other in (rec.imu, rec.joints, rec.feet, rec.groundtruth):
        if other is not None:
            warnings.extend(_gap_warnings(other, lo, hi, at))
    warnings.extend(_check_accelerometer(rec, at))
    if policy.gyro_units_check:
        _check_gyro_units(rec.imu)
    return rec, warnings


def drop_stale(s: S) -> tuple[S, NDArray[np.bool_]]:
    """The stream without its stale samples, and which samples (N,) those were.

    A sample is stale when every float field repeats the previous sample's values exactly and
    one of its two intervals is shorter than BURST_PERIODS median periods: a driver flushing
    the last value again after a stall (the iCub pattern: ~6 samples within 1.5 ms after a gap,
    repeating the value from before it), or a duplicate delivery. Kept, they would make the
    stall look shorter and stamp old values at a later time. A repeat at the normal spacing
    (a quantized sensor holding still) is kept."""
    n = len(s)
    stale = np.zeros(n, dtype=bool)
    fields = [getattr(s, f) for f in s._array_fields()]
    floats = [v.reshape(n, -1) for v in fields if v is not None and v.dtype.kind == "f"]
    if n < 3 or not floats:
        return s, stale
    d = np.diff(s.t_ns)
    short = d < BURST_PERIODS * float(np.median(d))
    near_short = np.zeros(n, dtype=bool)
    near_short[1:] |= short
    near_short[:-1] |= short
    same = np.ones(n - 1, dtype=bool)
    for v in floats:
        same &= np.all(v[1:] == v[:-1], axis=1)
    stale[1:] = same & near_short[1:]
    return (s._take(np.flatnonzero(~stale)) if stale.any() else s), stale


def _without_stale(rec: Recording, at: Callable[[Stamp], float], warnings: list[str]) -> Recording:
    """``rec`` with :func:`drop_stale` applied to every stream but the ground truth."""
    changes: dict[str, Stream] = {}
    for name, s in rec.streams().items():
        if name == "groundtruth":
            continue
        clean, stale = drop_stale(s)
        if stale.any():
            changes[name] = clean
            warnings.append(
                f"{s.name}: {int(stale.sum())} stale sample(s) dropped (exact repeats of the "
                f"previous sample in a burst of stamps, first at t={at(s.t_ns[stale][0]):.3f} s)"
            )
    return rec.replace(**changes) if changes else rec


def _gap_warnings(s: Stream, lo: int, hi: int, at: Callable[[Stamp], float]) -> list[str]:
    """Warnings about missing samples of one stream inside the run's span [lo, hi] ns."""
    if len(s) == 0:
        return [f"{s.name}: no samples within the span of imu and joints"]
    if len(s) < 2:
        return [f"{s.name}: a single sample within the span of imu and joints"]
    out = []
    d = np.diff(s.t_ns)
    period = float(np.median(d))
    big = np.flatnonzero(d > GAP_PERIODS * period)
    if big.size:
        j = int(big[np.argmax(d[big])])
        out.append(
            f"{s.name}: {big.size} gap(s) longer than {GAP_PERIODS:g} sample periods, longest "
            f"{d[j] * 1e-9:.3f} s at t={at(s.t_ns[j]):.3f} s"
        )
    late = int(s.t_ns[0]) - lo
    early = hi - int(s.t_ns[-1])
    if late > GAP_PERIODS * period:
        out.append(f"{s.name}: starts {late * 1e-9:.3f} s late, at t={at(s.t_ns[0]):.3f} s")
    if early > GAP_PERIODS * period:
        out.append(f"{s.name}: ends {early * 1e-9:.3f} s early, at t={at(s.t_ns[-1]):.3f} s")
    return out


def first_rest(imu: ImuStream) -> Rest | None:
    """The first rest anywhere in ``imu`` (at least REST_WINDOW_S, the default gyro gate, no
    gravity gate: the units are not known yet), by the one detector; what ``inspect`` and the
    doctor report on."""
    return find_rest(imu.t_ns, imu.acc, imu.gyro, min_s=REST_WINDOW_S, search_s=None)


def _check_accelerometer(rec: Recording, at: Callable[[Stamp], float]) -> list[str]:
    # Units unknown yet: no gravity gate; the first REST_WINDOW_S of the first rest anywhere.
    imu = rec.imu
    rest = find_rest(
        imu.t_ns,
        imu.acc,
        imu.gyro,
        min_s=REST_WINDOW_S,
        max_s=REST_WINDOW_S,
        search_s=None,
    )
    if rest is None:
        return [
            "imu: no rest period found (quiet gyro and steady accelerometer for "
            f"{REST_WINDOW_S:g} s): accelerometer units not checked"
        ]
    norm, t0, t1 = float(np.linalg.norm(rest.acc_mean)), rest.t0_ns, rest.t1_ns
    lo, hi = ACC_REST_RANGE
    if lo <= norm <= hi:
        return []
    if 0.9 < norm < 1.1:
        hint = "it looks like units of g: multiply the accelerometer by 9.81"
    elif 900 < norm < 1100:
        hint = "it looks like units of mg: multiply the accelerometer by 0.00981"
    else:
        hint = "check its units and scale"
    raise RecordingError(
        f"imu: the accelerometer's mean norm at rest ({at(t0):.1f}–{at(t1):.1f} s) is {norm:.3g} "
        f"m/s², outside [{lo}, {hi}] m/s² (specific force in m/s², about 9.81 at rest); {hint}"
    )


@dataclass(frozen=True)
class GyroUnits:
    """What the motion says about the gyro's units (see :func:`gyro_units_evidence`).

    ratio: tilt change seen by the accelerometer / tilt change the gyro predicts, over the
    windows of ``window_s``; about 1 for rad/s and pi/180 for deg/s (None: no window usable).
    corr: correlation of the two tilt changes (3-vectors over all windows). peak: 99th
    percentile of |ω| as logged. verdict: "deg/s", "rad/s" or "unknown" (too little motion).
    reason: one clause saying why, for messages.
    """

    ratio: float | None
    corr: float | None
    window_s: float | None
    peak: float
    verdict: Literal["rad/s", "deg/s", "unknown"]
    reason: str


def _tilt_fit(
    t_s: np.ndarray, acc: np.ndarray, gyro: np.ndarray, win: float, smooth: float
) -> tuple[float, float] | None:
    """(correlation, magnitude ratio) of the accelerometer's tilt change against the gyro's
    first-order prediction -sum(ω × u dt) over consecutive windows of ``win`` s; None when the
    log is too short. u: the unit gravity direction in the IMU frame, from |acc|-normalised
    accelerometer means over ``smooth`` s (which damp gait accelerations). The gyro's median is
    removed first (its bias; roll and pitch rates of a walking base average to zero)."""
    period = float(np.median(np.diff(t_s)))
    ns = max(1, round(smooth / period))
    nw = max(2, round(win / period))
    if len(t_s) < nw + 2 * ns + 4:
        return None
    kernel = np.ones(ns) / ns
    a = np.stack([np.convolve(acc[:, i], kernel, mode="same") for i in range(3)], axis=1)
    norm = np.linalg.norm(a, axis=1, keepdims=True)
    u = a / np.where(norm > 0, norm, 1.0)
    w = gyro - np.median(gyro, axis=0)
    dt = np.diff(t_s, append=t_s[-1])
    c = np.cumsum(np.cross(w, u) * dt[:, None], axis=0)
    starts = np.arange(ns, len(t_s) - nw - ns, nw)
    if starts.size < 3:
        return None
    pred = -(c[starts + nw - 1] - c[starts - 1])
    seen = u[starts + nw] - u[starts]
    pp, ss = float(np.sum(pred * pred)), float(np.sum(seen * seen))
    if pp <= 0 or ss <= 0:
        return None
    return float(np.sum(pred * seen)) / float(np.sqrt(pp * ss)), float(np.sqrt(ss / pp))


def gyro_units_evidence(imu: ImuStream) -> GyroUnits:
    """Whether an IMU stream's gyro (N, 3) reads rad/s or deg/s, judged from the motion.

    Rest noise cannot tell (a good deg/s gyro looks like a cheap rad/s one), so the test is the
    attitude change: the gravity direction the accelerometer sees must turn as the integrated
    gyro says. When both agree in shape (correlation >= GYRO_MIN_CORR) their magnitude ratio
    decides: ~1 is rad/s, ~pi/180 deg/s. Without such motion (a robot standing or trotting in
    place with little sway) the peak rate decides: a 99th percentile over GYRO_PEAK_MAX rad/s
    is deg/s; otherwise the verdict is "unknown".
    """
    gyro, acc = imu.gyro, imu.acc
    peak = float(np.percentile(np.linalg.norm(gyro, axis=1), 99)) if len(gyro) else 0.0
    best: tuple[float, float, float] | None = None
    if len(imu) >= 4:
        for win, smooth in GYRO_WINDOWS_S:
            fit = _tilt_fit(imu.t_s, acc, gyro, win, smooth)
            if fit is not None and (best is None or fit[0] > best[0]):
                best = (fit[0], fit[1], win)
    if best is not None and best[0] >= GYRO_MIN_CORR:
        corr, ratio, win = best
        deg = ratio < GYRO_DEG_RATIO_MAX
        why = (
            f"the accelerometer sees {ratio:.3g}x the tilt change the integrated gyro predicts "
            f"(correlation {corr:.2f} over {win:g}-s windows; 1 for rad/s, 0.0175 for deg/s)"
        )
        return GyroUnits(ratio, corr, win, peak, "deg/s" if deg else "rad/s", why)
    best_corr = None if best is None else best[0]
    if peak > GYRO_PEAK_MAX:
        why = (
            f"its 99th-percentile rate is {peak:.3g} rad/s, which no legged base turns at "
            f"(over {GYRO_PEAK_MAX:g} rad/s)"
        )
        return GyroUnits(None, best_corr, None, peak, "deg/s", why)
    why = "too little tilting motion to compare the gyro with the accelerometer"
    return GyroUnits(None, best_corr, None, peak, "unknown", why)


def _check_gyro_units(imu: ImuStream) -> None:
    ev = gyro_units_evidence(imu)
    if ev.verdict == "deg/s":
        raise RecordingError(
            f"imu: the gyro looks like deg/s, not rad/s: {ev.reason}; multiply the gyro by "
            "pi/180 (0.017453), or set dataset.gyro_units_check: false if it is rad/s"
        )
