"""FilterPipeline: precompute everything that does not depend on the filter state, then run the
compiled kernel at the IMU rate and package a :class:`FilterResult`.

Streams at other rates are associated by timestamp: joints and foot forces are interpolated
linearly onto the IMU stamps (contact flags take the previous sample), and each camera sample
is applied at the first IMU stamp at or after it, extrapolated to that stamp with its own twist.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from muse_graph.config import FrontendConfig
from muse_graph.errors import RecordingError
from muse_graph.frontend import kernel as K
from muse_graph.frontend.contact import hysteresis, resolve_mode
from muse_graph.frontend.leg_odometry import (
    finite_difference_velocity,
    leg_covariances,
    leg_velocities,
)
from muse_graph.frontend.result import FilterResult
from muse_graph.frontend.slip import friction_cone_violation
from muse_graph.geometry import level_attitude, quat_normalize, quat_to_rot, rotvec_to_rot
from muse_graph.recording import CameraStream, Recording
from muse_graph.robot import RobotModel

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]
BoolA = NDArray[np.bool_]

CAMERA_OFF_WARNING = "yaw is gyro-only (camera off)"


def interp_columns(t_src: I64, x: F64, t_dst: I64) -> F64:
    """Linear interpolation of x (M, ...) sampled at t_src onto t_dst (N,), held at the ends."""
    xs = np.asarray(x, dtype=float)
    flat = xs.reshape(xs.shape[0], -1)
    ts = (t_src - t_dst[0]).astype(np.float64)
    td = (t_dst - t_dst[0]).astype(np.float64)
    out = np.empty((td.size, flat.shape[1]))
    for c in range(flat.shape[1]):
        out[:, c] = np.interp(td, ts, flat[:, c])
    return out.reshape(td.size, *xs.shape[1:])


def previous_sample(t_src: I64, t_dst: I64) -> NDArray[np.intp]:
    """Index (N,) of the latest t_src at or before each t_dst (0 before the first sample)."""
    return np.maximum(np.searchsorted(t_src, t_dst, side="right") - 1, 0)


def covered_by(t_src: I64, t_dst: I64, max_gap_ns: int) -> BoolA:
    """(N,) True where t_dst lies on a sample of t_src (M,) or between two samples at most
    ``max_gap_ns`` apart; False before, after and inside longer gaps of the source stream."""
    m = t_src.size
    if m == 0:
        return np.zeros(t_dst.size, bool)
    j = np.searchsorted(t_src, t_dst, side="right")  # t_src[j-1] <= t < t_src[j]
    jj = np.clip(j, 1, max(m - 1, 1))
    inside = (j >= 1) & (j < m) & (t_src[jj] - t_src[jj - 1] <= max_gap_ns)
    on_sample = (j >= 1) & (t_src[np.clip(j - 1, 0, m - 1)] == t_dst)
    return np.asarray(inside | on_sample)


def _runs(mask: BoolA) -> list[tuple[int, int]]:
    """[start, end) index pairs of the True runs of a (N,) mask."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True))


LEG_WARN_S = 0.5  # stretches without usable legs shorter than this are normal gait events


def leg_warnings(t: I64, contact: BoolA, slip: BoolA, cfg: FrontendConfig) -> list[str]:
    """Warnings about stretches without leg odometry (no stance leg for LEG_WARN_S or longer)
    and about time spent with only slipping stance legs (down-weighted by the slip gain).

    t: (N,) step stamps, ns; contact, slip: (N, L) bool.
    """
    out: list[str] = []
    ts = (t - t[0]) * 1e-9
    end = np.append(ts[1:], ts[-1])
    no_leg = np.asarray(~contact.any(axis=1))
    no_stance = [(a, b) for a, b in _runs(no_leg) if end[b - 1] - ts[a] >= LEG_WARN_S]
    if no_stance:
        spans = ", ".join(f"{ts[a]:.1f}–{end[b - 1]:.1f} s" for a, b in no_stance[:3])
        more = f" and {len(no_stance) - 3} more" if len(no_stance) > 3 else ""
        out.append(f"no stance leg {spans}{more}: no leg odometry there")
    if cfg.slip.enabled:
        only_slip = np.asarray(contact.any(axis=1) & ~(contact & ~slip).any(axis=1))
        runs = _runs(only_slip)
        total = float(sum(end[b - 1] - ts[a] for a, b in runs))
        if total >= LEG_WARN_S:
            a, b = max(runs, key=lambda r: end[r[1] - 1] - ts[r[0]])
            out.append(
                f"only slipping stance legs for {total:.1f} s in {len(runs)} stretch(es) (longest "
                f"{end[b - 1] - ts[a]:.2f} s at {ts[a]:.1f} s): leg odometry covariance "
                f"x{cfg.slip.slip_covariance_gain:g} there"
            )
    return out


@dataclass(frozen=True)
class _Camera:
    """Camera mapped to the base and associated with IMU steps (all (N, ...) at the IMU rate)."""

    ok: BoolA  # a camera sample maps to this step
    p: F64  # base position in o, extrapolated to the IMU stamp
    R: F64  # R_ob (N, 3, 3)
    v: F64  # base velocity in o
    mag_b: F64  # pseudo-magnetometer R_ob^T x_o in base
    mag_ok: BoolA  # the latest camera sample is recent enough to feed the observer
    gaps: list[tuple[float, float]]  # dropouts (start, end), s since the first IMU sample
    pos_drift_var: F64  # (N, 3) drift variance of the camera position per world axis, m²


def camera_path_length(t_ns: I64, speed: F64) -> F64:
    """Distances (M, C) m travelled since the first sample, trapezoidal ∫ speed dt of the
    speeds (M, C) m/s (from the twist, not from position differences, whose white noise
    would add up)."""
    dt = np.diff(t_ns).astype(np.float64) * 1e-9
    steps = 0.5 * (speed[1:] + speed[:-1]) * dt[:, None]
    return np.concatenate([np.zeros((1, speed.shape[1])), np.cumsum(steps, axis=0)])


def map_camera(
    cam: CameraStream,
    T_b_c: F64,
    t_imu: I64,
    timeout_s: float,
    gap_s: float,
    R_wb0: F64 | None = None,
    drift_per_m: float = 0.0,
    climb_drift_per_m: float = 0.0,
) -> _Camera:
    """Camera odometry (pose of c in o, twist of c in c) as base pose and velocity in o.

    T_b_c: (4, 4) camera in base. R_ob = R_oc R_cb, p_ob = p_oc + R_oc t_cb and
    v_ob = R_oc (v_c + ω_c × t_cb), with T_cb = T_b_c^{-1}. Each sample is extrapolated to the
    IMU stamp it is applied at (p + v Δt, R Exp(ω_b Δt)).

    Position drift (the camera's error model): std ``drift_per_m`` per metre walked
    horizontally since the anchor (the first sample used), on world x and y, and
    ``climb_drift_per_m`` per metre climbed or descended, on world z. Horizontal and vertical
    are taken in the world the kernel anchors to, R_wo ≈ R_wb0 R_ob(anchor)^T (R_wb0: (3, 3)
    initial attitude; identity when None).
    """
    R_bc = T_b_c[:3, :3]
    R_cb = R_bc.T
    t_cb = -R_cb @ T_b_c[:3, 3]
    R_oc = quat_to_rot(cam.quat)
    R_ob = R_oc @ R_cb
    p_ob = cam.position + R_oc @ t_cb
    v_ob = np.einsum("mij,mj->mi", R_oc, cam.lin_vel + np.cross(cam.ang_vel, t_cb))
    w_b = cam.ang_vel @ R_bc.T
    j = np.searchsorted(cam.t_ns, t_imu, side="right") - 1
    has = j >= 0
    jj = np.maximum(j, 0)
    age = (t_imu - cam.t_ns[jj]).astype(np.float64) * 1e-9
    prev = np.concatenate([[t_imu[0] - int(timeout_s * 1e9) - 1], t_imu[:-1]])
    ok = has & (cam.t_ns[jj] > prev)
    age = np.where(has, age, 0.0)
    R = R_ob[jj] @ rotvec_to_rot(w_b[jj] * age[:, None])
    p = p_ob[jj] + v_ob[jj] * age[:, None]
    mag_ok = has & (age <= timeout_s)
    mag_b = R[:, 0, :]  # R_ob^T x_o = first row of R_ob
    first = int(jj[np.argmax(ok)]) if ok.any() else 0
    R_wo = (np.eye(3) if R_wb0 is None else R_wb0) @ R_ob[first].T
    v_w = v_ob @ R_wo.T
    speed = np.stack([np.hypot(v_w[:, 0], v_w[:, 1]), np.abs(v_w[:, 2])], axis=1)
    path = camera_path_length(cam.t_ns, speed)
    s = np.maximum(path[jj] - path[first], 0.0) + speed[jj] * age[:, None]  # (N, 2)
    h_var = (drift_per_m * s[:, 0]) ** 2
    pos_drift_var = np.stack([h_var, h_var, (climb_drift_per_m * s[:, 1]) ** 2], axis=1)
    t0 = t_imu[0]
    inside = cam.t_ns[(cam.t_ns >= t0) & (cam.t_ns <= t_imu[-1])]
    edges = np.concatenate([[t0], inside, [t_imu[-1]]])
    big = np.flatnonzero(np.diff(edges) * 1e-9 > gap_s)
    gaps = [((edges[i] - t0) * 1e-9, (edges[i + 1] - t0) * 1e-9) for i in big]
    return _Camera(ok, p, R, v_ob[jj], mag_b, mag_ok, gaps, pos_drift_var)


class FilterPipeline:
    """The MUSE front end over a whole Recording: ``FilterPipeline(robot, config).run(rec)``.

    robot: the RobotModel whose legs (names and order) the result uses; config: the
    ``frontend`` section (defaults when None).
    """

    _compiled = False

    def __init__(self, robot: RobotModel, config: FrontendConfig | None = None) -> None:
        self.robot = robot
        self.config = config if config is not None else FrontendConfig()
        self.compile_s = 0.0

    # ----------------------------------------------------------------------------- compile
    @classmethod
    def warmup(cls) -> float:
        """Compile (or load from numba's cache) the kernel on a tiny input; returns seconds.

        Runs once per process; later calls return 0.
        """
        if cls._compiled:
            return 0.0
        t = time.perf_counter()
        n, n_legs = 3, 2
        z3 = np.zeros((n, 3))
        f = np.tile([0.0, 0.0, 9.81], (n, 1))
        args = _KernelInputs(
            dt=np.full(n, 0.004),
            imu_ok=np.ones(n, bool),
            q_att_extra=np.zeros(n),
            omega=z3,
            f_b=f,
            cam=_Camera(
                np.zeros(n, bool),
                z3,
                np.tile(np.eye(3), (n, 1, 1)),
                z3,
                np.tile([1.0, 0.0, 0.0], (n, 1)),
                np.zeros(n, bool),
                [],
                np.zeros((n, 3)),
            ),
            p_feet=np.zeros((n, n_legs, 3)),
            v_legs=np.zeros((n, n_legs, 3)),
            cov_legs=np.tile(np.eye(3), (n, n_legs, 1, 1)),
            contact=np.ones((n, n_legs), bool),
            cone=np.zeros((n, n_legs), bool),
            R0=np.eye(3),
        )
        _run_kernel(args, _params(FrontendConfig(), 9.81, True))
        cls._compiled = True
        return time.perf_counter() - t

    # ----------------------------------------------------------------------------- run
    def run(self, rec: Recording) -> FilterResult:
        """Filter a whole recording; returns the estimate at every IMU stamp."""
        self.compile_s = FilterPipeline.warmup()
        t_start = time.perf_counter()
        cfg = self.config
        robot = self.robot
        warnings: list[str] = []
        imu = rec.imu
        t_imu = imu.t_ns
        if len(imu) < 2:
            raise RecordingError("frontend: the IMU stream needs at least 2 samples")
        js = rec.joints
        if len(js) < 2:
            raise RecordingError("frontend: the joints stream needs at least 2 samples")

        # IMU into the base, with lever-arm terms when T_b_imu has a translation.
        T_b_imu = robot.resolve_transform(rec.meta.T_b_imu)
        R_bi, r = T_b_imu[:3, :3], T_b_imu[:3, 3]
        omega = imu.gyro @ R_bi.T
        f_b = imu.acc @ R_bi.T
        if np.linalg.norm(r) > 0:
            w_dot = finite_difference_velocity(t_imu, omega, cfg.leg_odometry.dq_cutoff_hz)
            f_b = f_b - np.cross(w_dot, r) - np.cross(omega, np.cross(omega, r))

        # Steps: the IMU stamps, plus the joint stamps inside IMU gaps (legs and camera carry on).
        use_camera = cfg.camera and rec.camera is not None and len(rec.camera) > 0
        t, imu_ok, omega, f_b, q_att_extra = _bridge_imu_gaps(
            t_imu, omega, f_b, js.t_ns, rec, robot, cfg, use_camera, warnings
        )
        dt = np.zeros(t.size)
        dt[1:] = np.diff(t).astype(np.float64) * 1e-9  # from timestamps, never a nominal rate

        # Joints at the step stamps, then kinematics of every sample at once.
        jmap = robot.joint_map(js.names)
        q_log = interp_columns(js.t_ns, js.q, t)
        src = cfg.leg_odometry.dq_source
        if src == "recording" and js.dq is None:
            raise RecordingError("leg_odometry.dq_source is 'recording' but the log has no dq")
        if js.dq is not None and src != "finite_difference":
            dq_log = interp_columns(js.t_ns, js.dq, t)
        else:
            dq_j = finite_difference_velocity(js.t_ns, js.q, cfg.leg_odometry.dq_cutoff_hz)
            dq_log = interp_columns(js.t_ns, dq_j, t)
        q_all = jmap.to_q(q_log)
        v_all = jmap.to_v(dq_log)
        p_feet, J = robot.leg_kinematics(q_all)
        legs = tuple(robot.legs)

        contact, force = self._contact(rec, legs, t, q_all, v_all, dt)
        feet = rec.feet
        if feet is not None and resolve_mode(cfg.contact.mode, feet, js) != "torque":
            # Where the feet stream has no samples, stance is unknown: no leg odometry there.
            covered = covered_by(feet.t_ns, t, round(cfg.contact.max_gap_s * 1e9))
            contact = contact & covered[:, None]
        cone = np.zeros_like(contact)
        if cfg.slip.enabled and cfg.slip.friction_cone:
            if force is None:
                warnings.append("friction-cone slip test skipped: no full foot forces")
            else:
                cone = friction_cone_violation(force, cfg.slip.mu) & contact

        lo = cfg.leg_odometry
        # Only each leg's own joints move its foot: keep those Jacobian columns (N, L, 3, n_l).
        cols = [list(robot.leg_v_indices(leg)) for leg in legs]
        if len({len(c) for c in cols}) == 1:
            J = np.stack([J[:, i][:, :, c] for i, c in enumerate(cols)], axis=1)
            v_all = np.stack([v_all[:, c] for c in cols], axis=1)
        else:
            v_all = np.repeat(v_all[:, None, :], len(legs), axis=1)
        v_legs = leg_velocities(p_feet, J, v_all, omega)
        cov_legs = leg_covariances(
            p_feet, J, lo.joint_velocity_std, lo.gyro_std, lo.velocity_std_floor
        )
        del J

        R0 = level_attitude(t, f_b, cfg.attitude.init_window_s)

        # Camera through T_b_c, or nothing.
        if use_camera:
            assert rec.camera is not None
            T_b_c = robot.resolve_transform(rec.meta.T_b_c)
            cam = map_camera(
                rec.camera,
                T_b_c,
                t,
                cfg.camera_timeout_s,
                cfg.camera_gap_warn_s,
                R0,
                cfg.fusion.camera_position_drift,
                cfg.fusion.camera_climb_drift,
            )
            for a, b in cam.gaps:
                warnings.append(f"camera dropout {a:.1f}–{b:.1f} s")
        else:
            n = t.size
            cam = _Camera(
                np.zeros(n, bool),
                np.zeros((n, 3)),
                np.tile(np.eye(3), (n, 1, 1)),
                np.zeros((n, 3)),
                np.tile([1.0, 0.0, 0.0], (n, 1)),
                np.zeros(n, bool),
                [],
                np.zeros((n, 3)),
            )
            warnings.append(CAMERA_OFF_WARNING)

        inputs = _KernelInputs(
            dt=dt,
            imu_ok=imu_ok,
            q_att_extra=q_att_extra,
            omega=omega,
            f_b=f_b,
            cam=cam,
            p_feet=p_feet,
            v_legs=v_legs,
            cov_legs=cov_legs,
            contact=contact,
            cone=cone,
            R0=R0,
        )
        out = _run_kernel(inputs, _params(cfg, rec.meta.gravity, use_camera))
        warnings.extend(leg_warnings(t, contact, out["slip"], cfg))
        runtime = time.perf_counter() - t_start
        return FilterResult(
            t_ns=t.copy(),
            position=out["p"],
            quat=quat_normalize(out["q"]),
            velocity=out["v"],
            gyro_bias=out["b"],
            cov_p=out["cov_p"],
            cov_v=out["cov_v"],
            cov_att=out["cov_att"],
            legs=legs,
            contact=contact,
            slip=out["slip"],
            leg_velocity_b=out["leg_v"],
            leg_velocity_cov_b=out["leg_cov"],
            step_time_s=out["step"],
            warnings=warnings,
            nlo_quat=out["nlo_q"],
            nlo_gyro_bias=out["nlo_b"],
            compile_s=self.compile_s,
            runtime_s=runtime,
        )

    def _contact(
        self, rec: Recording, legs: tuple[str, ...], t: I64, q_all: F64, v_all: F64, dt: F64
    ) -> tuple[BoolA, F64 | None]:
        """Stance flags (N, L) at the IMU stamps and the full foot forces (N, L, 3) if known."""
        cfg = self.config.contact
        feet = rec.feet
        mode = resolve_mode(cfg.mode, feet, rec.joints)
        if feet is not None:
            missing = [leg for leg in legs if leg not in feet.legs]
            if missing and mode != "torque":
                raise RecordingError(
                    f"feet stream lacks leg(s) {missing} of the robot; it has {list(feet.legs)}"
                )
        force: F64 | None = None
        if feet is not None and feet.force is not None and mode != "torque":
            order = [feet.legs.index(leg) for leg in legs]
            force = interp_columns(feet.t_ns, feet.force[:, order], t)
        if mode == "force_norm":
            assert force is not None
            return hysteresis(np.linalg.norm(force, axis=-1), cfg.f_enter, cfg.f_leave), force
        if mode == "normal_force":
            assert feet is not None
            order = [feet.legs.index(leg) for leg in legs]
            fz = interp_columns(feet.t_ns, feet.fz[:, order], t)
            return hysteresis(fz, cfg.f_enter, cfg.f_leave), force
        if mode == "recorded":
            assert feet is not None and feet.contact is not None
            order = [feet.legs.index(leg) for leg in legs]
            idx = previous_sample(feet.t_ns, t)
            return np.ascontiguousarray(feet.contact[idx][:, order]), force
        # torque mode: f = −(J^T)^+ (τ − τ_dyn), then the normal (base z) component.
        js = rec.joints
        assert js.tau is not None
        jmap = self.robot.joint_map(js.names)
        tau = jmap.to_v(interp_columns(js.t_ns, js.tau, t))
        v = a = None
        if cfg.torque_dynamics:
            v = v_all
            a = np.gradient(v_all, np.cumsum(dt), axis=0)
        f_est = self.robot.foot_forces_from_torque(q_all, v, a, tau)
        return hysteresis(f_est[..., 2], cfg.f_enter, cfg.f_leave), f_est


def _bridge_imu_gaps(
    t_imu: I64,
    omega: F64,
    f_b: F64,
    t_joints: I64,
    rec: Recording,
    robot: RobotModel,
    cfg: FrontendConfig,
    use_camera: bool,
    warnings: list[str],
) -> tuple[I64, BoolA, F64, F64, F64]:
    """Filter steps (M,) ns: the IMU stamps plus the joint stamps inside IMU gaps longer than
    ``cfg.imu_gap_s``, and per step: has-IMU flags (M,), omega and f_b (M, 3) in base, and the
    extra attitude process density (M,) rad²/s.

    On a gap step the angular rate is the camera's (ω_b = R_bc ω_c, as precise as a gyro) where a
    camera sample lies within ``camera_timeout_s``, else the gyro interpolated across the gap,
    whose error ``attitude.gap_gyro_std`` covers. f_b is interpolated but never used there.
    """
    n = t_imu.size
    d = np.diff(t_imu)
    gaps = np.flatnonzero(d > round(cfg.imu_gap_s * 1e9))
    if gaps.size == 0:
        return t_imu, np.ones(n, bool), omega, f_b, np.zeros(n)
    lo = np.searchsorted(t_joints, t_imu[gaps], side="right")
    hi = np.searchsorted(t_joints, t_imu[gaps + 1], side="left")
    fill = np.concatenate([t_joints[a:b] for a, b in zip(lo, hi, strict=True)])
    t = np.union1d(t_imu, fill).astype(np.int64)
    imu_ok = np.isin(t, t_imu)
    omega_t = interp_columns(t_imu, omega, t)
    f_t = interp_columns(t_imu, f_b, t)
    extra = np.zeros(t.size)
    virt = np.flatnonzero(~imu_ok)
    n_cam = 0
    if virt.size:
        from_cam = np.zeros(virt.size, bool)
        if use_camera:
            assert rec.camera is not None
            cam = rec.camera
            T_b_c = robot.resolve_transform(rec.meta.T_b_c)
            w_b = cam.ang_vel @ T_b_c[:3, :3].T
            j = np.clip(np.searchsorted(cam.t_ns, t[virt]), 1, max(len(cam) - 1, 1))
            near = np.minimum(np.abs(t[virt] - cam.t_ns[j - 1]), np.abs(cam.t_ns[j] - t[virt]))
            from_cam = near <= round(cfg.camera_timeout_s * 1e9)
            if len(cam) >= 2 and from_cam.any():
                omega_t[virt[from_cam]] = interp_columns(cam.t_ns, w_b, t[virt[from_cam]])
            else:
                from_cam[:] = False
        n_cam = int(from_cam.sum())
        extra[virt[~from_cam]] = cfg.attitude.gap_gyro_std**2
    t0 = t_imu[0]
    longest = int(np.argmax(d[gaps]))
    k = int(gaps[longest])
    warnings.append(
        f"IMU gaps: {gaps.size} longer than {cfg.imu_gap_s:g} s (longest {d[k] * 1e-9:.3f} s at "
        f"{(t_imu[k] - t0) * 1e-9:.3f} s), bridged on {virt.size} joint stamps without "
        f"accelerometer ({n_cam} with the camera's angular rate)"
    )
    return t, imu_ok, omega_t, f_t, extra


@dataclass(frozen=True)
class _KernelInputs:
    dt: F64
    imu_ok: BoolA
    q_att_extra: F64
    omega: F64
    f_b: F64
    cam: _Camera
    p_feet: F64
    v_legs: F64
    cov_legs: F64
    contact: BoolA
    cone: BoolA
    R0: F64


def _params(cfg: FrontendConfig, gravity: float, use_camera: bool) -> F64:
    a, fu, s = cfg.attitude, cfg.fusion, cfg.slip
    p = np.zeros(K.N_PARAMS)
    p[K.K_P], p[K.K_I], p[K.B_MAX] = a.k_p, a.k_i, a.bias_bound
    p[K.Q_ATT], p[K.Q_BIAS], p[K.P0_ATT], p[K.P0_BIAS] = a.q_att, a.q_bias, a.p0_att, a.p0_bias
    p[K.R_ACC], p[K.R_MAG_CAM], p[K.R_MAG_SELF] = a.r_acc, a.r_mag_camera, a.r_mag_self
    p[K.RESET_THR] = a.reset_threshold
    p[K.ACC_DENSITY] = fu.acc_noise_density
    p[K.CAM_VEL_VAR] = fu.camera_velocity_std**2
    p[K.CAM_POS_VAR] = fu.camera_position_std**2
    p[K.P0_POS], p[K.P0_VEL] = fu.p0_position, fu.p0_velocity
    p[K.SLIP_ON] = float(s.enabled)
    p[K.V_SLIP], p[K.N_DEBOUNCE], p[K.SLIP_GAIN] = s.v_slip, s.n_debounce, s.slip_covariance_gain
    p[K.V_SLIP_LEAVE] = s.v_slip_leave
    p[K.USE_CAM_VEL] = float(use_camera and fu.camera_velocity)
    p[K.USE_CAM_POS] = float(use_camera and fu.camera_position)
    p[K.GRAVITY] = gravity
    p[K.GAP_S], p[K.GAP_ACC_STD], p[K.GAP_GYRO_STD] = cfg.imu_gap_s, fu.gap_acc_std, a.gap_gyro_std
    p[K.AID_ON], p[K.AID_TIMEOUT] = float(a.acceleration_aided), a.aiding_timeout_s
    return p


def _c(x: NDArray[np.generic], dtype: type = np.float64) -> NDArray[np.generic]:
    return np.ascontiguousarray(x, dtype=dtype)


def _run_kernel(inp: _KernelInputs, params: F64) -> dict[str, Any]:
    """Allocate outputs and call the compiled loop (inputs cast to the compiled layout)."""
    n, n_legs = inp.contact.shape
    out: dict[str, Any] = {
        "p": np.zeros((n, 3)),
        "q": np.zeros((n, 4)),
        "v": np.zeros((n, 3)),
        "b": np.zeros((n, 3)),
        "cov_p": np.zeros((n, 3, 3)),
        "cov_v": np.zeros((n, 3, 3)),
        "cov_att": np.zeros((n, 3, 3)),
        "slip": np.zeros((n, n_legs), dtype=np.bool_),
        "leg_v": np.zeros((n, 3)),
        "leg_cov": np.zeros((n, 3, 3)),
        "step": np.zeros(n),
        "nlo_q": np.zeros((n, 4)),
        "nlo_b": np.zeros((n, 3)),
    }
    cam = inp.cam
    K.run_filter(
        _c(inp.dt), _c(inp.imu_ok, np.bool_), _c(inp.q_att_extra), _c(inp.omega), _c(inp.f_b),
        _c(cam.mag_b), _c(cam.mag_ok, np.bool_),
        _c(cam.ok, np.bool_), _c(cam.ok, np.bool_), _c(cam.p), _c(cam.R), _c(cam.v),
        _c(cam.pos_drift_var),
        _c(inp.p_feet), _c(inp.v_legs), _c(inp.cov_legs), _c(inp.contact, np.bool_),
        _c(inp.cone, np.bool_), _c(inp.R0), _c(params),
        *out.values(),
    )  # fmt: skip
    return out
