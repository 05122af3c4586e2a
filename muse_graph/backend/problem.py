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
from gtsam.symbol_shorthand import B, O, V, X
from numpy.typing import NDArray

from factors import (
    camera_absolute_factor,
    camera_anchor_factor,
    camera_between_factor,
    leg_velocity_factor,
)
from factors.noise import leg_velocity_noise
from muse_graph.backend.errors import SmootherError
from muse_graph.backend.imu import (
    BaseImu,
    imu_noise,
    imu_to_base,
    preintegrate,
    preintegration_params,
)
from muse_graph.backend.keyframes import imu_gaps, select_keyframes
from muse_graph.backend.measurements import (
    CameraMeasurements,
    LegOdometry,
    camera_at,
    leg_velocity_at,
    nearest_index,
    velocity_transport,
)
from muse_graph.backend.rest import rest_gyro_bias
from muse_graph.config import BackendConfig
from muse_graph.geometry import level_attitude, quat_to_rot, rot_to_quat
from muse_graph.recording import Recording

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]

GRAVITY_PRIOR_WINDOW_S = 0.1  # s of specific force that level the gravity prior (at rest)
UNTRANSPORTED_WINDOW_S = 0.02  # leg averaging window without IMU transport (5 samples at 250 Hz)


@dataclass(eq=False)
class Step:
    """What keyframe k adds: ``factors`` and the initial ``values`` of X(k), V(k), B(k) (and of
    a new camera anchor). ``pim`` preintegrates keyframe k−1 -> k (None at k = 0 and across an
    IMU gap); ``anchor``: the key of the camera anchor keyframe k's camera factor uses, or None."""

    k: int
    t_ns: int
    factors: gtsam.NonlinearFactorGraph
    values: gtsam.Values
    pim: gtsam.PreintegratedCombinedMeasurements | None = None
    n_custom: int = 0
    anchor: int | None = None


@dataclass(eq=False)
class Problem:
    """A smoothing problem built from one Recording (and optionally the front end's outputs).

    kf_idx: (K,) IMU sample index of each keyframe; kf_t_ns: (K,) their times, ns.
    t0_ns: time origin of the float-second timestamps given to the fixed-lag smoother.
    noise: the IMU noise densities used. leg_r1_factor: (3, 3) calibration applied to the front
    end's leg R1 (identity: none; None: no leg factors).
    """

    imu: BaseImu
    params: gtsam.PreintegrationCombinedParams
    kf_idx: NDArray[np.intp]
    kf_t_ns: I64
    steps: list[Step]
    warnings: list[str] = field(default_factory=list)
    noise: dict[str, float] = field(default_factory=dict)
    leg_r1_factor: F64 | None = None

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

    def describe_key(self, key: int) -> str:
        """'x4 (keyframe 4 at t=0.400 s)' for a GTSAM key."""
        sym = gtsam.Symbol(key)
        k = int(sym.index())
        if chr(sym.chr()) == "o":
            return f"{sym.string()} (camera anchor {k})"
        if 0 <= k < self.kf_t_ns.size:
            return f"{sym.string()} (keyframe {k} at t={self.time_s(k):.3f} s)"
        return sym.string()


def _resolve(T: Any, robot: Any, what: str) -> F64:
    if isinstance(T, str):
        if robot is None:
            raise SmootherError(
                f"{what} names URDF frame {T!r}; pass the robot model to resolve it"
            )
        return np.asarray(robot.resolve_transform(T), dtype=float)
    return np.asarray(T, dtype=float).reshape(4, 4)


def _nav(R: F64, p: F64, v: F64) -> gtsam.NavState:
    return gtsam.NavState(gtsam.Rot3(R), np.asarray(p, float), np.asarray(v, float))


def _prior_state(
    rec: Recording, front: Any, imu: BaseImu, source: str, warnings: list[str]
) -> tuple[gtsam.NavState, F64]:
    """Mean of the first keyframe's state and gyro bias (3,) rad/s."""
    t0 = imu.t_ns[:1]
    if source == "frontend" and hasattr(front, "quat"):
        i = int(nearest_index(front.t_ns, t0)[0])
        gb = np.asarray(getattr(front, "gyro_bias", np.zeros((i + 1, 3)))[i], float)
        R = quat_to_rot(front.quat[i])
        return _nav(R, front.position[i], front.velocity[i]), gb
    if source == "groundtruth":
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
    R = level_attitude(imu.t_ns, imu.acc, GRAVITY_PRIOR_WINDOW_S)
    return _nav(R, np.zeros(3), np.zeros(3)), np.zeros(3)


def _values(k: int, nav: gtsam.NavState, bias: gtsam.imuBias.ConstantBias) -> gtsam.Values:
    v = gtsam.Values()
    v.insert(X(k), nav.pose())
    v.insert(V(k), nav.velocity())
    v.insert(B(k), bias)
    return v


def build_problem(
    rec: Recording,
    cfg: BackendConfig,
    front: LegOdometry | None = None,
    robot: Any = None,
    priors: tuple[str, ...] = ("pose", "velocity", "bias"),
) -> Problem:
    """Keyframes, preintegrated IMU factors, leg and camera factors, priors and initial values.

    ``front`` is the front end's result (``FilterResult``): its contact and slip decisions, leg
    velocities, and (with ``initial_values="frontend"``) its states at the keyframes. ``robot``
    resolves transforms given as URDF frame names. ``priors`` selects the first-keyframe priors
    (all three by default; fewer only to study rank deficiency).
    """
    warnings: list[str] = []
    T_b_imu = _resolve(rec.meta.T_b_imu, robot, "meta.T_b_imu")
    T_b_c = _resolve(rec.meta.T_b_c, robot, "meta.T_b_c")
    imu = imu_to_base(rec.imu, T_b_imu)
    if len(imu.t_ns) < 2:
        raise SmootherError("the IMU stream needs at least 2 samples")
    noise = imu_noise(cfg.imu, rec.meta.extra)
    params = preintegration_params(noise, rec.meta.gravity, cfg.imu.integration_sigma)

    contact = None
    if cfg.keyframes_at_contact and front is not None:
        contact = np.asarray(front.contact)[nearest_index(front.t_ns, imu.t_ns)]
    kf = select_keyframes(imu.t_ns, cfg.keyframe_period, contact, gap_s=cfg.imu.gap_s)
    kf_t = imu.t_ns[kf]
    gap_starts = set(imu_gaps(imu.t_ns, cfg.imu.gap_s).tolist())
    K = kf.size

    prior_nav, prior_gb = _prior_state(rec, front, imu, cfg.prior.source, warnings)
    gyro_bias_sigma = cfg.prior.gyro_bias_sigma
    if cfg.prior.gyro_bias_from_rest:
        p = cfg.prior
        rest = rest_gyro_bias(
            imu,
            noise["gyro_noise_density"],
            p.rest_sigma_floor,
            p.rest_min_s,
            p.rest_gyro_max,
            p.rest_acc_tol,
            rec.meta.gravity,
        )
        if rest is not None:
            prior_gb, gyro_bias_sigma = rest.bias, min(rest.sigma, gyro_bias_sigma)
        else:
            warnings.append(
                f"the log does not start with {p.rest_min_s:g} s at rest: gyro bias prior "
                f"sigma {gyro_bias_sigma:g} rad/s (backend.prior.gyro_bias_sigma); heading "
                "drifts more without a camera"
            )
    prior_bias = gtsam.imuBias.ConstantBias(np.zeros(3), prior_gb)

    use_front_init = cfg.initial_values == "frontend" and hasattr(front, "quat")
    if cfg.initial_values == "frontend" and not use_front_init:
        warnings.append("no front-end result: initial values from pim.predict")
    if use_front_init:
        assert front is not None
        fi = nearest_index(front.t_ns, kf_t)
        f_gb = getattr(front, "gyro_bias", None)

    legs = None
    if cfg.leg.enabled and front is not None:
        transport = None
        if cfg.leg.transport and hasattr(front, "quat"):
            R_wb = quat_to_rot(np.asarray(front.quat)[nearest_index(front.t_ns, imu.t_ns)])
            transport = velocity_transport(imu.t_ns, imu.acc, R_wb, rec.meta.gravity, cfg.imu.gap_s)
        window = cfg.leg.window_s
        if window is None and transport is None:
            # Untransported samples keep the gait's velocity changes: average only a few.
            window = UNTRANSPORTED_WINDOW_S
        calibrate = cfg.leg.r1 == "scatter" and transport is not None
        legs = leg_velocity_at(front, kf_t, window, cfg.leg.slip, transport, calibrate)
    cams = None
    if cfg.camera.mode != "off" and rec.camera is not None and len(rec.camera):
        cams = camera_at(rec.camera, kf_t, cfg.camera.max_gap_s)
    cam_cov = np.diag([cfg.camera.rot_sigma**2] * 3 + [cfg.camera.pos_sigma**2] * 3)
    T_w_o: F64 | None = None
    anchors = _Anchors(kf_t)

    steps: list[Step] = []
    navs: list[gtsam.NavState] = []
    for k in range(K):
        g = gtsam.NonlinearFactorGraph()
        n_custom = 0
        pim = None
        if k == 0:
            nav = prior_nav
            bias = prior_bias
            p = cfg.prior
            if "pose" in priors:
                sig = np.array([p.rot_sigma] * 3 + [p.pos_sigma] * 3)
                g.push_back(
                    gtsam.PriorFactorPose3(X(0), nav.pose(), gtsam.noiseModel.Diagonal.Sigmas(sig))
                )
            if "velocity" in priors:
                g.push_back(
                    gtsam.PriorFactorVector(
                        V(0), nav.velocity(), gtsam.noiseModel.Isotropic.Sigma(3, p.vel_sigma)
                    )
                )
            if "bias" in priors:
                sig = np.array([p.acc_bias_sigma] * 3 + [gyro_bias_sigma] * 3)
                g.push_back(
                    gtsam.PriorFactorConstantBias(B(0), bias, gtsam.noiseModel.Diagonal.Sigmas(sig))
                )
        else:
            i0, i1 = int(kf[k - 1]), int(kf[k])
            prev = navs[-1]
            bias = prior_bias
            if i0 in gap_starts and i1 == i0 + 1:
                dt = float(kf_t[k] - kf_t[k - 1]) * 1e-9
                legs_gap = _leg_motion(front, int(kf_t[k - 1]), int(kf_t[k]))
                turn = _front_turn(front, kf_t[k - 1 : k + 1])
                nav = _bridge(g, k, prev, dt, noise, legs_gap, turn)
                warnings.append(
                    f"IMU gap {dt:.3f} s between t={float(kf_t[k - 1] - kf_t[0]) * 1e-9:.3f} s "
                    f"and t={float(kf_t[k] - kf_t[0]) * 1e-9:.3f} s (keys x{k - 1}, x{k}): "
                    "bridged with weak priors on "
                    + ("the legs' displacement" if legs_gap is not None else "constant velocity")
                )
            else:
                pim = preintegrate(params, imu, i0, i1, prior_bias)
                g.push_back(
                    gtsam.CombinedImuFactor(X(k - 1), V(k - 1), X(k), V(k), B(k - 1), B(k), pim)
                )
                nav = pim.predict(prev, prior_bias)
        if use_front_init:
            i = int(fi[k])
            nav = _nav(quat_to_rot(front.quat[i]), front.position[i], front.velocity[i])  # type: ignore[union-attr]
            if f_gb is not None:
                bias = gtsam.imuBias.ConstantBias(np.zeros(3), np.asarray(f_gb[i], float))
        navs.append(nav)

        if legs is not None and np.isfinite(legs.v_b[k]).all():
            nm = leg_velocity_noise(
                legs.cov_b[k],
                min_sigma=cfg.leg.min_sigma,
                kernel=cfg.leg.kernel,
                k=cfg.leg.kernel_param,
            )
            g.push_back(leg_velocity_factor(X(k), V(k), legs.v_b[k], nm))
            n_custom += 1
        if cams is not None and cams.valid[k]:
            kern, kp = cfg.camera.kernel, cfg.camera.kernel_param
            if cfg.camera.mode == "between" and k > 0 and cams.valid[k - 1]:
                g.push_back(
                    camera_between_factor(
                        X(k - 1), X(k), cams.T_oc[k - 1], cams.T_oc[k], T_b_c, cam_cov, kern, kp
                    )
                )
            elif cfg.camera.mode == "absolute":
                if T_w_o is None:
                    T_w_o = nav.pose().matrix() @ T_b_c @ np.linalg.inv(cams.T_oc[k])
                cov = _pose_cov(cams, k, cam_cov, cfg.camera.use_pose_var)
                g.push_back(camera_absolute_factor(X(k), T_w_o, cams.T_oc[k], T_b_c, cov, kern, kp))
        values = _values(k, nav, bias)
        anchor = None
        if cams is not None and cams.valid[k] and cfg.camera.mode == "anchor":
            anchor = anchors.add(g, values, k, nav.pose(), cams, cfg, T_b_c, cam_cov)
        steps.append(Step(k, int(kf_t[k]), g, values, pim, n_custom, anchor))

    if legs is not None:
        n_no = int((~np.isfinite(legs.v_b).all(axis=1)).sum())
        if n_no:
            warnings.append(f"{n_no} of {K} keyframes have no stance leg (no leg factor)")
    if cams is not None and not cams.valid.all():
        warnings.append(f"{int((~cams.valid).sum())} of {K} keyframes have no camera pose")
    r1_factor = None if legs is None else legs.r1_factor
    return Problem(imu, params, kf, kf_t, steps, warnings, noise, r1_factor)


def _pose_cov(cams: CameraMeasurements, k: int, default: F64, use_pose_var: bool) -> F64:
    """Camera pose covariance (6, 6) [rot, trans] at keyframe k: the camera's own variances when
    wanted and valid, else ``default``."""
    if use_pose_var and cams.pose_var is not None:
        pv = cams.pose_var[k]
        if np.isfinite(pv).all() and (pv > 0).all():
            return np.diag(np.concatenate([pv[3:], pv[:3]]))
    return default


class _Anchors:
    """Anchor variables O(j) (Pose3, the camera's odometry frame in the world) of anchor mode:
    one per ``anchor_period_s`` segment that has a camera pose, linked to the previous one by a
    random walk of ``drift_rot_sigma``, ``drift_pos_sigma`` · √Δt (Δt between segment starts)."""

    def __init__(self, kf_t: I64) -> None:
        self.kf_t = kf_t
        self.last: int | None = None  # segment index of the latest anchor

    def add(
        self,
        g: gtsam.NonlinearFactorGraph,
        values: gtsam.Values,
        k: int,
        pose: gtsam.Pose3,
        cams: CameraMeasurements,
        cfg: BackendConfig,
        T_b_c: F64,
        cam_cov: F64,
    ) -> int:
        """Add keyframe k's camera factor (and a new anchor when k starts a segment) to ``g``
        and ``values``; returns the anchor's key."""
        c = cfg.camera
        seg = int((self.kf_t[k] - self.kf_t[0]) // round(c.anchor_period_s * 1e9))
        if seg != self.last:
            values.insert(O(seg), gtsam.Pose3(pose.matrix() @ T_b_c @ np.linalg.inv(cams.T_oc[k])))
            if self.last is not None:
                dt = (seg - self.last) * c.anchor_period_s
                sig = np.sqrt(dt) * np.array([c.drift_rot_sigma] * 3 + [c.drift_pos_sigma] * 3)
                g.push_back(
                    gtsam.BetweenFactorPose3(
                        O(self.last), O(seg), gtsam.Pose3(), gtsam.noiseModel.Diagonal.Sigmas(sig)
                    )
                )
            self.last = seg
        cov = _pose_cov(cams, k, cam_cov, c.use_pose_var)
        g.push_back(
            camera_anchor_factor(O(seg), X(k), cams.T_oc[k], T_b_c, cov, c.kernel, c.kernel_param)
        )
        return int(O(seg))


def _bridge(
    g: gtsam.NonlinearFactorGraph,
    k: int,
    prev: gtsam.NavState,
    dt: float,
    noise: dict[str, float],
    leg_motion: F64 | None = None,
    front_rotation: gtsam.Rot3 | None = None,
) -> gtsam.NavState:
    """Weak factors across an IMU gap of dt seconds: the bias random walk over dt; for the
    rotation ``front_rotation`` (the front end's turn through the gap) with 0.02 + 0.1·dt rad,
    else none with 0.5 rad; for the translation either constant velocity (1 m/s² of
    unmodelled acceleration) or ``leg_motion`` (3,), the displacement in the previous
    keyframe's base frame that the legs measured through the gap, with 1 mm + 3 mm/s (the
    legs' displacement over a 1-s gap of a simulated trot is within 1.5 mm)."""
    v = prev.velocity()
    if leg_motion is None:
        Z = gtsam.Pose3(gtsam.Rot3(), prev.pose().rotation().unrotate(v * dt))
        sig_t = 0.1 + 0.5 * dt * dt + 0.5 * dt
    else:
        Z = gtsam.Pose3(gtsam.Rot3(), np.asarray(leg_motion, dtype=float))
        sig_t = 0.001 + 0.003 * dt
    sig_r = 0.5
    if front_rotation is not None:
        # The front end turns through the gap on the camera's rate, or holds its attitude.
        Z = gtsam.Pose3(front_rotation, Z.translation())
        sig_r = 0.02 + 0.1 * dt
    sig_pose = np.array([sig_r] * 3 + [sig_t] * 3)
    g.push_back(
        gtsam.BetweenFactorPose3(X(k - 1), X(k), Z, gtsam.noiseModel.Diagonal.Sigmas(sig_pose))
    )
    g.push_back(
        gtsam.BetweenFactorVector(
            V(k - 1), V(k), np.zeros(3), gtsam.noiseModel.Isotropic.Sigma(3, 0.1 + 1.0 * dt)
        )
    )
    sb = np.array([noise["acc_bias_rw"]] * 3 + [noise["gyro_bias_rw"]] * 3) * np.sqrt(dt)
    g.push_back(
        gtsam.BetweenFactorConstantBias(
            B(k - 1),
            B(k),
            gtsam.imuBias.ConstantBias(),
            gtsam.noiseModel.Diagonal.Sigmas(sb + 1e-6),
        )
    )
    pose = prev.pose().compose(Z)
    return gtsam.NavState(pose.rotation(), pose.translation(), v)


def _front_turn(front: Any, t_ns: I64) -> gtsam.Rot3 | None:
    """The front end's rotation from t_ns[0] to t_ns[1] (base at t0 to base at t1), if any."""
    if front is None or not hasattr(front, "quat"):
        return None
    a, b = nearest_index(front.t_ns, t_ns)
    R = quat_to_rot(np.asarray(front.quat)[[a, b]])
    return gtsam.Rot3(R[0].T @ R[1])


def _leg_motion(front: Any, t0: int, t1: int) -> F64 | None:
    """Displacement (3,) m from t0 to t1 (ns) in the base frame at t0, integrated from the front
    end's fused leg velocity and attitude; None where the legs do not cover the span."""
    if front is None or not hasattr(front, "quat"):
        return None
    i = np.flatnonzero((front.t_ns >= t0) & (front.t_ns <= t1))
    if i.size < 2:
        return None
    v_b = np.asarray(front.leg_velocity_b)[i]
    if not np.isfinite(v_b).all():
        return None
    R = quat_to_rot(np.asarray(front.quat)[i])
    v_0 = np.einsum("ij,njk,nk->ni", R[0].T, R, v_b)  # in the base frame at t0
    dt = np.diff(front.t_ns[i]) * 1e-9
    return np.asarray((0.5 * (v_0[1:] + v_0[:-1]) * dt[:, None]).sum(axis=0))


def predict_state(
    step: Step, state: gtsam.NavState, bias: gtsam.imuBias.ConstantBias
) -> gtsam.NavState:
    """Predict keyframe ``step.k`` from the previous keyframe's state with ``bias`` (used by the
    incremental solvers when ``initial_values="imu"``); across a gap: constant velocity."""
    if step.pim is None:
        return state
    return step.pim.predict(state, bias)


__all__ = ["Problem", "Step", "build_problem", "predict_state", "rot_to_quat"]
