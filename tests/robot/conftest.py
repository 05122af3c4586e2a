"""Robot models shared by the robot tests (built once per session; tests must not mutate them)."""

from __future__ import annotations

from pathlib import Path

import pytest

from muse_graph.robot import RobotModel, load_robot

HERE = Path(__file__).parent


@pytest.fixture(scope="session")
def aliengo() -> RobotModel:
    return load_robot("aliengo")


@pytest.fixture(scope="session")
def biped() -> RobotModel:
    return load_robot(HERE / "biped.urdf", {"left": "left_foot", "right": "right_foot"})
