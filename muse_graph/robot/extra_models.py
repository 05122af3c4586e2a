"""Optional robots from the ``example_robot_data`` package (extra ``robots``), imported lazily.

Only the URDF file is taken from the package; :func:`muse_graph.robot.loader.load_robot` builds
it as a fixed-base model like every other (the package's own loaders add a free-flyer root and
load meshes). This module imports nothing else from ``muse_graph.robot``.
"""

from __future__ import annotations

import os
from pathlib import Path

from muse_graph.errors import RobotError

INSTALL_HINT = "pip install 'muse-graph[robots]' (the example-robot-data-loaders package)"


def _legs(names: tuple[str, str, str, str], fmt: str) -> dict[str, str]:
    return {leg: fmt.format(leg=leg, low=leg.lower()) for leg in names}


# name -> default legs (leg -> foot frame), front-left, front-right, hind-left, hind-right.
EXTRA_ROBOTS: dict[str, dict[str, str]] = {
    "go1": _legs(("FL", "FR", "RL", "RR"), "{leg}_foot"),
    "a1": _legs(("FL", "FR", "RL", "RR"), "{leg}_foot"),
    "go2": _legs(("FL", "FR", "RL", "RR"), "{leg}_foot"),
    "anymal_c": _legs(("LF", "RF", "LH", "RH"), "{leg}_FOOT"),
    "hyq": _legs(("LF", "RF", "LH", "RH"), "{low}_foot"),
    "solo12": _legs(("FL", "FR", "HL", "HR"), "{leg}_FOOT"),
}


def extra_urdf_path(name: str) -> Path:
    """Path of the URDF that example_robot_data ships for ``name``.

    Raises RobotError with an install hint when the package is missing.
    """
    try:
        from example_robot_data.robots_loader import ROBOTS
        from example_robot_data.utils import getModelPath
    except ImportError:
        raise RobotError(
            f"robot {name!r} needs the optional robots extra: {INSTALL_HINT}"
        ) from None
    if name not in ROBOTS:
        raise RobotError(f"example_robot_data has no robot {name!r}")
    loader = ROBOTS[name]
    sub = os.path.join(loader.path, loader.urdf_subpath, loader.urdf_filename)
    try:
        return Path(getModelPath(sub)) / sub
    except OSError as exc:  # the package raises IOError when the file is not installed
        raise RobotError(f"example_robot_data cannot find {sub}: {exc}") from None
