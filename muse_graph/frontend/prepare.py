"""Everything the filter kernel needs that does not depend on the filter state, per sensor.

The filter's steps are the IMU stamps plus the joint stamps inside IMU gaps; every other stream
is associated with them by timestamp: joints and foot forces are interpolated linearly (contact
flags take the previous sample), the camera as in :mod:`muse_graph.frontend.camera`.
:func:`prepare` runs the per-sensor steps in order and returns the kernel's inputs.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from muse_graph.config import FrontendConfig
from muse_graph.errors import RecordingError
from muse_graph.frontend.attitude import robust_initial_attitude
from muse_graph.frontend.calibration import (
    Calibration,
    calibrate,
    calibrated_contact,
    find_calibration_rest,
    select_dq,
    with_gate_model_std,
    with_imu_densities,
)
from muse_graph.frontend.camera import map_camera, no_camera
from muse_graph.frontend.contact import resolve_mode
from muse_graph.frontend.feet import foot_jacobian_products
from muse_graph.frontend.impact import scale_at, time_since_touchdown, touchdown_profile
from muse_graph.frontend.kernel import (
    AID_CONSTANT,
    AID_KF,
    AID_LEG_OBSERVER,
    CameraInputs,
    FilterParams,
    SensorInputs,
    contiguous,
    run_kernel,
)
from muse_graph.frontend.leg_odometry import (
    finite_difference_velocity,
    leg_covariances,
    leg_velocities,
)
from muse_graph.frontend.resample import covered_by, interp_columns, previous_sample
from muse_graph.frontend.rolling import foot_angular_rates
from muse_graph.frontend.slip import chi2_2dof_threshold, friction_cone_violation
from muse_graph.geometry import level_attitude
from muse_graph.recording import Recording
from muse_graph.rest import Rest
from muse_graph.robot import RobotModel

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]
BoolA = NDArray[np.bool_]

CAMERA_OFF_WARNING = "yaw is gyro-only (camera off)"


@dataclass(frozen=True)
class Prepared:
    """The kernel's inputs for one recording.

    t: (N,) step stamps, ns; legs: leg names, the column order of the (N, L) inputs; params,
    sensors, camera: the kernel's named inputs (C-contiguous); warnings: notes so far;
    calibration: the values measured on the log (the gyro bias is removed from ``sensors``).
    feet_jjt: (N, L, 3, 3) J Jᵀ of the foot positions for the smoother's foothold factors.
    """

    t: I64
    legs: tuple[str, ...]
    params: FilterParams
    sensors: SensorInputs
    camera: CameraInputs
    warnings: list[str]
    calibration: Calibration
    feet_jjt: F64 | None = None


_AID_MODES = {"constant": AID_CONSTANT, "leg_observer": AID_LEG_OBSERVER, "kf_acceleration": AID_KF}


def debounce_samples(n_min: int, debounce_s: float, step_s: float) -> int:
    """Samples a slip must persist: ``debounce_s`` in steps of step_s (s, the median step;
    ≤ 0: unknown, n_min only), and at least n_min."""
    if step_s <= 0.0:
        return int(n_min)
    return max(int(n_min), math.ceil(debounce_s / step_s - 1e-9))


def kernel_params(
    cfg: FrontendConfig, gravity: float, use_camera: bool, step_s: float = 0.0
) -> FilterParams:
    """The kernel's scalar settings from the front-end config, |g| (m/s²), the camera use and
    the median step step_s (s; 0: unknown): the kf_acceleration aiding differences over at
    least half of it, and the slip debounce counts its ``debounce_s`` in it."""
    a, fu, s = cfg.attitude, cfg.fusion, cfg.slip
    return FilterParams(
        gravity=float(gravity),
        k_p=float(a.k_p),
        k_i=float(a.k_i),
        b_max=float(a.bias_bound),
        bias_gate=float(np.sin(np.radians(a.bias_gate_deg))) if a.bias_gate_deg < 90 else 2.0,
        q_att=float(a.q_att),
        q_bias=float(a.q_bias),
        p0_att=float(a.p0_att),
        p0_bias=float(a.p0_bias),
        r_acc=float(a.r_acc),
        r_mag_camera=float(a.r_mag_camera),
        r_mag_self=float(a.r_mag_self),
        reset_cos=float(np.cos(np.radians(a.reset_angle_deg) / 2.0)),
        gap_gyro_std=float(a.gap_gyro_std),
        aid_mode=_AID_MODES[a.gravity_reference],
        aid_timeout_s=float(a.aiding_timeout_s),
        aid_min_dt=0.5 * float(step_s),
        obs_kv=float(2.0 * 0.7 * a.observer_bandwidth),
        obs_kg=float(a.observer_bandwidth**2),
        acc_density=float(fu.acc_noise_density),
        cam_vel_var=float(cfg.sensors.camera.velocity_std**2),
        cam_pos_var=float(fu.camera_position_std**2),
        leg_drift_q=float(2.0 * fu.leg_drift_time_s * fu.leg_drift_std**2),
        tilt_offset_var=float(fu.tilt_offset_std**2),
        yaw_drift_q=float(fu.yaw_drift_density**2),
        p0_pos=float(fu.p0_position),
        p0_vel=float(fu.p0_velocity),
        gap_s=float(cfg.imu_gap_s),
        gap_acc_std=float(fu.gap_acc_std),
        use_cam_vel=bool(use_camera and fu.camera_velocity),
        use_cam_pos=bool(use_camera and fu.camera_position),
        slip_on=bool(s.enabled),
        v_slip=float(s.v_slip),
        v_slip_leave=float(s.v_slip_leave),
        n_debounce=debounce_samples(s.n_debounce, s.debounce_s, step_s),
        n_report=debounce_samples(s.n_debounce, max(s.debounce_s, s.report_s), step_s),
        slip_gain=float(s.slip_covariance_gain),
        slip_inflate=s.mode == "inflate",
        slip_chi2=s.gate == "chi2",
        chi2_enter=chi2_2dof_threshold(s.false_alarm),
        chi2_leave=chi2_2dof_threshold(s.false_alarm_leave),
    )


def imu_in_base(rec: Recording, robot: RobotModel, cfg: FrontendConfig) -> tuple[F64, F64]:
    """Gyro ω_b and specific force f_b (M, 3) of the IMU samples in the base (rad/s, m/s²), with
    the lever-arm terms ω̇ × r + ω × (ω × r) removed when T_b_imu has a translation r."""
    imu = rec.imu
    T_b_imu = robot.resolve_transform(rec.meta.T_b_imu)
    R_bi, r = T_b_imu[:3, :3], T_b_imu[:3, 3]
    omega = imu.gyro @ R_bi.T
    f_b = imu.acc @ R_bi.T
    if np.linalg.norm(r) > 0:
        w_dot = finite_difference_velocity(imu.t_ns, omega, cfg.leg_odometry.dq_cutoff_hz)
        f_b = f_b - np.cross(w_dot, r) - np.cross(omega, np.cross(omega, r))
    return omega, f_b


def bridge_imu_gaps(
    t_imu: I64,
    omega: F64,
    f_b: F64,
    t_joints: I64,
    rec: Recording,
    T_b_c: F64 | None,
    cfg: FrontendConfig,
    warnings: list[str],
) -> tuple[I64, BoolA, F64, F64, F64]:
    """Filter steps (M,) ns: the IMU stamps plus the joint stamps inside IMU gaps longer than
    ``cfg.imu_gap_s``, and per step: has-IMU flags (M,), omega and f_b (M, 3) in base, and the
    extra attitude process density (M,) rad²/s.

    On a gap step the angular rate is the camera's (ω_b = R_bc ω_c, as precise as a gyro) where a
    camera sample lies within ``camera_timeout_s``, else the gyro interpolated across the gap,
    whose error ``attitude.gap_gyro_std`` covers. f_b is interpolated but never used there.
    T_b_c: (4, 4) camera in base, None when the camera is not used.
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
        if T_b_c is not None:
            assert rec.camera is not None
            cam = rec.camera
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
class JointStates:
    """The joints at the steps (N,): q_log (N, J) the logged angles in log order, rad; q_all
    (N, nq) the model configuration; q_v (N, nv) the angles in the model's velocity order, rad;
    v_rec (N, nv) the recorded q̇ (None: not logged) and v_fd (N, nv) the low-passed finite
    difference of q, rad/s."""

    q_log: F64
    q_all: F64
    q_v: F64
    v_rec: F64 | None
    v_fd: F64


def joint_states(rec: Recording, robot: RobotModel, cfg: FrontendConfig, t: I64) -> JointStates:
    """The logged joints interpolated at the steps t (N,), with both velocity sources."""
    js = rec.joints
    jmap = robot.joint_map(js.names)
    q_log = interp_columns(js.t_ns, js.q, t)
    if cfg.leg_odometry.dq_source == "recording" and js.dq is None:
        raise RecordingError("leg_odometry.dq_source is 'recording' but the log has no dq")
    dq_j = finite_difference_velocity(js.t_ns, js.q, cfg.leg_odometry.dq_cutoff_hz)
    v_fd = jmap.to_v(interp_columns(js.t_ns, dq_j, t))
    v_rec = jmap.to_v(interp_columns(js.t_ns, js.dq, t)) if js.dq is not None else None
    return JointStates(q_log, jmap.to_q(q_log), jmap.to_v(q_log), v_rec, v_fd)


def contact_signal(
    rec: Recording,
    robot: RobotModel,
    cfg: FrontendConfig,
    legs: tuple[str, ...],
    t: I64,
    q_all: F64,
    v_all: F64,
    dt: F64,
) -> tuple[F64 | None, F64 | None, BoolA | None]:
    """At the steps: the force signal (N, L) the stance hysteresis runs on (any unit), the full
    foot forces (N, L, 3), N, if known, and the robot's own flags (N, L) in ``recorded`` mode
    (then no signal)."""
    c = cfg.contact
    feet = rec.feet
    mode = resolve_mode(c.mode, feet, rec.joints)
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
        return np.linalg.norm(force, axis=-1), force, None
    if mode == "normal_force":
        assert feet is not None
        order = [feet.legs.index(leg) for leg in legs]
        return interp_columns(feet.t_ns, feet.fz[:, order], t), force, None
    if mode == "recorded":
        assert feet is not None and feet.contact is not None
        order = [feet.legs.index(leg) for leg in legs]
        idx = previous_sample(feet.t_ns, t)
        return None, force, np.ascontiguousarray(feet.contact[idx][:, order])
    # torque mode: f = −(J^T)^+ (τ − τ_dyn), then the normal (base z) component.
    js = rec.joints
    assert js.tau is not None
    tau = robot.joint_map(js.names).to_v(interp_columns(js.t_ns, js.tau, t))
    v = a = None
    if c.torque_dynamics:
        v = v_all
        a = np.gradient(v_all, np.cumsum(dt), axis=0)
    f_est = robot.foot_forces_from_torque(q_all, v, a, tau)
    return f_est[..., 2], f_est, None


def contact_inputs(
    rec: Recording,
    robot: RobotModel,
    cfg: FrontendConfig,
    legs: tuple[str, ...],
    t: I64,
    q_all: F64,
    v_all: F64,
    dt: F64,
    calib: CalibrationInputs,
    warnings: list[str],
) -> tuple[BoolA, BoolA, Calibration]:
    """Stance flags (N, L), cleared where the feet stream has no samples (stance unknown there:
    no leg odometry), the friction-cone violations (N, L) of stance legs, and the calibration
    with the per-leg contact levels (thresholds from the rest and the gait, any force unit)."""
    signal, force, flags = contact_signal(rec, robot, cfg, legs, t, q_all, v_all, dt)
    cal = calib.calibration
    if flags is not None:
        contact = flags
    else:
        assert signal is not None
        contact, cal = calibrated_contact(signal, cal, calib.rest, t, calib.p_feet, calib.f_b, cfg)
    feet = rec.feet
    if feet is not None and resolve_mode(cfg.contact.mode, feet, rec.joints) != "torque":
        covered = covered_by(feet.t_ns, t, round(cfg.contact.max_gap_s * 1e9))
        contact = contact & covered[:, None]
    cone = np.zeros_like(contact)
    if cfg.slip.enabled and cfg.slip.friction_cone:
        if force is None:
            warnings.append("friction-cone slip test skipped: no full foot forces")
        else:
            cone = friction_cone_violation(force, cfg.slip.mu) & contact
    return contact, cone, cal


@dataclass(frozen=True)
class CalibrationInputs:
    """What the contact and leg steps need of the calibration: the rest (None: not found),
    the calibration so far, the feet p_feet (N, L, 3) in base, m, and the specific force f_b
    (N, 3) in base, m/s²."""

    rest: Rest | None
    calibration: Calibration
    p_feet: F64
    f_b: F64


def leg_inputs(
    p_feet: F64,
    J: F64,
    J_w: F64,
    cols: list[list[int]],
    v_all: F64,
    omega: F64,
    contact: BoolA,
    calib: CalibrationInputs,
    t: I64,
    cfg: FrontendConfig,
) -> tuple[F64, F64, F64, F64, Calibration]:
    """Per-leg base velocities −(J q̇ + ω × p) (N, L, 3), m/s, with their fusion covariances
    and χ²-gate covariances (N, L, 3, 3), m²/s², the foot frames' angular rates ω + J_ω q̇
    (N, L, 3), rad/s (the rolling term's, see :mod:`muse_graph.frontend.rolling`), all in
    ``robot.legs`` order, and the calibration with the gate's model term. p_feet (N, L, 3),
    J, J_w (N, L, 3, nv) the feet and their linear and angular Jacobians; cols: each leg's
    columns of nv; v_all (N, nv) rad/s; omega (N, 3) rad/s.

    The rolling term's own noise, r (σ_ω ⊕ J_ω σ_q̇), is left out of the covariances: r is
    ≤ 7 % of the foot's lever |p| (2.65 cm against ≥ 0.35 m), so < 0.5 % of the variance."""
    cal = calib.calibration
    lo = cfg.leg_odometry
    dq_std: float | F64 = cfg.sensors.joints.velocity_std
    # Only each leg's own joints move its foot: keep those Jacobian columns (N, L, 3, n_l).
    if len({len(c) for c in cols}) == 1:
        J = np.stack([J[:, i][:, :, c] for i, c in enumerate(cols)], axis=1)
        J_w = np.stack([J_w[:, i][:, :, c] for i, c in enumerate(cols)], axis=1)
        v_all = np.stack([v_all[:, c] for c in cols], axis=1)
        if cal.rest_s is not None:
            dq_std = np.stack(cal.dq_std)
    else:
        v_all = np.repeat(v_all[:, None, :], len(cols), axis=1)
    v_legs = leg_velocities(p_feet, J, v_all, omega)
    w_feet = foot_angular_rates(J_w, v_all, omega)
    gyro_std = lo.gyro_std if cal.gyro_std is None else float(np.mean(cal.gyro_std))
    cov_legs = leg_covariances(p_feet, J, dq_std, gyro_std, lo.velocity_std_floor)
    cal = with_gate_model_std(cal, calib.rest, t, v_legs, contact, cfg)
    cov_gate = leg_covariances(p_feet, J, dq_std, gyro_std, cal.gate_model_std or 0.0)
    return v_legs, cov_legs, cov_gate, w_feet, cal


def camera_inputs(
    rec: Recording,
    T_b_c: F64 | None,
    cfg: FrontendConfig,
    t: I64,
    R0: F64,
    warnings: list[str],
) -> CameraInputs:
    """The camera through T_b_c (4, 4) at the steps t (N,), or no camera samples at all when
    T_b_c is None (camera not used)."""
    if T_b_c is None:
        warnings.append(CAMERA_OFF_WARNING)
        return no_camera(t.size)
    assert rec.camera is not None
    fu = cfg.fusion
    cam, gaps = map_camera(
        rec.camera,
        T_b_c,
        t,
        cfg.camera_timeout_s,
        cfg.camera_gap_warn_s,
        R0,
        fu.camera_position_drift,
        fu.camera_climb_drift,
    )
    warnings.extend(f"camera dropout {a:.1f}–{b:.1f} s" for a, b in gaps)
    return cam


def initial_rotation(
    t: I64,
    imu_ok: BoolA,
    omega: F64,
    f_b: F64,
    v_legs: F64,
    contact: BoolA,
    cfg: FrontendConfig,
    warnings: list[str],
) -> F64:
    """R_wb (3, 3) at the first step from the first ``init_window_s`` (robust to motion, see
    :func:`~muse_graph.frontend.attitude.robust_initial_attitude`); v_legs: (N, L, 3) per-leg
    base velocities, contact (N, L)."""
    n_init = max(1, int(np.searchsorted(t, t[0] + int(cfg.attitude.init_window_s * 1e9))))
    sel = np.flatnonzero(imu_ok[:n_init])
    if sel.size < 2:
        return level_attitude(t, f_b, cfg.attitude.init_window_s)
    c = contact[sel]
    n_st = c.sum(axis=1)
    v_b = (v_legs[sel] * c[..., None]).sum(axis=1) / np.maximum(n_st, 1)[:, None]
    R0, note = robust_initial_attitude((t[sel] - t[0]) * 1e-9, omega[sel], f_b[sel], v_b, n_st > 0)
    if note is not None:
        warnings.append(note)
    return R0


def prepare(rec: Recording, robot: RobotModel, cfg: FrontendConfig) -> Prepared:
    """The kernel's inputs for a whole recording (see the module docstring)."""
    warnings: list[str] = []
    if len(rec.imu) < 2:
        raise RecordingError("frontend: the IMU stream needs at least 2 samples")
    js = rec.joints
    if len(js) < 2:
        raise RecordingError("frontend: the joints stream needs at least 2 samples")
    omega, f_b = imu_in_base(rec, robot, cfg)
    # Steps: the IMU stamps, plus the joint stamps inside IMU gaps (legs and camera carry on).
    use_camera = bool(cfg.camera and rec.camera is not None and len(rec.camera) > 0)
    T_b_c = robot.resolve_transform(rec.meta.T_b_c) if use_camera else None  # resolved once
    t, imu_ok, omega, f_b, q_att_extra = bridge_imu_gaps(
        rec.imu.t_ns, omega, f_b, js.t_ns, rec, T_b_c, cfg, warnings
    )
    dt = np.zeros(t.size)
    dt[1:] = np.diff(t).astype(np.float64) * 1e-9  # from timestamps, never a nominal rate
    jst = joint_states(rec, robot, cfg, t)
    legs = tuple(robot.legs)
    p_feet, J, J_w = robot.leg_kinematics_full(jst.q_all)  # the one FK pass of the log
    cols = [list(robot.leg_v_indices(leg)) for leg in legs]
    rest = find_calibration_rest(t, f_b, omega, jst.q_log, cfg)
    cal = calibrate(rest, t, jst.q_v, jst.v_rec, jst.v_fd, J, cols, legs, cfg)
    cal = with_imu_densities(cal, rest, t, omega, f_b)
    omega = omega - cal.gyro_bias  # the rest's gyro mean; the filter tracks what remains
    v_all = select_dq(jst.v_fd, jst.v_rec, cols, cal.dq_source)
    contact, cone, cal = contact_inputs(
        rec, robot, cfg, legs, t, jst.q_all, v_all, dt,
        CalibrationInputs(rest, cal, p_feet, f_b), warnings,
    )  # fmt: skip
    v_legs, cov_legs, cov_gate, w_feet, cal = leg_inputs(
        p_feet, J, J_w, cols, v_all, omega, contact,
        CalibrationInputs(rest, cal, p_feet, f_b), t, cfg,
    )  # fmt: skip
    feet_jjt = foot_jacobian_products(J, cols)  # the kinematics of every sample, computed once
    del J, J_w
    warnings.extend(cal.notes)
    R0 = initial_rotation(t, imu_ok, omega, f_b, v_legs, contact, cfg, warnings)
    camera = camera_inputs(rec, T_b_c, cfg, t, R0, warnings)
    sensors = SensorInputs(
        dt, imu_ok, q_att_extra, omega, f_b, p_feet, v_legs, cov_legs, cov_gate, contact, cone, R0,
        w_feet, robot.foot_radii,
    )  # fmt: skip
    step_s = float(np.median(dt[1:])) if dt.size > 1 else 0.0
    params = kernel_params(cfg, rec.meta.gravity, use_camera, step_s)
    sensors, camera = contiguous(sensors), contiguous(camera)
    sensors, cal = with_touchdown_profile(params, sensors, camera, t, cal, cfg)
    return Prepared(
        t=t,
        legs=legs,
        params=params,
        sensors=sensors,
        camera=camera,
        warnings=warnings,
        calibration=cal,
        feet_jjt=feet_jjt,
    )


def with_touchdown_profile(
    params: FilterParams,
    sensors: SensorInputs,
    camera: CameraInputs,
    t: I64,
    cal: Calibration,
    cfg: FrontendConfig,
) -> tuple[SensorInputs, Calibration]:
    """The χ² gate's covariances scaled by the touchdown profile of the gait window
    (:mod:`muse_graph.frontend.impact`), measured by running the filter up to the window's end;
    unchanged without a rest, without swing, with the speed gate or ``slip.touchdown_profile``
    off. t: (N,) step stamps, ns."""
    s = cfg.slip
    if not (s.enabled and s.gate == "chi2" and s.touchdown_profile):
        return sensors, cal
    if cal.rest_s is None or cal.all_stance:
        return sensors, cal
    ts = (t - t[0]).astype(np.float64) * 1e-9
    t0, t1 = cal.rest_s[1], cal.rest_s[1] + cfg.calibration.gait_window_s
    n = int(np.searchsorted(ts, t1, side="right"))
    if n < 2:
        return sensors, cal
    whole = ("R0", "foot_radius")
    head = sensors._replace(
        **{f: getattr(sensors, f)[:n] for f in sensors._fields if f not in whole}
    )
    cam = camera._replace(**{f: getattr(camera, f)[:n] for f in camera._fields})
    stat = run_kernel(params, head, cam).slip_stat
    tau = time_since_touchdown(t, sensors.contact)
    profile = touchdown_profile(stat, tau[:n], (ts[:n] >= t0) & (ts[:n] <= t1))
    cal = dataclasses.replace(cal, touchdown_scale=profile)
    if profile.size == 0:
        return sensors, cal
    m = scale_at(profile, tau)[..., None, None]
    # the same leg measurement: the fusion trusts it as much less as the gate does
    return sensors._replace(
        cov_gate=np.ascontiguousarray(sensors.cov_gate * m),
        cov_legs=np.ascontiguousarray(sensors.cov_legs * m),
    ), cal
