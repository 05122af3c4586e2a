"""Fixtures of the I/O tests: hand-built recordings, each built once per session."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pytest
from iohelpers import build_recording

from muse_graph.recording import Recording


@pytest.fixture(scope="session")
def make_rec() -> Callable[..., Recording]:
    """Factory ``make_rec(camera=True, full_force=True, optional_fields=True)``, cached."""
    cache: dict[tuple[Any, ...], Recording] = {}

    def make(**kw: Any) -> Recording:
        key = tuple(sorted(kw.items()))
        if key not in cache:
            cache[key] = build_recording(**kw)
        return cache[key]

    return make
