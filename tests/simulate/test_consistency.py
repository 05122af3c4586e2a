"""Noise-off consistency of the simulated kinematics, labels and forces (issue 3 acceptance).

Each check recomputes from the recorded streams with the robot model: leg odometry from q, dq and
the gyro against the true velocity, feet in the world from the truth pose and forward kinematics,
torque-based forces against the force stream.
"""

from __future__ import annotations

import numpy as np
import pytest
from simhelpers import DUR, G_W, feet_world, kinematics, robot, runs

from muse_graph.simulate import build_world, scenario_config

WALKING = ["flat_trot", "stairs_crawl", "rocks_slippery_trot"]


@pytest.mark.parametrize("scenario", WALKING)
def test_leg_odometry_equals_true_body_velocity(sim, scenario):
    rec = sim(scenario, duration=DUR, noise=False)
    k = kinematics(rec)
    v_b_true = np.einsum("nji,nj->ni", k.R, k.vel)
    v_leg = -(np.einsum("nlij,nj->nli", k.J, k.v) + np.cross(k.w_b[:, None, :], k.p))
    ok = rec.feet.gt_contact & ~rec.feet.gt_slip
    err = np.linalg.norm(v_leg - v_b_true[:, None, :], axis=-1)[ok]
    assert ok.sum() > 0.5 * ok.size * 0.5, f"{scenario}: too few stance samples ({ok.sum()})"
    assert err.max() < 1e-6, f"{scenario}: leg odometry differs from R^T v_w by {err.max():.3g} m/s"
    # the body really moves, so the check is not trivially 0 = 0
    assert np.abs(v_b_true[:, 0]).max() > 0.1, f"{scenario}: base does not walk"


@pytest.mark.parametrize("scenario", WALKING)
def test_stance_feet_stay_where_they_landed(sim, scenario):
    rec = sim(scenario, duration=DUR, noise=False)
    pw = feet_world(kinematics(rec))
    still = rec.feet.gt_contact & ~rec.feet.gt_slip
    worst, n_runs = 0.0, 0
    for leg in range(len(rec.feet.legs)):
        for run in runs(still[:, leg]):
            # a stance, or the still part of a stance after a slip ended: one fixed point
            worst = max(worst, float(np.linalg.norm(pw[run, leg] - pw[run[0], leg], axis=1).max()))
            n_runs += 1
    assert n_runs > 8, f"{scenario}: only {n_runs} stance phases"
    assert worst < 1e-6, f"{scenario}: a stance foot moved {worst:.3g} m without a slip label"


def test_touchdown_points_lie_on_the_terrain(sim):
    rec = sim("stairs_crawl", duration=DUR, noise=False)
    world = build_world(scenario_config("stairs_crawl"), 0)
    pw = feet_world(kinematics(rec))
    c = rec.feet.gt_contact
    gap = []
    for leg in range(4):
        for run in runs(c[:, leg]):
            x = pw[run[0], leg]
            gap.append(abs(x[2] - float(world.terrain.height(x[:2]))))
            edges = world.terrain.stair_edges
            assert np.min(np.abs(edges - x[0])) >= 0.06 - 1e-9, f"foothold {x} on a stair edge"
    assert max(gap) < 1e-6, f"a foot stands {max(gap):.3g} m off the terrain surface"
    climbed = pw[:, :, 2].max()
    assert climbed > 0.2, f"the crawl should be on the stairs by {DUR} s (max foot z {climbed})"


def test_swing_feet_stay_above_the_terrain(sim):
    rec = sim("stairs_crawl", duration=DUR, noise=False)
    world = build_world(scenario_config("stairs_crawl"), 0)
    pw = feet_world(kinematics(rec))
    depth = pw[..., 2] - world.terrain.height(pw[..., :2])
    assert depth.min() > -1e-6, f"a foot goes {-depth.min():.3g} m into the terrain"


def test_joint_rates_are_the_derivative_of_the_joint_angles(sim):
    # dq integrated over time (trapezoid, O(dt^2)) must give back the change of q
    rec = sim("flat_trot", duration=DUR, noise=False)
    t, q, dq = rec.joints.t_s, rec.joints.q, rec.joints.dq
    integ = np.concatenate(
        [
            np.zeros((1, q.shape[1])),
            np.cumsum(0.5 * (dq[1:] + dq[:-1]) * np.diff(t)[:, None], axis=0),
        ]
    )
    err = np.abs(integ - (q - q[0])).max()
    span = np.abs(q - q[0]).max()
    assert span > 0.3, f"joints barely move ({span} rad)"
    assert err < 2e-3, f"integrated dq drifts from q by {err:.3g} rad over {DUR} s"


def test_slip_labels_match_the_foot_speed(sim):
    rec = sim("rocks_slippery_trot", duration=DUR, noise=False)
    pw = feet_world(kinematics(rec))
    t = rec.joints.t_s
    speed = np.linalg.norm(np.gradient(pw[..., :2], t, axis=0), axis=-1)
    slip, contact = rec.feet.gt_slip, rec.feet.gt_contact
    assert slip.sum() > 50, f"expected slips on the sheet within {DUR} s, got {slip.sum()} samples"
    assert not (slip & ~contact).any(), "slip labelled while the foot is in the air"
    # away from the label switches (the central difference straddles them)
    change = np.zeros_like(slip)
    change[1:-1] = (slip[2:] != slip[1:-1]) | (slip[:-2] != slip[1:-1])
    inner = contact & ~change
    inner[[0, -1]] = False
    assert (speed[inner & slip] > 0.01).all(), "a slip-labelled foot moves slower than 0.01 m/s"
    assert (speed[inner & ~slip] < 1e-6).all(), "an unlabelled stance foot moves"


def test_slips_reach_the_configured_speeds_for_most_of_the_stance(sim):
    rec = sim("rocks_slippery_trot", duration=DUR, noise=False)
    pw = feet_world(kinematics(rec))
    speed = np.linalg.norm(np.gradient(pw[..., :2], rec.joints.t_s, axis=0), axis=-1)
    n_slips = 0
    for leg in range(4):
        for stance in runs(rec.feet.gt_contact[:, leg]):
            if not rec.feet.gt_slip[stance, leg].any() or stance[-1] == len(speed) - 1:
                continue  # no slip, or a stance cut short by the end of the recording
            n_slips += 1
            s = speed[stance, leg]
            in_band = np.mean((s > 0.1 * 0.99) & (s < 0.5 * 1.01))
            assert in_band > 0.5, f"slip at 0.1-0.5 m/s for only {in_band:.0%} of a stance"
            assert s.max() < 0.5 * 1.01, f"slip speed {s.max():.3f} m/s above 0.5"
    assert n_slips >= 4, f"only {n_slips} slipping stances"


def test_a_foot_is_on_rough_or_slippery_ground_from_6_5_s():
    # the whole 60-s scenario, from the foot plans (no IK needed for positions)
    world = build_world(scenario_config("rocks_slippery_trot"), 0)
    t = np.arange(6.5, 60.0, 0.01)
    on = np.zeros(t.size, dtype=bool)
    for plan in world.feet:
        xy = plan.evaluate(t)[0][:, :2]
        on |= world.terrain.is_rough(xy) | world.terrain.is_slippery(xy)
    assert on.all(), f"no foot on rocks or the sheet at t = {t[~on][:3]} s"


def test_forces_carry_the_robot_and_respect_the_cone(sim):
    rec = sim("flat_trot", duration=DUR, noise=False)
    k = kinematics(rec)
    t = rec.joints.t_s
    f_w = np.einsum("nij,nlj->nli", k.R, rec.feet.force)
    a = np.gradient(k.vel, t, axis=0)
    m = robot().total_mass
    resid = np.abs(f_w.sum(axis=1) - m * (a - G_W))[5:-5]
    assert resid.max() < 0.02 * m * 9.81, f"sum of foot forces off m(a-g) by {resid.max():.3g} N"
    air = ~rec.feet.gt_contact
    assert np.abs(rec.feet.force[air]).max() < 1e-9, "a foot in the air carries a force"
    stance = rec.feet.gt_contact & ~rec.feet.gt_slip
    ft = np.linalg.norm(f_w[..., :2], axis=-1)[stance]
    fn = f_w[..., 2][stance]
    assert (fn >= 0).all(), "a foot pulls on the ground"
    assert (ft <= 0.8 * fn + 1e-9).all(), "tangential force outside the friction cone (mu 0.8)"


def test_friction_cone_holds_on_rocks_and_on_the_sheet(sim):
    rec = sim("rocks_slippery_trot", duration=DUR, noise=False)
    world = build_world(scenario_config("rocks_slippery_trot"), 0)
    k = kinematics(rec)
    pw = feet_world(k)
    f_w = np.einsum("nij,nlj->nli", k.R, rec.feet.force)
    stance = rec.feet.gt_contact & ~rec.feet.gt_slip
    n = world.terrain.normal(pw[..., :2])
    fn = np.einsum("nli,nli->nl", f_w, n)
    ft = np.linalg.norm(f_w - fn[..., None] * n, axis=-1)
    mu = world.terrain.friction(pw[..., :2])
    ratio = (ft / np.maximum(fn, 1e-9) / mu)[stance & (fn > 1.0)]
    assert ratio.max() <= 1.0, f"a non-slipping foot needs {ratio.max():.2f} x its friction"


def test_torques_are_rnea_minus_jacobian_transpose_force(sim):
    # pinocchio's torque-based foot forces (docs/frontend.md §2.3) recover the force stream
    rec = sim("flat_trot", duration=DUR, noise=False)
    k = kinematics(rec)
    rob = robot()
    jm = rob.joint_map(rec.joints.names)
    tau = jm.to_v(rec.joints.tau)
    t = rec.joints.t_s
    a_joint = np.gradient(k.v, t, axis=0)
    a_base = np.gradient(k.vel, t, axis=0)
    sel = np.arange(10, len(t) - 10, 7)
    for i in sel:
        g_b = k.R[i].T @ (G_W - a_base[i])
        f = rob.foot_forces_from_torque(k.q[i], k.v[i], a_joint[i], tau[i], g_b)
        err = np.abs(f - rec.feet.force[i]).max(axis=1)
        c = rec.feet.gt_contact[i]
        # q̈ here is a 250-Hz finite difference of dq: its error times the leg inertia is the
        # floor, ~0.3 N in stance and ~2 N in the fast swing (forces are ~100 N in stance)
        assert (err[c] < 0.5).all(), f"stance force from torque off by {err.max():.3g} N at {t[i]}"
        assert (err[~c] < 3.0).all(), f"swing force from torque off by {err.max():.3g} N at {t[i]}"
