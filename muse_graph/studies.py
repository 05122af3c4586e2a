"""What the notebooks need to run from any working directory: the studies and an output folder.

The studies live in the top-level ``experiments`` package (installed with muse-graph). A source
checkout that is not installed still has it beside ``muse_graph/``, which is tried next.
"""

from __future__ import annotations

import importlib
import os
import sys
from pathlib import Path
from types import ModuleType

from muse_graph.errors import ConfigError

OUT_ENV = "MUSE_GRAPH_NOTEBOOK_OUT"


def load_study(name: str) -> ModuleType:
    """The module ``experiments.<name>`` (e.g. ``paper_fig2_stairs``)."""
    try:
        return importlib.import_module(f"experiments.{name}")
    except ModuleNotFoundError as exc:
        if exc.name not in ("experiments", f"experiments.{name}"):
            raise
    checkout = Path(__file__).resolve().parents[1]
    if not (checkout / "experiments" / f"{name}.py").is_file():
        raise ConfigError(
            f"study {name!r} not found: install muse-graph with its experiments package, or run "
            "from a source checkout"
        )
    sys.path.insert(0, str(checkout))
    return importlib.import_module(f"experiments.{name}")


def study_out(name: str, out: str | Path | None = None) -> Path:
    """A notebook's study folder: ``out`` when given, else ``$MUSE_GRAPH_NOTEBOOK_OUT/<name>``,
    else ``results/notebooks/<name>``; a relative path is relative to the working directory."""
    if out is not None:
        return Path(out).expanduser()
    base = os.environ.get(OUT_ENV)
    return (Path(base).expanduser() if base else Path("results") / "notebooks") / name
