"""Sensor transforms given by URDF frame name, and loading robots by name or path."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

from muse_graph.errors import RobotError
from muse_graph.geometry import pose7_to_matrix
from muse_graph.recording import transform_from_yaml
from muse_graph.robot import RobotModel, load_robot

HERE = Path(__file__).parent


def test_t_b_imu_as_frame_name(biped: RobotModel, aliengo: RobotModel) -> None:
    # biped.urdf: imu_frame at xyz (0.05, -0.02, 0.1), yaw +90 deg (x_imu = y_base)
    expected = np.array(
        [[0.0, -1.0, 0.0, 0.05], [1.0, 0.0, 0.0, -0.02], [0.0, 0.0, 1.0, 0.1], [0, 0, 0, 1]]
    )
    T = biped.resolve_transform(transform_from_yaml("imu_frame", "meta.T_b_imu"))
    assert np.abs(T - expected).max() < 1e-12, f"T_b_imu from frame name:\n{T}"
    assert np.abs(aliengo.resolve_transform("imu_link") - np.eye(4)).max() < 1e-15


def test_numeric_transforms_pass_through(aliengo: RobotModel) -> None:
    pose = [0.1, 0.0, 0.05, 0.0, 0.0, 1.0, 0.0]  # 180 deg about y
    T = aliengo.resolve_transform(pose)
    assert np.allclose(T, pose7_to_matrix(pose), atol=0)
    assert np.allclose(T[:3, :3], np.diag([-1.0, 1.0, -1.0]), atol=1e-15), "180 deg about y"
    assert np.array_equal(aliengo.resolve_transform(T), T)


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ("no_such_frame", "not in the URDF"),
        ("FL_calf", "fixed to the base"),
        (np.diag([1.0, 1.0, -1.0, 1.0]), "not a rotation"),
        ([0, 0, 0, 2.0, 0, 0, 0], "unit quaternion"),
        (np.zeros(3), "must be"),
    ],
)
def test_bad_transforms_are_errors(aliengo: RobotModel, value: object, message: str) -> None:
    with pytest.raises(RobotError, match=message):
        aliengo.resolve_transform(value)  # type: ignore[arg-type]


def test_relative_urdf_path_uses_base_dir(tmp_path: Path) -> None:
    shutil.copy(HERE / "biped.urdf", tmp_path / "robot.urdf")
    robot = load_robot("robot.urdf", base_dir=tmp_path)
    # without explicit legs, frames ending in "foot" become legs named by their prefix
    assert robot.legs == ("left", "right"), f"guessed legs {robot.legs}"
    assert robot.urdf_path == tmp_path / "robot.urdf"


def test_unknown_robot_and_missing_file_are_errors(tmp_path: Path) -> None:
    with pytest.raises(RobotError, match="unknown robot 'spot'"):
        load_robot("spot")
    with pytest.raises(RobotError, match="not found"):
        load_robot(str(tmp_path / "absent.urdf"))
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/><joint")
    with pytest.raises(RobotError, match="cannot build"):
        load_robot(bad)


def test_bad_leg_config_is_an_error() -> None:
    with pytest.raises(RobotError, match="FL_toe"):
        load_robot("aliengo", {"FL": "FL_toe", "FR": "FR_foot"})
    with pytest.raises(RobotError, match="at least 2 legs"):
        load_robot("aliengo", {"FL": "FL_foot"})
    with pytest.raises(RobotError, match="fixed to the base"):
        load_robot("aliengo", {"FL": "FL_foot", "IMU": "imu_link"})


def test_missing_robots_extra_gives_install_hint(monkeypatch: pytest.MonkeyPatch) -> None:
    # a None entry in sys.modules makes the import fail as if the package were not installed
    monkeypatch.setitem(sys.modules, "example_robot_data", None)
    monkeypatch.setitem(sys.modules, "example_robot_data.robots_loader", None)
    with pytest.raises(RobotError, match=r"pip install 'muse-graph\[robots\]'"):
        load_robot("go1")


@pytest.mark.parametrize(
    ("name", "n_legs", "mass_range"),
    [("go1", 4, (10, 16)), ("anymal_c", 4, (40, 60)), ("solo12", 4, (2, 3.5))],
)
def test_example_robot_data_models(name: str, n_legs: int, mass_range: tuple[float, float]) -> None:
    pytest.importorskip("example_robot_data", reason="optional extra 'robots' not installed")
    robot = load_robot(name)
    assert len(robot.legs) == n_legs, f"{name} legs {robot.legs}"
    assert mass_range[0] < robot.total_mass < mass_range[1], f"{name} mass {robot.total_mass} kg"
    rng = np.random.default_rng(0)
    lo = np.where(np.isfinite(robot.lower_limits), robot.lower_limits, -1.0)
    hi = np.where(np.isfinite(robot.upper_limits), robot.upper_limits, 1.0)
    Q = rng.uniform(np.maximum(lo, -2.0), np.minimum(hi, 2.0), size=(5, robot.nq))
    p, J = robot.leg_kinematics(Q)
    for k, leg in enumerate(robot.legs):
        assert np.abs(p[2, k] - robot.foot_position(leg, Q[2])).max() < 1e-12
        assert np.abs(J[2, k] - robot.foot_jacobian(leg, Q[2])).max() < 1e-12
        q = robot.leg_ik(leg, p[3, k], Q[3] + 0.02)
        assert np.linalg.norm(robot.foot_position(leg, q) - p[3, k]) < 1e-12, f"{name} {leg} IK"


def test_urdf_with_joint_above_all_legs_is_refused(tmp_path: Path) -> None:
    # put a floating joint between a world link and the torso, as some URDFs do
    text = (HERE / "biped.urdf").read_text()
    text = text.replace(
        '<link name="torso">',
        '<link name="world"/><joint name="float" type="floating"><parent link="world"/>'
        '<child link="torso"/></joint><link name="torso">',
        1,
    )
    (tmp_path / "floating.urdf").write_text(text)
    with pytest.raises(RobotError, match=r"'float'.*move every foot"):
        load_robot(tmp_path / "floating.urdf", {"left": "left_foot", "right": "right_foot"})


def test_robot_modules_import_without_a_cycle() -> None:
    # extra_models only names URDF files: loader imports it, never the other way round.
    import ast
    from pathlib import Path

    import muse_graph.robot as pkg

    src = (Path(pkg.__file__).parent / "extra_models.py").read_text()
    mods = {
        n.module for n in ast.walk(ast.parse(src)) if isinstance(n, ast.ImportFrom) and n.module
    }
    inner = sorted(m for m in mods if m.startswith("muse_graph.robot"))
    assert not inner, f"extra_models imports {inner}: loader <-> extra_models cycle"
