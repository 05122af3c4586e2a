"""Config parsing: unknown keys are named, overrides are YAML scalars."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from muse_graph.config import (
    apply_overrides,
    config_from_dict,
    load_config,
    parse_override,
    set_dotted,
)
from muse_graph.errors import ConfigError


def test_unknown_top_level_key_is_named_with_allowed_keys() -> None:
    with pytest.raises(ConfigError, match=r"unknown config key 'bogus' \(allowed here: .*dataset"):
        config_from_dict({"bogus": 1})


def test_unknown_nested_key_lists_section_keys() -> None:
    with pytest.raises(ConfigError, match=r"'dataset\.pth'.*allowed here: path, format, topics"):
        config_from_dict({"dataset": {"pth": "x"}})


def test_bad_value_names_key() -> None:
    with pytest.raises(ConfigError, match=r"bad config value at 'dataset\.format'"):
        config_from_dict({"dataset": {"format": "ros7"}})


def test_topic_map_records_explicit_topics() -> None:
    cfg = config_from_dict({"dataset": {"topics": {"camera": "/t265/odom"}}})
    assert cfg.dataset.topics.camera == "/t265/odom", "explicit topic is kept"
    assert cfg.dataset.topics.explicit() == {"camera"}, "only the set topic counts as explicit"
    assert cfg.dataset.topics.imu == "/imu", "defaults stay the documented topics (data/README.md)"


def test_load_config_file_and_override(tmp_path: Path) -> None:
    p = tmp_path / "c.yaml"
    p.write_text("dataset:\n  format: csv\n")
    cfg = load_config(p, ["dataset.format=ros1", "robot.model=aliengo"])
    assert cfg.dataset.format == "ros1", "--set overrides the file"
    assert cfg.robot.model == "aliengo", "--set creates missing sections"
    with pytest.raises(ConfigError, match="not found"):
        load_config(tmp_path / "missing.yaml")
    with pytest.raises(ConfigError, match=r"key\.path=value"):
        load_config(p, ["novalue"])


@given(st.integers() | st.floats(allow_nan=False, allow_infinity=False) | st.booleans())
def test_override_values_parse_as_yaml_scalars(v: int | float | bool) -> None:
    text = str(v).lower() if isinstance(v, bool) else repr(v)
    parts, value = parse_override(f"a.b.c={text}")
    assert parts == ["a", "b", "c"], "dotted key split into parts"
    assert value == v and type(value) is type(v), f"{text!r} must parse back to {v!r}"
    assert apply_overrides({}, [f"a.b={text}"]) == {"a": {"b": v}}, "override nests the value"


def test_a_moved_key_is_one_line_naming_where_it_lives_now() -> None:
    from muse_graph.config import MOVED_KEYS, Config

    assert "frontend.fusion.camera_velocity_std" in MOVED_KEYS, "issue 15's camera R2 move"
    for old, new in MOVED_KEYS.items():
        with pytest.raises(ConfigError) as err:
            config_from_dict(set_dotted({}, old, 0.1))
        msg = str(err.value)
        assert "\n" not in msg and f"'{old}' has moved: use {new}" in msg, msg
        target = new.split(" ")[0]
        if target.startswith("sensors."):
            # The new key is a real one: the same value there is accepted and read back.
            cfg = config_from_dict(set_dotted({}, target, 0.123))
            node: object = cfg
            for part in target.split("."):
                node = getattr(node, part)
            assert node == 0.123, f"{target} does not hold the value given"
    assert isinstance(Config().sensors.camera.velocity_std, float)
