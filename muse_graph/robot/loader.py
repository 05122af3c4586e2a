"""Building a RobotModel from a built-in name, a URDF path or an ``example_robot_data`` robot."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import pinocchio as pin

from muse_graph.errors import RobotError
from muse_graph.robot.extra_models import EXTRA_ROBOTS, extra_urdf_path
from muse_graph.robot.model import RobotModel

MODELS_DIR = Path(__file__).parent / "models"

QUADRUPED_LEGS = ("FL", "FR", "RL", "RR")

# Built-in models shipped as URDF files in models/: name -> default legs (leg -> foot frame).
BUILTIN: dict[str, dict[str, str]] = {
    "aliengo": {leg: f"{leg}_foot" for leg in QUADRUPED_LEGS},
}


NO_ROBOT = (
    "no robot: set robot.model in the config, or robot: in meta.yaml "
    f"(built-in: {', '.join([*BUILTIN, *EXTRA_ROBOTS])}; or a URDF path)"
)


def load_robot(
    name_or_path: str | Path,
    legs: Mapping[str, str] | None = None,
    base_dir: Path | None = None,
) -> RobotModel:
    """Load a robot by built-in name (``aliengo``), URDF path, or ``example_robot_data`` name.

    legs: leg name -> foot frame name. Default: the built-in model's legs, or for a URDF every
    frame whose name ends in ``foot`` (leg name = the name without a trailing ``_foot``).
    base_dir: folder that a relative URDF path is relative to (a recording's folder).
    Raises RobotError for an unknown name, an unreadable URDF or a missing foot frame.
    """
    key = str(name_or_path)
    if not key:
        raise RobotError(NO_ROBOT)
    if key in BUILTIN:
        return from_urdf(MODELS_DIR / f"{key}.urdf", legs or BUILTIN[key], name=key)
    path = Path(key).expanduser()
    if not path.is_absolute() and base_dir is not None:
        path = Path(base_dir) / path
    if path.suffix.lower() == ".urdf" or path.is_file():
        if not path.is_file():
            raise RobotError(f"URDF file not found: {path}")
        return from_urdf(path, legs)
    if key in EXTRA_ROBOTS:
        return from_urdf(extra_urdf_path(key), legs or EXTRA_ROBOTS[key], name=key)
    raise RobotError(
        f"unknown robot {key!r}: not a built-in model ({', '.join(BUILTIN)}), not a URDF file, "
        f"nor an example_robot_data robot ({', '.join(EXTRA_ROBOTS)})"
    )


def from_urdf(
    path: Path, legs: Mapping[str, str] | None = None, name: str | None = None
) -> RobotModel:
    """RobotModel of a URDF file as a fixed-base model (the URDF root link is the base)."""
    try:
        model = pin.buildModelFromUrdf(str(path))
    except (RuntimeError, ValueError) as exc:
        raise RobotError(f"cannot build a model from URDF {path}: {exc}") from None
    if legs is None:
        legs = guess_legs(model)
        if len(legs) < 2:
            raise RobotError(
                f"URDF {path}: give the legs (leg name -> foot frame); no frames ending in "
                f"'foot' were found among {[str(f.name) for f in model.frames][1:]}"
            )
    return RobotModel(model, legs, name=name, urdf_path=Path(path))


def guess_legs(model: pin.Model) -> dict[str, str]:
    """Leg -> foot frame for every link frame whose name ends in ``foot`` (``FL_foot`` -> FL)."""
    legs: dict[str, str] = {}
    for f in model.frames:
        n = str(f.name)
        if f.type == pin.FrameType.BODY and n.lower().endswith("foot"):
            leg = n[: -len("foot")].rstrip("_") or n
            legs.setdefault(leg, n)
    return legs
