"""meta.yaml text <-> :class:`~muse_graph.recording.Meta`, shared by the CSV and bag formats."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import yaml

from muse_graph.config import yaml_error_line
from muse_graph.errors import DataError, RecordingError
from muse_graph.recording import Meta


def _plain(value: Any) -> Any:
    """Turn numpy scalars/arrays and tuples inside meta extras into YAML-safe Python values."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    return value


def meta_to_yaml(meta: Meta) -> str:
    """meta.yaml text of ``meta`` (floats in repr precision, key order kept)."""
    try:
        return yaml.safe_dump(_plain(meta.to_dict()), sort_keys=False, allow_unicode=True)
    except yaml.YAMLError as exc:
        raise DataError(f"meta cannot be written as YAML: {exc}") from None


def meta_from_yaml(text: str, source: str, base_dir: Path | None) -> Meta:
    """Parse meta.yaml text read from ``source`` (a file or topic, for error messages)."""
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise DataError(f"{source}: meta is not valid YAML ({yaml_error_line(exc)})") from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise DataError(f"{source}: meta must be a YAML mapping, got {type(data).__name__}")
    try:
        return Meta.from_dict(data, base_dir=base_dir)
    except RecordingError as exc:
        raise DataError(f"{source}: {exc}") from None
