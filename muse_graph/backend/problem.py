"""The factor graph as a sequence of per-keyframe increments (new factors and new values).

Keys: X(k) Pose3 base in world, V(k) world velocity (3,) m/s, B(k) imuBias.ConstantBias
([acc m/s², gyro rad/s], base frame); in camera anchor mode O(j) Pose3, the camera's odometry
frame in the world during anchor segment j (added at the first keyframe of the segment).
Step k holds everything that becomes known at keyframe k: the IMU factor from k−1 (or weak
bridge factors across an IMU gap), the leg-velocity factor at k, the camera factor ending at k
(and a new anchor with its random-walk link), and for k = 0 the three priors. iSAM2 and the
fixed-lag smoother feed the steps one by one; batch LM sums them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import gtsam
import numpy as np
from gtsam.symbol_shorthand import B, V, X
from numpy.typing import NDArray

from factors import leg_velocity_bias_factor, leg_velocity_factor
from factors.noise import leg_velocity_noise
from muse_graph.backend.camera import CameraTerms
from muse_graph.backend.errors import SmootherError
from muse_graph.backend.footholds import foothold_terms
from muse_graph.backend.gaps import bridge_gap, front_turn, leg_motion
from muse_graph.backend.imu import (
    NO_NOISE,
    BaseImu,
    imu_noise,
    imu_to_base,
    preintegration_params,
)
from muse_graph.backend.keyframes import gap_spans, select_keyframes
from muse_graph.backend.leg_bias import add_leg_bias, uses_leg_bias
from muse_graph.backend.measurements import (
    LegMeasurements,
    camera_at,
    leg_velocity_at,
    velocity_transport,
)
from muse_graph.backend.missing import (
    ImuFill,
    fill_note,
    imu_fill,
    preintegrate_filled,
    without_joint_gaps,
)
from muse_graph.backend.motion_noise import motion_densities
from muse_graph.backend.rest import rest_gyro_bias
from muse_graph.backend.state import insert_state
from muse_graph.config import BackendConfig
from muse_graph.geometry import level_attitude, quat_to_rot, rot_to_quat
from muse_graph.recording import Recording, Transform
from muse_graph.track import FrontendTrack, TrackCalibration

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]

# Factor classes by their role, for error messages (the leg factors are Python CustomFactors;
# a between factor is a gap bridge, or the camera's in a step that has an IMU factor).
_FACTOR_NAMES = {
    "CombinedImuFactor": "IMU",
    "CustomFactor": "leg velocity",
    "PriorFactorPose3": "prior",
    "PriorFactorVector": "prior",
    "PriorFactorConstantBias": "prior",
    "BetweenFactorPose3": "gap bridge",
    "BetweenFactorVector": "gap bridge",
    "BetweenFactorConstantBias": "gap bridge",
}
GRAVITY_PRIOR_WINDOW_S = 0.1  # s of specific force that level the gravity prior (at rest)
UNTRANSPORTED_WINDOW_S = 0.02  # leg averaging window without IMU transport (5 samples at 250 Hz)


@dataclass(eq=False)
class Step:
    """What keyframe k adds: ``factors`` and the initial ``values`` of X(k), V(k), B(k) (and of
    a new camera anchor). ``pim`` preintegrates keyframe k−1 -> k (None at k = 0 and across an
    IMU gap); ``anchor``: the key of the camera anchor keyframe k's camera factor uses, or None;
    ``footholds``: the foothold keys F(j) keyframe k's foothold factors use; ``leg_bias``: the
    key of keyframe k's leg-velocity bias L(k) (None: no bias states)."""

    k: int
    t_ns: int
    factors: gtsam.NonlinearFactorGraph
    values: gtsam.Values
    pim: gtsam.PreintegratedCombinedMeasurements | None = None
    n_custom: int = 0
    anchor: int | None = None
    footholds: list[int] = field(default_factory=list)
    leg_bias: int | None = None


@dataclass(eq=False)
class Problem:
    """A smoothing problem built from one Recording (and optionally the front end's track).

    kf_idx: (K,) IMU sample index of each keyframe; kf_t_ns: (K,) their times, ns.
    t0_ns: time origin of the float-second timestamps given to the fixed-lag smoother.
    noise: the IMU noise densities used. leg_r1_factor: (3, 3) calibration applied to the front
    end's leg R1 (identity: none; None: no leg factors). settings: what the graph took from the
    calibration or ``sensors:`` (:func:`smoother_settings`), for metrics.json and config.yaml.
    fill: how the IMU's missing samples are filled (:mod:`~muse_graph.backend.missing`).
    """

    imu: BaseImu
    params: gtsam.PreintegrationCombinedParams
    kf_idx: NDArray[np.intp]
    kf_t_ns: I64
    steps: list[Step]
    warnings: list[str] = field(default_factory=list)
    noise: dict[str, float] = field(default_factory=dict)
    leg_r1_factor: F64 | None = None
    settings: dict[str, Any] = field(default_factory=dict)
    fill: ImuFill | None = None

    @property
    def t0_ns(self) -> int:
        return int(self.kf_t_ns[0])

    def time_s(self, k: int) -> float:
        """Keyframe k's time relative to the first keyframe, s."""
        return float(self.kf_t_ns[k] - self.kf_t_ns[0]) * 1e-9

    def graph(self) -> gtsam.NonlinearFactorGraph:
        """All factors of all steps."""
        g = gtsam.NonlinearFactorGraph()
        for s in self.steps:
            g.push_back(s.factors)
        return g

    def initial(self) -> gtsam.Values:
        """All initial values."""
        v = gtsam.Values()
        for s in self.steps:
            v.insert(s.values)
        return v

    @property
    def n_custom(self) -> int:
        """Number of Python CustomFactors in the graph."""
        return sum(s.n_custom for s in self.steps)

    def keyframe_factors(self, k: int) -> list[str]:
        """Short names of the factors on keyframe k's X, V or B (steps k and k+1), e.g.
        ['prior', 'IMU from x3', 'leg velocity', 'IMU to x5']."""
        mine = {X(k), V(k), B(k)}
        out: list[str] = []
        for step in self.steps[max(k, 0) : k + 2]:
            for i in range(step.factors.size()):
                f = step.factors.at(i)
                if f is None or not set(f.keys()) & mine:
                    continue
                name = _FACTOR_NAMES.get(type(f).__name__, type(f).__name__)
                if any(chr(gtsam.Symbol(key).chr()) == "f" for key in list(f.keys())):
                    name = "foothold"
                if name == "IMU":
                    name = f"IMU to x{k + 1}" if step.k == k + 1 else f"IMU from x{k - 1}"
                elif name == "gap bridge" and step.pim is not None:
                    name = "camera"  # a between factor in a step with an IMU factor
                elif name == "gap bridge" and step.k == k + 1:
                    name = f"gap bridge to x{k + 1}"
                elif name == "gap bridge":
                    name = f"gap bridge from x{k - 1}"
                if name not in out:
                    out.append(name)
        return out

    def has_imu_factor(self, k: int) -> bool:
        """Whether keyframe k is linked to a neighbour by a preintegrated IMU factor."""
        return any(n.startswith("IMU") for n in self.keyframe_factors(k))

    def describe_keyframe(self, k: int) -> str:
        """'keyframe 33 at t=2.599 s, 64.3 ms after keyframe 32 and 1.2 ms before keyframe
        34; factors: gap bridge from x32, leg velocity, IMU to x34'."""
        if not 0 <= k < self.kf_t_ns.size:
            return f"keyframe {k}"
        text = f"keyframe {k} at t={self.time_s(k):.3f} s"
        if k > 0:
            dt = float(self.kf_t_ns[k] - self.kf_t_ns[k - 1]) * 1e-9
            text += f", {dt * 1e3:.1f} ms after keyframe {k - 1}"
        if k + 1 < self.kf_t_ns.size:
            dt = float(self.kf_t_ns[k + 1] - self.kf_t_ns[k]) * 1e-9
            text += f" and {dt * 1e3:.1f} ms before keyframe {k + 1}"
        return text + "; factors: " + (", ".join(self.keyframe_factors(k)) or "none")

    def describe_key(self, key: int) -> str:
        """'x4 (keyframe 4 at t=0.400 s)' for a GTSAM key."""
        sym = gtsam.Symbol(key)
        k = int(sym.index())
        if chr(sym.chr()) == "o":
            return f"{sym.string()} (camera anchor {k})"
        if 0 <= k < self.kf_t_ns.size:
            return f"{sym.string()} (keyframe {k} at t={self.time_s(k):.3f} s)"
        return sym.string()


@dataclass(frozen=True, eq=False)
class _Inputs:
    """What the step builders read. imu: in the base frame; kf (K,) IMU indices of the
    keyframes, kf_t (K,) their times, ns; bridged: {first: last IMU index} of each bridged gap
    span (:func:`~muse_graph.backend.keyframes.gap_spans`); fill: the IMU's missing samples;
    T_b_c (4, 4); white: (K−1, 2) white-noise densities of each IMU factor
    (:mod:`~muse_graph.backend.motion_noise`; None: the params' own);
    track: the front end's track at its own rate; at_imu, at_kf: the same at the IMU stamps and
    at the keyframes (nearest sample, resampled once here)."""

    cfg: BackendConfig
    imu: BaseImu
    noise: dict[str, float]
    params: gtsam.PreintegrationCombinedParams
    kf: NDArray[np.intp]
    kf_t: I64
    bridged: dict[int, int]
    fill: ImuFill
    T_b_c: F64
    track: FrontendTrack | None
    at_imu: FrontendTrack | None
    at_kf: FrontendTrack | None
    calib: TrackCalibration | None = None
    noise_source: str = "sensors"
    white: F64 | None = None


@dataclass(frozen=True, eq=False)
class _Prior:
    """The first keyframe's prior mean and the gyro-bias sigma it gets, rad/s; from_rest:
    whether the bias comes from the calibration's rest."""

    nav: gtsam.NavState
    bias: gtsam.imuBias.ConstantBias
    gyro_bias_sigma: float
    from_rest: bool = False


def _extrinsic(T: Transform, what: str) -> F64:
    """A meta transform (4, 4); the robot must have resolved a URDF frame name already."""
    if isinstance(T, str):
        raise SmootherError(
            f"{what} is the URDF frame {T!r}: resolve the robot's frames before smoothing "
            "(muse_graph.run.runner.resolve_robot)"
        )
    return np.asarray(T, dtype=float).reshape(4, 4)


def _nav(R: F64, p: F64, v: F64) -> gtsam.NavState:
    return gtsam.NavState(gtsam.Rot3(R), np.asarray(p, float), np.asarray(v, float))


def _inputs(rec: Recording, cfg: BackendConfig, track: FrontendTrack | None) -> _Inputs:
    """IMU in the base, noise, keyframes and the track resampled at the IMU stamps."""
    T_b_imu = _extrinsic(rec.meta.T_b_imu, "meta.T_b_imu")
    T_b_c = _extrinsic(rec.meta.T_b_c, "meta.T_b_c")
    imu = imu_to_base(rec.imu, T_b_imu)
    if len(imu.t_ns) < 2:
        raise SmootherError("the IMU stream needs at least 2 samples")
    calib = None if track is None else track.calibration
    noise, source = imu_noise(cfg.sensors.imu, calib)
    params = preintegration_params(noise, rec.meta.gravity, cfg.imu.integration_sigma)
    at_imu = None if track is None else track.at(imu.t_ns)
    contact = at_imu.contact if cfg.keyframes_at_contact and at_imu is not None else None
    frac = cfg.keyframe_min_spacing
    kf = select_keyframes(imu.t_ns, cfg.keyframe_period, contact, cfg.imu.gap_s, frac)
    min_ns = frac * round(cfg.keyframe_period * 1e9)
    bridged = dict(gap_spans(imu.t_ns, cfg.imu.gap_s, min_ns))
    at_kf = None if at_imu is None else at_imu.rows(kf)
    fill = imu_fill(imu, cfg.imu.missing_acc_std, cfg.imu.missing_gyro_std)
    white = None
    if cfg.imu.motion_noise:
        white = motion_densities(imu, kf, noise["acc_noise_density"], noise["gyro_noise_density"])
    return _Inputs(
        cfg,
        imu,
        noise,
        params,
        kf,
        imu.t_ns[kf],
        bridged,
        fill,
        T_b_c,
        track,
        at_imu,
        at_kf,
        calib,
        source,
        white,
    )


def _prior_state(
    rec: Recording, inp: _Inputs, source: str, warnings: list[str]
) -> tuple[gtsam.NavState, F64]:
    """Mean of the first keyframe's state and gyro bias (3,) rad/s."""
    front = inp.at_imu
    if source == "frontend" and front is not None and front.R_wb is not None:
        assert front.p_w is not None and front.v_w is not None  # all three or none
        gb = np.zeros(3) if front.gyro_bias is None else np.asarray(front.gyro_bias[0], float)
        return _nav(front.R_wb[0], front.p_w[0], front.v_w[0]), gb
    if source == "groundtruth":
        t0 = inp.imu.t_ns[:1]
        gt = rec.groundtruth
        if gt is None or len(gt) < 2:
            raise SmootherError("backend.prior.source=groundtruth but the recording has none")
        g = gt.interpolate(np.clip(t0, gt.t_ns[0], gt.t_ns[-1]))
        if g.velocity is not None:
            vel = g.velocity[0]
        else:
            j = int(np.searchsorted(gt.t_ns, t0[0]))
            j = min(max(j, 1), len(gt) - 1)
            vel = (gt.position[j] - gt.position[j - 1]) / ((gt.t_ns[j] - gt.t_ns[j - 1]) * 1e-9)
        return _nav(quat_to_rot(g.quat[0]), g.position[0], vel), np.zeros(3)
    if source == "frontend":
        warnings.append("no front-end result: prior from gravity (rest at the origin, yaw 0)")
    R = level_attitude(inp.imu.t_ns, inp.imu.acc, GRAVITY_PRIOR_WINDOW_S)
    return _nav(R, np.zeros(3), np.zeros(3)), np.zeros(3)


def _prior(rec: Recording, inp: _Inputs, warnings: list[str]) -> _Prior:
    """The prior's mean, with the gyro bias of the calibration's rest when configured and the
    front end found a rest (else the source's bias and ``gyro_bias_sigma``, with a warning)."""
    p = inp.cfg.prior
    nav, gb = _prior_state(rec, inp, p.source, warnings)
    sigma = p.gyro_bias_sigma
    n = inp.noise
    if inp.noise_source == NO_NOISE:
        warnings.append(
            "the calibration rest shows no IMU noise (a noise-free log?): IMU white noise from "
            f"sensors.imu (acc {n['acc_noise_density']:g} m/s²/√Hz, gyro "
            f"{n['gyro_noise_density']:g} rad/s/√Hz)"
        )
    if inp.calib is None:
        warnings.append(
            "no rest calibrated by the front end: IMU white noise from sensors.imu "
            f"(acc {n['acc_noise_density']:g} m/s²/√Hz, gyro {n['gyro_noise_density']:g} "
            f"rad/s/√Hz) and gyro bias prior sigma {sigma:g} rad/s "
            "(backend.prior.gyro_bias_sigma); heading drifts more without a camera"
        )
    elif p.gyro_bias_from_rest:
        rest = rest_gyro_bias(inp.calib, inp.noise["gyro_noise_density"], p.rest_sigma_floor)
        gb, sigma = rest.bias, min(rest.sigma, sigma)
        return _Prior(nav, gtsam.imuBias.ConstantBias(np.zeros(3), gb), sigma, True)
    return _Prior(nav, gtsam.imuBias.ConstantBias(np.zeros(3), gb), sigma)


def smoother_settings(inp: _Inputs, prior: _Prior) -> dict[str, Any]:
    """What the graph used, as plain numbers: the IMU noise densities and where they come from
    (``calibration``: the front end's rest, ``sensors``: the config), and the gyro-bias prior.
    The leg factors' noise is the track's leg covariance (calibrated joint noise in it)."""
    n = inp.noise
    gb = prior.bias.gyroscope()
    return {
        "imu_noise_source": inp.noise_source,
        "acc_noise_density_m_s2_rthz": float(f"{n['acc_noise_density']:.6g}"),
        "gyro_noise_density_rad_s_rthz": float(f"{n['gyro_noise_density']:.6g}"),
        "acc_bias_rw_m_s3_rthz": float(f"{n['acc_bias_rw']:.6g}"),
        "gyro_bias_rw_rad_s2_rthz": float(f"{n['gyro_bias_rw']:.6g}"),
        "gyro_bias_prior_rad_s": [round(float(v), 9) for v in gb],
        "gyro_bias_prior_sigma_rad_s": float(f"{prior.gyro_bias_sigma:.6g}"),
        "gyro_bias_prior_from": "calibration rest" if prior.from_rest else "prior source",
    }


def _prior_factors(
    g: gtsam.NonlinearFactorGraph, prior: _Prior, cfg: BackendConfig, which: tuple[str, ...]
) -> None:
    """The first keyframe's pose, velocity and bias priors (those named in ``which``)."""
    p, nav = cfg.prior, prior.nav
    if "pose" in which:
        sig = np.array([p.rot_sigma] * 3 + [p.pos_sigma] * 3)
        g.push_back(gtsam.PriorFactorPose3(X(0), nav.pose(), gtsam.noiseModel.Diagonal.Sigmas(sig)))
    if "velocity" in which:
        g.push_back(
            gtsam.PriorFactorVector(
                V(0), nav.velocity(), gtsam.noiseModel.Isotropic.Sigma(3, p.vel_sigma)
            )
        )
    if "bias" in which:
        sig = np.array([p.acc_bias_sigma] * 3 + [prior.gyro_bias_sigma] * 3)
        g.push_back(
            gtsam.PriorFactorConstantBias(B(0), prior.bias, gtsam.noiseModel.Diagonal.Sigmas(sig))
        )


def _motion(
    g: gtsam.NonlinearFactorGraph,
    inp: _Inputs,
    k: int,
    prev: gtsam.NavState,
    bias: gtsam.imuBias.ConstantBias,
    warnings: list[str],
) -> tuple[gtsam.NavState, gtsam.PreintegratedCombinedMeasurements | None]:
    """Keyframe k−1 -> k: the IMU factor, or weak bridge factors across an IMU gap. Returns the
    predicted state of keyframe k and the preintegration (None across a gap)."""
    kf, kf_t = inp.kf, inp.kf_t
    i0, i1 = int(kf[k - 1]), int(kf[k])
    if inp.bridged.get(i0) == i1:
        dt = float(kf_t[k] - kf_t[k - 1]) * 1e-9
        legs_gap = leg_motion(inp.track, int(kf_t[k - 1]), int(kf_t[k]))
        R = None if inp.at_kf is None else inp.at_kf.R_wb
        turn = None if R is None else front_turn(R[k - 1], R[k])
        warnings.append(
            f"IMU gap {dt:.3f} s between t={float(kf_t[k - 1] - kf_t[0]) * 1e-9:.3f} s "
            f"and t={float(kf_t[k] - kf_t[0]) * 1e-9:.3f} s (keys x{k - 1}, x{k}): "
            "bridged with weak priors on "
            + ("the legs' displacement" if legs_gap is not None else "constant velocity")
        )
        return bridge_gap(g, k, prev, dt, inp.noise, legs_gap, turn), None
    white = None if inp.white is None else (float(inp.white[k - 1, 0]), float(inp.white[k - 1, 1]))
    pim = preintegrate_filled(inp.params, inp.imu, i0, i1, bias, inp.fill, white)
    g.push_back(gtsam.CombinedImuFactor(X(k - 1), V(k - 1), X(k), V(k), B(k - 1), B(k), pim))
    return pim.predict(prev, bias), pim


def _front_initial(
    inp: _Inputs, k: int, nav: gtsam.NavState, bias: gtsam.imuBias.ConstantBias
) -> tuple[gtsam.NavState, gtsam.imuBias.ConstantBias]:
    """Keyframe k's initial state: the front end's (initial_values="frontend"), else ``nav``."""
    front = inp.at_kf
    if inp.cfg.initial_values != "frontend" or front is None or front.R_wb is None:
        return nav, bias
    assert front.p_w is not None and front.v_w is not None  # all three or none
    nav = _nav(front.R_wb[k], front.p_w[k], front.v_w[k])
    if front.gyro_bias is not None:
        bias = gtsam.imuBias.ConstantBias(np.zeros(3), np.asarray(front.gyro_bias[k], float))
    return nav, bias


def _legs(
    rec: Recording, inp: _Inputs, velocity: bool, warnings: list[str]
) -> LegMeasurements | None:
    """Leg velocity per keyframe (None: legs off, ``velocity`` False or no front end),
    transported with the IMU when the track has attitudes and ``leg.transport`` is on (never
    across an interval with IMU samples missing), without the samples inside joint gaps."""
    cfg = inp.cfg
    if not cfg.leg.enabled or not velocity or inp.track is None or inp.at_imu is None:
        return None
    track, n_gap = without_joint_gaps(inp.track, rec.joints.t_ns)
    if n_gap:
        warnings.append(f"{n_gap} leg sample(s) inside joint gaps left out of the leg factors")
    transport = None
    R_wb = inp.at_imu.R_wb
    if cfg.leg.transport and R_wb is not None:
        imu = inp.imu
        g = rec.meta.gravity
        transport = velocity_transport(imu.t_ns, imu.acc, R_wb, g, inp.fill.missing_s)
    window = cfg.leg.window_s
    if window is None and transport is None:
        # Untransported samples keep the gait's velocity changes: average only a few.
        window = UNTRANSPORTED_WINDOW_S
    calibrate = cfg.leg.r1 == "scatter" and transport is not None
    tau = cfg.leg.correlation_time_s
    return leg_velocity_at(track, inp.kf_t, window, cfg.leg.slip, transport, calibrate, tau)


def _leg_factor(
    g: gtsam.NonlinearFactorGraph,
    legs: LegMeasurements | None,
    k: int,
    cfg: BackendConfig,
    bias_key: int | None = None,
) -> int:
    """Keyframe k's leg-velocity factor, if it has one (through the leg-velocity bias
    ``bias_key`` when given); returns the CustomFactors added."""
    if legs is None or not np.isfinite(legs.v_b[k]).all():
        return 0
    c = cfg.leg
    nm = leg_velocity_noise(legs.cov_b[k], min_sigma=c.min_sigma, kernel=c.kernel, k=c.kernel_param)
    if bias_key is None:
        g.push_back(leg_velocity_factor(X(k), V(k), legs.v_b[k], nm))
    else:
        g.push_back(leg_velocity_bias_factor(X(k), V(k), bias_key, legs.v_b[k], nm))
    return 1


def _camera(rec: Recording, inp: _Inputs) -> CameraTerms | None:
    """The camera factors' source (None: camera off or no camera stream)."""
    c = inp.cfg.camera
    if c.mode == "off" or rec.camera is None or not len(rec.camera):
        return None
    lag_ns = round(inp.cfg.sensors.camera.latency_s * 1e9)  # stamp = instant + latency
    cams = camera_at(rec.camera, inp.kf_t + lag_ns, c.max_gap_s)
    return CameraTerms(cams, c, inp.cfg.sensors.camera, inp.T_b_c, inp.kf_t)


def _coverage(legs: LegMeasurements | None, cam: CameraTerms | None, K: int) -> list[str]:
    """Warnings for keyframes without a leg factor or a camera pose."""
    out: list[str] = []
    if legs is not None:
        n_no = int((~np.isfinite(legs.v_b).all(axis=1)).sum())
        if n_no:
            out.append(f"{n_no} of {K} keyframes have no stance leg (no leg factor)")
    if cam is not None and not cam.cams.valid.all():
        out.append(f"{int((~cam.cams.valid).sum())} of {K} keyframes have no camera pose")
    return out


def build_problem(
    rec: Recording,
    cfg: BackendConfig,
    track: FrontendTrack | None = None,
    priors: tuple[str, ...] = ("pose", "velocity", "bias"),
) -> Problem:
    """Keyframes, preintegrated IMU factors, leg and camera factors, priors and initial values.

    ``track`` is the front end's :class:`~muse_graph.track.FrontendTrack`: its contact and slip
    decisions, leg velocities, and (with ``initial_values="frontend"``) its states at the
    keyframes. The meta's transforms must be (4, 4) already (the robot resolved). ``priors``
    selects the first-keyframe priors (all three by default; fewer only to study rank
    deficiency).
    """
    warnings: list[str] = []
    inp = _inputs(rec, cfg, track)
    prior = _prior(rec, inp, warnings)
    if cfg.initial_values == "frontend" and (track is None or not track.has_state):
        warnings.append("no front-end result: initial values from pim.predict")
    feet = foothold_terms(cfg.leg, inp.at_imu, inp.kf, inp.kf_t)
    footless = feet is None and cfg.leg.enabled and cfg.leg.model != "velocity"
    if footless and track is not None:
        warnings.append(
            f"backend.leg.model={cfg.leg.model} but the track has no foot positions: "
            "leg-velocity factors only"
        )
    legs = _legs(rec, inp, cfg.leg.model != "foothold" or feet is None, warnings)
    note = fill_note(inp.imu, inp.fill, cfg.imu.gap_s)
    if note is not None:
        warnings.append(note)
    cam = _camera(rec, inp)
    steps: list[Step] = []
    nav = prior.nav
    for k in range(inp.kf.size):
        g = gtsam.NonlinearFactorGraph()
        pim = None
        if k == 0:
            _prior_factors(g, prior, cfg, priors)
        else:
            nav, pim = _motion(g, inp, k, nav, prior.bias, warnings)
        nav, bias = _front_initial(inp, k, nav, prior.bias)
        values = insert_state(gtsam.Values(), k, nav.pose(), nav.velocity(), bias)
        lb = None
        if legs is not None and uses_leg_bias(cfg.leg, cam is not None):
            dt = float(inp.kf_t[k] - inp.kf_t[max(k - 1, 0)]) * 1e-9
            lb = add_leg_bias(g, values, k, dt, cfg.leg)
        n_custom = _leg_factor(g, legs, k, cfg, lb)
        if cam is not None:
            cam.add(g, k, nav.pose())
        anchor = None if cam is None else cam.add_anchor(g, values, k, nav.pose())
        fk = [] if feet is None else feet.add(g, values, k, nav.pose())
        step = Step(k, int(inp.kf_t[k]), g, values, pim, n_custom + len(fk), anchor, fk, lb)
        steps.append(step)
    warnings.extend(_coverage(legs, cam, inp.kf.size))
    n_footless = sum(not s.footholds for s in steps)
    if feet is not None and legs is None and n_footless:
        warnings.append(
            f"{n_footless} of {inp.kf.size} keyframes have no stance leg (no foothold factor)"
        )
    r1_factor = None if legs is None else legs.r1_factor
    settings = smoother_settings(inp, prior)
    return Problem(
        inp.imu,
        inp.params,
        inp.kf,
        inp.kf_t,
        steps,
        warnings,
        inp.noise,
        r1_factor,
        settings,
        inp.fill,
    )


def predict_state(
    step: Step, state: gtsam.NavState, bias: gtsam.imuBias.ConstantBias
) -> gtsam.NavState:
    """Predict keyframe ``step.k`` from the previous keyframe's state with ``bias`` (used by the
    incremental solvers when ``initial_values="imu"``); across a gap: constant velocity."""
    if step.pim is None:
        return state
    return step.pim.predict(state, bias)


__all__ = ["Problem", "Step", "build_problem", "predict_state", "rot_to_quat"]
