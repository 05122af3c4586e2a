"""Pydantic models of every config section. Unknown keys are an error that names them.

Each section is added by the issue that needs it; every field carries a default and a
description, which ``configs/README.md`` and ``muse-graph run --help-config`` show.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from muse_graph.errors import ConfigError


class _Yaml12FloatLoader(yaml.SafeLoader):
    """SafeLoader that reads ``1e-3`` as a float (YAML 1.2); PyYAML's 1.1 rules read a string."""


_Yaml12FloatLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
        |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
        |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
        re.X,
    ),
    list("-+0123456789."),
)


def yaml_load(text: str) -> Any:
    """Parse YAML text, reading exponent floats such as ``1e-3`` as numbers."""
    return yaml.load(text, Loader=_Yaml12FloatLoader)


class StrictModel(BaseModel):
    """A config section: unknown keys are rejected, values are validated on assignment."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True)


class TopicMap(StrictModel):
    """Which bag topic holds which stream. ``{leg}`` in ``feet_wrench`` is the leg name."""

    imu: str = Field("/imu", description="sensor_msgs/Imu topic")
    joint_states: str = Field("/joint_states", description="sensor_msgs/JointState topic")
    feet_wrench: str = Field(
        "/feet/{leg}/wrench",
        description="geometry_msgs/WrenchStamped topic per foot; {leg} is replaced by the leg name",
    )
    camera: str = Field("/camera/odom", description="nav_msgs/Odometry topic of the camera")
    groundtruth: str = Field(
        "/groundtruth/pose",
        description="geometry_msgs/PoseStamped (or nav_msgs/Odometry) ground-truth topic",
    )
    groundtruth_feet: str = Field(
        "/groundtruth/feet", description="muse_graph_msgs/msg/FootLabels contact and slip labels"
    )
    meta: str = Field("/muse_graph/meta", description="std_msgs/String holding meta.yaml")

    def explicit(self) -> set[str]:
        """Names of the streams whose topic the user set explicitly (so it must exist)."""
        return set(self.model_fields_set)


class DatasetConfig(StrictModel):
    """Where the recording comes from."""

    path: Path | None = Field(
        None, description="recording: .bag file, ROS 2 bag directory, .mcap file or CSV folder"
    )
    format: Literal["auto", "ros1", "ros2", "csv"] = Field(
        "auto", description="reader to use; auto guesses it from the path"
    )
    topics: TopicMap = Field(default_factory=TopicMap, description="topic map for ROS bags")


class RobotConfig(StrictModel):
    """The robot model. Unset keys come from the recording's meta.yaml."""

    model: str | None = Field(
        None, description="built-in model name (aliengo) or URDF path; default: meta.yaml robot"
    )
    legs: dict[str, str] | None = Field(
        None, description="leg name -> foot frame name in the URDF; default: meta.yaml legs"
    )
    T_b_imu: list[float] | str | None = Field(
        None, description="IMU in base, [x, y, z, qw, qx, qy, qz] or a URDF frame name"
    )
    T_b_c: list[float] | str | None = Field(
        None, description="camera in base, [x, y, z, qw, qx, qy, qz] or a URDF frame name"
    )


class Config(StrictModel):
    """A whole experiment config."""

    dataset: DatasetConfig = Field(default_factory=DatasetConfig, description="input data")
    robot: RobotConfig = Field(default_factory=RobotConfig, description="robot model")


def _format_validation_error(err: ValidationError, model: type[BaseModel]) -> str:
    e = err.errors()[0]
    loc = ".".join(str(p) for p in e["loc"])
    if e["type"] == "extra_forbidden":
        parent: type[BaseModel] | None = model
        for part in e["loc"][:-1]:
            fld = parent.model_fields.get(str(part)) if parent is not None else None
            ann = fld.annotation if fld is not None else None
            parent = ann if isinstance(ann, type) and issubclass(ann, BaseModel) else None
        allowed = ", ".join(parent.model_fields) if parent is not None else "?"
        return f"unknown config key '{loc}' (allowed here: {allowed})"
    return f"bad config value at '{loc}': {e['msg']}"


def parse_override(item: str) -> tuple[list[str], Any]:
    """Split ``key.path=value`` into the key path and the YAML-parsed scalar value."""
    if "=" not in item:
        raise ConfigError(f"--set expects key.path=value, got {item!r}")
    key, raw = item.split("=", 1)
    parts = [p for p in key.strip().split(".") if p]
    if not parts:
        raise ConfigError(f"--set has an empty key in {item!r}")
    try:
        value = yaml_load(raw) if raw.strip() else None
    except yaml.YAMLError as exc:
        raise ConfigError(f"--set {key}: value {raw!r} is not valid YAML ({exc})") from None
    return parts, value


def apply_overrides(data: dict[str, Any], overrides: list[str]) -> dict[str, Any]:
    """Apply ``--set key.path=value`` overrides to a raw config dict (returns a new dict)."""
    import copy

    out = copy.deepcopy(data)
    for item in overrides:
        parts, value = parse_override(item)
        node = out
        for p in parts[:-1]:
            nxt = node.get(p)
            if nxt is None:
                nxt = node[p] = {}
            if not isinstance(nxt, dict):
                raise ConfigError(f"--set {'.'.join(parts)}: '{p}' is not a section")
            node = nxt
        node[parts[-1]] = value
    return out


def config_from_dict(data: dict[str, Any] | None) -> Config:
    """Validate a raw dict into a :class:`Config`, raising :class:`ConfigError` on bad keys."""
    try:
        return Config.model_validate(data or {})
    except ValidationError as err:
        raise ConfigError(_format_validation_error(err, Config)) from None


def load_config(path: Path | None, overrides: list[str] | None = None) -> Config:
    """Read a YAML config (or the defaults when path is None) and apply overrides."""
    data: dict[str, Any] = {}
    if path is not None:
        try:
            loaded = yaml_load(Path(path).read_text())
        except FileNotFoundError:
            raise ConfigError(f"config file not found: {path}") from None
        except yaml.YAMLError as exc:
            raise ConfigError(f"config {path} is not valid YAML: {exc}") from None
        if loaded is not None and not isinstance(loaded, dict):
            raise ConfigError(f"config {path} must be a mapping at the top level")
        data = loaded or {}
    return config_from_dict(apply_overrides(data, overrides or []))
