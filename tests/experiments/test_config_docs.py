"""Every config key is documented, the README is current, shipped configs validate."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
from pydantic import BaseModel

from muse_graph.config import Config, config_from_dict, load_config
from muse_graph.config_docs import _section_model, config_reference
from muse_graph.errors import ConfigError

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = [
    "default.yaml",
    "stairs.yaml",
    "rocks_slippery.yaml",
    "rocks_slippery_no_camera.yaml",
    "rocks_slippery_no_camera_no_slip.yaml",
    "flat_trot.yaml",
]


def _leaf_keys(model: type[BaseModel], prefix: str = "") -> list[tuple[str, str | None]]:
    out = []
    for name, f in model.model_fields.items():
        sub = _section_model(f.annotation)
        if sub is not None:
            out += _leaf_keys(sub, f"{prefix}{name}.")
        out.append((f"{prefix}{name}", f.description))
    return out


def test_every_key_has_a_description_in_the_reference() -> None:
    text = config_reference()
    keys = _leaf_keys(Config)
    assert len(keys) > 30, "the walk reaches the nested sections"
    for key, desc in keys:
        assert desc, f"config key {key} has no description"
        assert f"| `{key}` |" in text, f"config key {key} missing from the reference"


def test_readme_is_the_generated_reference() -> None:
    readme = (ROOT / "configs" / "README.md").read_text()
    assert readme == config_reference(), (
        "configs/README.md is stale: run python -m muse_graph.config_docs configs/README.md"
    )


def test_help_config_prints_the_reference() -> None:
    res = subprocess.run(
        [str(ROOT / ".venv" / "bin" / "muse-graph"), "run", "--help-config"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == config_reference().strip(), "--help-config shows the reference"


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_configs_validate_and_name_data(name: str) -> None:
    cfg = load_config(ROOT / "configs" / name)
    assert cfg.dataset.path is not None or cfg.dataset.simulate is not None, f"{name}: no data"
    assert cfg.estimators, f"{name} runs no estimator"


def test_ablation_configs_differ_only_where_intended() -> None:
    base = load_config(ROOT / "configs" / "rocks_slippery.yaml")
    nocam = load_config(ROOT / "configs" / "rocks_slippery_no_camera.yaml")
    noslip = load_config(ROOT / "configs" / "rocks_slippery_no_camera_no_slip.yaml")
    assert base.frontend.camera and base.frontend.slip.enabled, "baseline: camera and slip on"
    assert not nocam.frontend.camera and nocam.frontend.slip.enabled, "no_camera keeps slip on"
    assert not noslip.frontend.camera and not noslip.frontend.slip.enabled, "no_slip: both off"
    assert "camera" not in nocam.estimators, "no camera baseline without a camera"
    same = nocam.model_dump()
    same["frontend"]["slip"]["enabled"] = False
    same["backend"]["leg"]["kernel"] = "none"  # the Cauchy kernel is a slip mechanism too
    assert same == noslip.model_dump(), "the two proprioceptive configs differ only in slip"


def test_estimator_names_are_checked() -> None:
    with pytest.raises(ConfigError, match=r"unknown estimator \['kalman'\].*known: camera"):
        config_from_dict({"estimators": ["filter", "kalman"]})
    with pytest.raises(ConfigError, match="evaluation estimator"):
        config_from_dict({"evaluation": {"estimators": ["isam3"]}})
    with pytest.raises(ConfigError, match="listed twice"):
        config_from_dict({"estimators": ["filter", "filter"]})
    with pytest.raises(ConfigError, match=r"'dataset\.simulate\.scenaro'.*scenario, seed"):
        config_from_dict({"dataset": {"simulate": {"scenaro": "x"}}})
