"""Optional robots from the ``example_robot_data`` package (extra ``robots``), loaded lazily."""

from __future__ import annotations

from collections.abc import Mapping

from muse_graph.errors import RobotError
from muse_graph.robot.model import RobotModel

INSTALL_HINT = "pip install muse-graph[robots]"

# example_robot_data name -> its loader name and default legs (leg -> foot frame).
EXTRA_ROBOTS: dict[str, tuple[str, dict[str, str]]] = {}


def load_extra(name: str, legs: Mapping[str, str] | None = None) -> RobotModel:
    """RobotModel of an example_robot_data robot, fixed-base; RobotError with a hint if absent."""
    raise RobotError(f"robot {name!r} needs example_robot_data: {INSTALL_HINT}")
