"""The simulator's own tests check the ideal model exactly, so here ``sim`` defaults to
``realism="off"`` (issue 16: realism off is the old simulator, bit for bit). The realism tests
(test_realism.py) pass the level they need explicitly."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pytest


@pytest.fixture(scope="session")
def sim(sim: Callable[..., Any]) -> Callable[..., Any]:
    """The session ``sim`` factory with ``realism="off"`` unless a test names a level."""

    def make(scenario: str, *, realism: str = "off", **kw: Any) -> Any:
        return sim(scenario, realism=realism, **kw)

    return make
