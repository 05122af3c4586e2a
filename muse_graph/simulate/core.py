"""``simulate()``: a scenario -> exact truth -> sensor streams -> Recording.

Random streams are split from one SeedSequence: the terrain and slips never depend on the
noise flag, so ``noise=False`` gives the same motion as ``noise=True`` with ideal sensors.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from muse_graph.geometry import rot_to_quat
from muse_graph.recording import (
    CameraStream,
    FeetStream,
    GroundTruthStream,
    ImuStream,
    JointStream,
    Meta,
    Recording,
)
from muse_graph.robot import RobotModel, load_robot
from muse_graph.simulate.clocks import Delivery, clock_active, deliver, ideal
from muse_graph.simulate.config import SimConfig, apply_options
from muse_graph.simulate.effects import REALISM_STREAMS, Draws
from muse_graph.simulate.feet import LegPlan, plan_feet
from muse_graph.simulate.forces import contact_forces, joint_torques
from muse_graph.simulate.kinematics import joint_trajectory, solve_ik
from muse_graph.simulate.realism import is_off, meta_dict, resolve
from muse_graph.simulate.scenarios import scenario_config
from muse_graph.simulate.sensor_effects import (
    camera_effects,
    driver_dq,
    force_effects,
    imu_effects,
    tracking_kept,
)
from muse_graph.simulate.sensors import (
    G_W,
    CameraDrift,
    ideal_imu,
    imu_errors,
    perturb_pose,
    white,
)
from muse_graph.simulate.terrain import Terrain
from muse_graph.simulate.trajectory import (
    KNOT_RATE,
    MARGIN,
    BaseTrajectory,
    build_trajectory,
    euler_to_rot,
)

F64 = NDArray[np.float64]

# spawn order: appending names keeps every earlier stream's numbers (realism off = old bits)
_STREAMS = (
    "terrain",
    "slip",
    "imu",
    "encoders",
    "feet",
    "camera",
    "drift",
    "groundtruth",
    *REALISM_STREAMS,
)


@dataclass(frozen=True)
class World:
    """The exact simulated world: robot, terrain, base trajectory and foot plans (legs order)."""

    config: SimConfig
    robot: RobotModel
    terrain: Terrain
    trajectory: BaseTrajectory
    feet: list[LegPlan]
    feet_xy_b: F64

    def foot_targets_b(self, t: F64) -> F64:
        """Foot positions (N, L, 3) in the base frame at times t (N,), m."""
        st = self.trajectory.state(t)
        pw = np.stack([plan.evaluate(t)[0] for plan in self.feet], axis=1)
        return np.einsum("nji,nlj->nli", st.R, pw - st.p[:, None, :])


def sample_times(rate: float, duration: float) -> tuple[NDArray[np.int64], F64]:
    """Sample times of a stream: (t_ns relative to the start, t in s), rate in Hz."""
    n = int(np.floor(duration * rate + 1e-9))
    t_ns = np.round(np.arange(n) * (1e9 / rate)).astype(np.int64)
    return t_ns, np.asarray(t_ns * 1e-9, dtype=np.float64)


def build_world(cfg: SimConfig, seed: int) -> World:
    """Terrain, trajectory and foot plans of a config (deterministic per seed)."""
    seqs = dict(zip(_STREAMS, np.random.SeedSequence(seed).spawn(len(_STREAMS)), strict=True))
    robot = load_robot(cfg.robot)
    terrain = Terrain.from_config(cfg.terrain, np.random.default_rng(seqs["terrain"]))
    p_neutral, _ = robot.leg_kinematics(robot.neutral()[None])
    feet_xy_b = p_neutral[0, :, :2]
    traj = build_trajectory(cfg.motion, cfg.gait, terrain, feet_xy_b, cfg.duration)
    plans = plan_feet(
        traj,
        terrain,
        cfg.gait,
        cfg.terrain,
        feet_xy_b,
        cfg.duration,
        1.0 / cfg.encoders.encoder_rate,
        np.random.default_rng(seqs["slip"]),
    )
    return World(cfg, robot, terrain, traj, plans, feet_xy_b)


def _rng(
    seqs: dict[str, np.random.SeedSequence], name: str, noise: bool
) -> np.random.Generator | None:
    return np.random.default_rng(seqs[name]) if noise else None


def _standing_q(world: World) -> F64:
    """A standing configuration near which the batched IK starts."""
    q = world.robot.neutral()
    targets = world.foot_targets_b(np.array([0.0]))[0]
    for k, leg in enumerate(world.robot.legs):
        q = world.robot.leg_ik(leg, targets[k], q)
    return q


def simulate(
    scenario: str,
    *,
    duration: float | None = None,
    seed: int = 0,
    noise: bool = True,
    **options: Any,
) -> Recording:
    """Simulate a named scenario and return its Recording.

    scenario: static, flat_trot, stairs_crawl, rocks_slippery_trot or long_trot.
    duration: length in s (default: the scenario's own). seed: terrain, slips and noise.
    noise: False makes every sensor ideal (no white noise, bias, drift or dropouts).
    options: any SimConfig field by name (``imu_rate=500``, ``lever_arm=(0.1, 0, 0)``,
    ``acc_bias_zero=True``, ``camera_dropouts=[(10, 12)]``...), see ``config.option_index()``.
    """
    cfg = scenario_config(scenario, seed)
    if duration is not None:
        options = {**options, "duration": duration}
    cfg = apply_options(cfg, options)
    world = build_world(cfg, seed)
    return record(world, scenario, seed, noise)


def record(world: World, scenario: str, seed: int, noise: bool) -> Recording:
    """Sensor streams of a World as a Recording (see data/README.md for each stream's model).

    Realism (``world.config.realism``) changes the true robot, feet, clocks and sensors; the
    meta keeps the nominal robot and transforms. Realism off is today's model bit for bit.
    """
    cfg = world.config
    seqs = dict(zip(_STREAMS, np.random.SeedSequence(seed).spawn(len(_STREAMS)), strict=True))
    r = resolve(cfg.realism)
    real = not is_off(r)
    fx = Draws.draw(world, seqs, r) if real else None
    t_start = cfg.start_time_ns
    R_b_imu = euler_to_rot(np.array(cfg.imu.imu_rotation_rpy))
    r_imu = np.array(cfg.imu.lever_arm, dtype=float)
    T_b_imu = _transform(R_b_imu, r_imu)
    T_b_c = camera_mount(cfg)
    joints, feet = _legs(world, seqs, noise, t_start, fx)

    # --- IMU
    icfg = cfg.imu
    ti_ns, ti = sample_times(icfg.imu_rate, cfg.duration)
    T_imu = T_b_imu if fx is None else fx.T_b_imu
    acc, gyro = ideal_imu(world.trajectory.state(ti), T_imu[:3, :3], T_imu[:3, 3])
    if fx is not None:
        acc, gyro = imu_effects(fx.rng("imu_fx"), ti, acc, gyro, _touchdowns(world), r)
    wa, ba, wg, bg = imu_errors(_rng(seqs, "imu", noise), ti.size, icfg)
    acc, gyro = acc + ba + wa, gyro + bg + wg
    d = _deliver(fx, "clock_imu", ti, ti_ns, np.ones(ti.size, dtype=bool), 0.0)
    imu = ImuStream(t_ns=t_start + d.t_ns, acc=acc[d.idx], gyro=gyro[d.idx])

    # --- ground truth (the reference clock: never affected by realism)
    gcfg = cfg.groundtruth
    tg_ns, tg = sample_times(gcfg.groundtruth_rate, cfg.duration)
    st_g = world.trajectory.state(tg)
    gp, gq = perturb_pose(
        _rng(seqs, "groundtruth", noise),
        st_g.p,
        rot_to_quat(st_g.R),
        gcfg.gt_position_noise,
        gcfg.gt_rotation_noise,
    )
    gt = GroundTruthStream(t_ns=t_start + tg_ns, position=gp, quat=gq, velocity=st_g.v)

    camera, dropouts = (
        _camera(world, T_b_c, seqs, noise, t_start, fx) if cfg.camera.camera else (None, [])
    )
    extra = _meta_extra(world, scenario, seed, noise, dropouts)
    extra["simulation"]["realism"] = meta_dict(cfg.realism, r)
    if fx is not None:
        extra["simulation"]["realism_draws"] = fx.summary()
    meta = Meta(
        sequence=f"{scenario}_seed{seed}" + ("" if noise else "_noiseless"),
        robot=cfg.robot,
        legs=dict(world.robot.foot_frames),
        T_b_imu=T_b_imu,
        T_b_c=T_b_c,
        gravity=float(-G_W[2]),
        extra=extra,
    )
    return Recording(meta=meta, imu=imu, joints=joints, feet=feet, camera=camera, groundtruth=gt)


def _legs(
    world: World,
    seqs: dict[str, np.random.SeedSequence],
    noise: bool,
    t_start: int,
    fx: Draws | None,
) -> tuple[JointStream, FeetStream]:
    """Joint and foot streams: IK of the planned feet, derivatives by finite differences of q(t)."""
    cfg = world.config
    ecfg = cfg.encoders
    robot = world.robot if fx is None else fx.robot
    te_ns, te = sample_times(ecfg.encoder_rate, cfg.duration)
    h = 0.05 / ecfg.encoder_rate  # 5-point stencil spans ±0.1 sample: clear of every switch
    targets = world.foot_targets_b if fx is None else fx.targets(world, te)
    q, dq, ddq = joint_trajectory(robot, targets, te, _standing_q(world), h)
    st_e = world.trajectory.state(te)
    w = np.stack([plan.load_weight(te, cfg.gait.load_time) for plan in world.feet], axis=1)
    mass = robot.total_mass
    if fx is not None:
        w = w * fx.share[None, :]
        mass = mass * fx.mass_factor
    f_w = contact_forces(st_e, w, mass)
    f_b = np.einsum("nji,nlj->nli", st_e.R, f_w)
    tau = joint_torques(robot, q, dq, ddq, f_b, st_e)
    labels = [plan.evaluate(te) for plan in world.feet]
    contact = np.stack([lab[2] for lab in labels], axis=1)
    slip = np.stack([lab[3] for lab in labels], axis=1)
    if fx is not None:
        slip = fx.slip_labels(te, labels)
    jm = robot.joint_map(robot.joint_names)
    r_enc = _rng(seqs, "encoders", noise)
    n_e, n_j = te.size, len(robot.joint_names)
    q_meas = jm.from_q(q) + white(r_enc, (n_e, n_j), ecfg.q_noise)
    dq_meas: F64 | None = jm.from_v(dq) + white(r_enc, (n_e, n_j), ecfg.dq_noise)
    tau_meas = jm.from_v(tau) + white(r_enc, (n_e, n_j), ecfg.tau_noise)
    force = f_b + white(_rng(seqs, "feet", noise), f_b.shape, ecfg.force_noise)
    if fx is not None:
        q_meas = q_meas + fx.encoder_offsets[None, :]
        if fx.r.dq_source == "driver":
            dq_meas = driver_dq(q_meas, ecfg.encoder_rate, fx.r)
        elif fx.r.dq_source == "missing":
            dq_meas = None
        liftoffs = [plan.t0[(plan.kind == 1)] for plan in world.feet]
        force = force_effects(fx.rng("force_fx"), te, force, liftoffs, fx.r)
    d = _deliver(fx, "clock_joints", te, te_ns, np.ones(te.size, dtype=bool), 0.0)
    joints = JointStream(
        t_ns=t_start + d.t_ns,
        names=robot.joint_names,
        q=q_meas[d.idx],
        dq=None if dq_meas is None else dq_meas[d.idx],
        tau=tau_meas[d.idx],
    )
    feet = FeetStream(
        t_ns=t_start + d.t_ns,
        legs=robot.legs,
        force=force[d.idx],
        gt_contact=contact[d.idx],
        gt_slip=slip[d.idx],
    )
    return joints, feet


def _touchdowns(world: World) -> F64:
    """Touch-down times (K,) of every leg, sorted, s."""
    t = np.concatenate([plan.t1[plan.kind == 1] for plan in world.feet])
    return np.sort(t[(t >= 0) & (t <= world.config.duration)])


def _deliver(
    fx: Draws | None,
    clock: str,
    t: F64,
    t_ns: NDArray[np.int64],
    keep: NDArray[np.bool_],
    latency: float,
) -> Delivery:
    """Which samples a stream delivers and their stamps (relative ns, never negative)."""
    if fx is None or not clock_active(fx.r):
        return ideal(t_ns, keep)
    d = deliver(fx.rng(clock), t, keep, fx.clock_offsets[clock] + latency, fx.r)
    ok = d.t_ns >= 0
    return Delivery(idx=d.idx[ok], t_ns=d.t_ns[ok])


def _transform(R: F64, p: F64) -> F64:
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def camera_mount(cfg: SimConfig) -> F64:
    """T_b_c (4, 4): an optical frame (z forward, x right, y down) tilted down by camera_tilt."""
    R_opt = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    c, s = np.cos(cfg.camera.camera_tilt), np.sin(cfg.camera.camera_tilt)
    Ry = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    return _transform(Ry @ R_opt, np.array(cfg.camera.camera_translation, dtype=float))


def _camera(
    world: World,
    T_b_c: F64,
    seqs: dict[str, np.random.SeedSequence],
    noise: bool,
    t_start: int,
    fx: Draws | None = None,
) -> tuple[CameraStream, list[tuple[float, float]]]:
    """Camera odometry: drifted camera pose in its odometry frame o (o = c at the first sample)."""
    ccfg = world.config.camera
    tc_ns, tc = sample_times(ccfg.camera_rate, world.config.duration)
    st = world.trajectory.state(tc)
    if fx is not None:
        T_b_c = fx.T_b_c
    R_bc, p_bc = T_b_c[:3, :3], T_b_c[:3, 3]
    p_wc = st.p + np.einsum("nij,j->ni", st.R, p_bc)
    R_wc = st.R @ R_bc
    v_wc = st.v + np.einsum("nij,nj->ni", st.R, np.cross(st.w_b, p_bc))
    w_w = np.einsum("nij,nj->ni", st.R, st.w_b)
    t_knots = np.arange(-MARGIN, world.config.duration + MARGIN + 1e-9, 1.0 / KNOT_RATE)
    drift = CameraDrift(world.trajectory, t_knots, ccfg, _rng(seqs, "drift", noise), p_bc)
    p_d, R_d, v_d, w_d = drift.apply(tc, p_wc, R_wc, v_wc, w_w)
    # odometry frame o: the true camera pose at the first sample
    R_wo, p_wo = R_wc[0], p_wc[0]
    p_oc = (p_d - p_wo) @ R_wo
    R_oc = np.einsum("ji,njk->nik", R_wo, R_d)
    lin = np.einsum("nji,nj->ni", R_d, v_d)  # twist of c expressed in c
    ang = np.einsum("nji,nj->ni", R_d, w_d)
    q_oc = rot_to_quat(R_oc)
    if fx is not None:
        p_oc, q_oc, lin, ang = camera_effects(fx.rng("camera_fx"), tc, p_oc, q_oc, lin, ang, fx.r)
    pos, quat = perturb_pose(
        _rng(seqs, "camera", noise),
        p_oc,
        q_oc,
        ccfg.camera_position_noise,
        ccfg.camera_rotation_noise,
    )
    var = np.tile(
        [ccfg.camera_position_noise**2] * 3 + [ccfg.camera_rotation_noise**2] * 3, (tc.size, 1)
    )
    keep = np.ones(tc.size, dtype=bool)
    dropouts = [(float(a), float(b)) for a, b in ccfg.camera_dropouts] if noise else []
    for a, b in dropouts:
        keep &= ~((tc >= a) & (tc < b))
    latency = 0.0
    if fx is not None:
        keep &= tracking_kept(fx.rng("tracking"), tc, w_w[:, 2], fx.r.camera_loss_turn_rate)
        latency = float(fx.r.camera_latency)
    d = _deliver(fx, "clock_camera", tc, tc_ns, keep, latency)
    k = d.idx
    cam = CameraStream(
        t_ns=t_start + d.t_ns,
        position=pos[k],
        quat=quat[k],
        lin_vel=lin[k],
        ang_vel=ang[k],
        pose_var=var[k],
    )
    return cam, dropouts


def _meta_extra(
    world: World, scenario: str, seed: int, noise: bool, dropouts: list[tuple[float, float]]
) -> dict[str, Any]:
    """YAML-friendly description of the simulation (plain floats and lists)."""
    cfg = world.config
    i, e, c, g = cfg.imu, cfg.encoders, cfg.camera, cfg.groundtruth
    on = 1.0 if noise else 0.0
    acc_rw = 0.0 if i.acc_bias_zero else i.acc_bias_rw
    gyro_rw = 0.0 if i.gyro_bias_zero else i.gyro_bias_rw
    # Everything the simulator knows stays under ``simulation:``; no estimator reads it.
    return {
        "simulation": {
            "scenario": scenario,
            "seed": int(seed),
            "noise": bool(noise),
            "duration_s": float(cfg.duration),
            "gait": cfg.gait.gait,
            "imu_noise": {
                "acc_noise_density": on * i.acc_noise_density,
                "gyro_noise_density": on * i.gyro_noise_density,
                "acc_bias_rw": on * acc_rw,
                "gyro_bias_rw": on * gyro_rw,
            },
            "encoder_noise": {"q": on * e.q_noise, "dq": on * e.dq_noise, "tau": on * e.tau_noise},
            "force_noise": on * e.force_noise,
            "camera_noise": {
                "position": on * c.camera_position_noise,
                "rotation": on * c.camera_rotation_noise,
                "drift_fraction": on * c.camera_drift_fraction,
                "yaw_drift_rate": on * c.camera_yaw_drift_rate,
                "vertical_drift": on * c.camera_vertical_drift,
            },
            "camera_dropouts": [[a, b] for a, b in dropouts],
            "groundtruth_noise": {
                "position": on * g.gt_position_noise,
                "rotation": on * g.gt_rotation_noise,
            },
            "slippery_regions": [[float(a), float(b)] for a, b in world.terrain.slippery],
            "rough_regions": (
                [[float(x) for x in world.terrain.rocks_range]] if world.terrain.rocks_range else []
            ),
            "stair_edges": [float(x) for x in world.terrain.stair_edges],
            "friction": {
                "ground": float(world.terrain.ground_friction),
                "slippery": float(world.terrain.slippery_friction),
            },
        },
    }


__all__ = ["World", "build_world", "camera_mount", "record", "sample_times", "simulate", "solve_ik"]
