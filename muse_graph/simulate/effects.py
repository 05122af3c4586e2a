"""The random draws of one realistic recording: true robot, extrinsics, clocks and feet.

Every effect group draws from its own SeedSequence child (names in REALISM_STREAMS), so
switching one effect on or off never changes the numbers of another.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from types import SimpleNamespace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from muse_graph.robot import RobotModel
from muse_graph.simulate.feet import SLIP_LABEL_SPEED
from muse_graph.simulate.foot_effects import LegOffsets, Rolling, plan_offsets, rolling
from muse_graph.simulate.kinematics import solve_ik
from muse_graph.simulate.mismatch import (
    com_share_factors,
    encoder_offsets,
    mass_factor,
    perturb_transform,
    perturbed_robot,
)
from muse_graph.simulate.trajectory import euler_to_rot

if TYPE_CHECKING:
    from muse_graph.simulate.core import World

F64 = NDArray[np.float64]

REALISM_STREAMS = (
    "links",
    "encoder_offsets",
    "mass",
    "extrinsics",
    "foot_offsets",
    "clock_offsets",
    "clock_imu",
    "clock_joints",
    "clock_camera",
    "imu_fx",
    "force_fx",
    "camera_fx",
    "tracking",
)


@dataclass(frozen=True)
class Draws:
    """Realism draws of a recording (see the module docstring); r: resolved effect values."""

    r: SimpleNamespace
    seqs: dict[str, np.random.SeedSequence]
    robot: RobotModel
    encoder_offsets: F64
    mass_factor: float
    share: F64
    T_b_imu: F64
    T_b_c: F64
    clock_offsets: dict[str, float]
    offsets: list[LegOffsets]

    def rng(self, name: str) -> np.random.Generator:
        """A fresh generator of one effect group (same numbers on every call)."""
        return np.random.default_rng(self.seqs[name])

    @classmethod
    def draw(
        cls, world: World, seqs: dict[str, np.random.SeedSequence], r: SimpleNamespace
    ) -> Draws:
        """Draw every effect of a World's recording."""
        from muse_graph.simulate.core import camera_mount

        def g(name: str) -> np.random.Generator:
            return np.random.default_rng(seqs[name])

        cfg = world.config
        robot = perturbed_robot(world.robot, g("links"), r.link_length_error)
        offs = encoder_offsets(g("encoder_offsets"), len(robot.joint_names), r.encoder_offset)
        mf, com = mass_factor(g("mass"), r)
        share = com_share_factors(world.feet_xy_b, com)
        T_imu = np.eye(4)
        T_imu[:3, :3] = euler_to_rot(np.array(cfg.imu.imu_rotation_rpy))
        T_imu[:3, 3] = cfg.imu.lever_arm
        ge = g("extrinsics")
        rot, tr = r.extrinsic_rotation_error, r.extrinsic_translation_error
        T_imu = perturb_transform(T_imu, ge, rot, tr)
        T_c = perturb_transform(camera_mount(cfg), ge, rot, tr)
        gc = g("clock_offsets")
        clocks = {
            "clock_joints": 0.0,
            "clock_imu": float(gc.normal()) * r.clock_offset,
            "clock_camera": float(gc.normal()) * r.clock_offset,
        }
        offsets = plan_offsets(world.feet, g("foot_offsets"), r, cfg.gait.load_time)
        return cls(r, seqs, robot, offs, mf, share, T_imu, T_c, clocks, offsets)

    def _world_targets(self, world: World) -> Callable[[F64], F64]:
        def f(t: F64) -> F64:
            st = world.trajectory.state(t)
            pw = np.stack(
                [
                    p.evaluate(t)[0] + o.offset(t)
                    for p, o in zip(world.feet, self.offsets, strict=True)
                ],
                axis=1,
            )
            return np.einsum("nji,nlj->nli", st.R, pw - st.p[:, None, :])

        return f

    def targets(self, world: World, t_grid: F64) -> Callable[[F64], F64]:
        """Foot targets in the base (N, L, 3) at any times, with offsets and rolling."""
        base = self._world_targets(world)
        if self.r.foot_radius <= 0:
            return base
        # the calf's world roll and pitch from a first IK pass on the grid
        coarse = t_grid[::10]
        qc = solve_ik(self.robot, base(coarse), _standing(self.robot, base, world.robot.neutral()))
        guess = np.column_stack([np.interp(t_grid, coarse, qc[:, j]) for j in range(qc.shape[1])])
        q = solve_ik(self.robot, base(t_grid), guess)
        rpy = world.trajectory.state(t_grid).rpy
        rp = np.empty((t_grid.size, len(self.robot.legs), 2))
        for k, leg in enumerate(self.robot.legs):
            hip, thigh, calf = self.robot.leg_q_indices(leg)[:3]
            rp[:, k, 0] = rpy[:, 0] + q[:, hip]
            rp[:, k, 1] = rpy[:, 1] + q[:, thigh] + q[:, calf]
        roll: Rolling = rolling(world.feet, t_grid, rp, float(self.r.foot_radius))

        def f(t: F64) -> F64:
            st = world.trajectory.state(t)
            off_w = roll.offset(t, st.rpy[:, 2])
            return base(t) + np.einsum("nji,nlj->nli", st.R, off_w)

        return f

    def slip_labels(self, t: F64, labels: list[tuple[F64, F64, Any, Any]]) -> NDArray[np.bool_]:
        """Slip labels (N, L): in contact and sliding (plan slip plus episodes) > 0.01 m/s."""
        out = []
        for (_, vel, stance, _), o in zip(labels, self.offsets, strict=True):
            v = vel + o.slide_velocity(t)
            out.append(stance & (np.linalg.norm(v, axis=1) > SLIP_LABEL_SPEED))
        return np.stack(out, axis=1)

    def summary(self) -> dict[str, Any]:
        """YAML-friendly record of the drawn values (for tests and analysis, not estimators)."""
        return {
            "encoder_offsets": [float(x) for x in self.encoder_offsets],
            "mass_factor": float(self.mass_factor),
            "clock_offsets_s": {k: float(v) for k, v in self.clock_offsets.items()},
            "true_T_b_imu": [[float(x) for x in row] for row in self.T_b_imu],
            "true_T_b_c": [[float(x) for x in row] for row in self.T_b_c],
        }


def _standing(robot: RobotModel, targets: Callable[[F64], F64], q0: F64) -> F64:
    q = q0.copy()
    tg = targets(np.array([0.0]))[0]
    for k, leg in enumerate(robot.legs):
        q = robot.leg_ik(leg, tg[k], q)
    return q


__all__ = ["REALISM_STREAMS", "Draws"]
