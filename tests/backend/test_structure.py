"""Structure rule of the back end: no probing of the front end's result."""

from __future__ import annotations

import ast
from pathlib import Path

BACKEND = Path(__file__).resolve().parents[2] / "muse_graph" / "backend"


def test_the_backend_does_not_probe_attributes() -> None:
    """The front end's result arrives as a typed FrontendTrack: no hasattr, and getattr only on
    the config (backend/imu.py reads noise settings by name)."""
    found = []
    for path in sorted(BACKEND.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
                name = node.func.id
                first = node.args[0] if node.args else None
                on_cfg = isinstance(first, ast.Name) and first.id == "cfg"
                if name == "hasattr" or (name == "getattr" and not on_cfg):
                    found.append(f"{path.name}:{node.lineno} {name}")
            if isinstance(node, ast.ExceptHandler) and "AttributeError" in ast.unparse(
                node.type or ast.Constant(None)
            ):
                found.append(f"{path.name}:{node.lineno} except AttributeError")
    assert not found, f"attribute probing in the back end: {found}"
