"""Model mismatch (issue 16, items 1 and 7): the simulated robot is not the estimators' model.

- link lengths: every placement along a leg below the hip (hip-to-thigh offset, thigh, calf
  with its foot frame) scaled by 1 + e, e ~ N(0, link_length_error), per link and leg;
- encoder offsets: a constant N(0, encoder_offset) added to every reported joint angle;
- mass and CoM: the foot forces carry (1 + N(0, mass_error)) of the mass, shared between feet
  with a horizontal CoM offset N(0, com_offset) per axis;
- extrinsics: the true T_b_imu and T_b_c are meta's times a rotation of extrinsic_rotation_error
  about a random axis and a translation of extrinsic_translation_error in a random direction.
The meta keeps the nominal URDF name and the nominal transforms.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from muse_graph.geometry import rotvec_to_rot
from muse_graph.robot import RobotModel

F64 = NDArray[np.float64]


def _unit(rng: np.random.Generator) -> F64:
    v = rng.normal(size=3)
    return np.asarray(v / np.linalg.norm(v), dtype=float)


def perturbed_robot(robot: RobotModel, rng: np.random.Generator, rel_std: float) -> RobotModel:
    """A copy of ``robot`` with the links below each hip scaled by 1 + N(0, rel_std)."""
    if rel_std <= 0:
        return robot
    model = pin.Model(robot.model)
    for leg in robot.legs:
        fid = model.getFrameId(robot.foot_frames[leg])
        chain: list[int] = []
        j = model.frames[fid].parentJoint
        while j != 0:
            chain.append(j)
            j = model.parents[j]
        for jid in chain[:-1]:  # every joint but the hip (the base-to-hip placement is the body)
            pl = model.jointPlacements[jid]
            pl.translation = pl.translation * (1.0 + rel_std * rng.normal())
            model.jointPlacements[jid] = pl
        frame = model.frames[fid]
        frame.placement.translation = frame.placement.translation * (1.0 + rel_std * rng.normal())
        model.frames[fid] = frame
    return RobotModel(model, robot.foot_frames, name=robot.name, urdf_path=robot.urdf_path)


def perturb_transform(T: F64, rng: np.random.Generator, rot: float, trans: float) -> F64:
    """T (4, 4) times a rotation of ``rot`` rad (random axis) and moved ``trans`` m."""
    out = np.array(T, dtype=float)
    out[:3, :3] = T[:3, :3] @ rotvec_to_rot(_unit(rng) * rot)
    out[:3, 3] = T[:3, 3] + _unit(rng) * trans
    return out


def com_share_factors(feet_xy_b: F64, com_xy: F64) -> F64:
    """Per-foot load factors (L,) moving the load's centre to com_xy (2,) in the base, m.

    For feet at (±a, ±b) the factor 1 + x c_x / a² + y c_y / b² keeps the total and puts the
    centre of the standing load at c (moment balance about the CoM).
    """
    a2 = float(np.mean(feet_xy_b[:, 0] ** 2))
    b2 = float(np.mean(feet_xy_b[:, 1] ** 2))
    f = 1.0 + feet_xy_b[:, 0] * com_xy[0] / a2 + feet_xy_b[:, 1] * com_xy[1] / b2
    return np.asarray(np.clip(f, 0.05, None), dtype=float)


def encoder_offsets(rng: np.random.Generator, n_joints: int, std: float) -> F64:
    """Constant encoder zero offsets (J,), rad."""
    return rng.normal(0.0, 1.0, n_joints) * std


def mass_factor(rng: np.random.Generator, r: SimpleNamespace) -> tuple[float, F64]:
    """(1 + mass error, horizontal CoM offset (2,) m)."""
    return 1.0 + float(rng.normal()) * r.mass_error, rng.normal(0.0, 1.0, 2) * r.com_offset


__all__ = [
    "com_share_factors",
    "encoder_offsets",
    "mass_factor",
    "perturb_transform",
    "perturbed_robot",
]
