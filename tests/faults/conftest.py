"""Recordings shared by the fault suite (simulated once per session, written once per module)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from muse_graph.io import save_recording


@pytest.fixture(scope="session")
def save_csv(tmp_path_factory: pytest.TempPathFactory) -> Callable[..., Path]:
    """``save_csv(rec, name)``: the recording written once as a CSV folder, its path."""
    root = tmp_path_factory.mktemp("fault_recordings")
    made: dict[str, Path] = {}

    def save(rec: Any, name: str) -> Path:
        if name not in made:
            save_recording(rec, root / name, "csv")
            made[name] = root / name
        return made[name]

    return save
