"""The front end's functions stay short (issue 14: no function over 120 lines)."""

from __future__ import annotations

import ast
from pathlib import Path

import muse_graph.frontend

MAX_LINES = 120


def test_no_frontend_function_is_longer_than_120_lines() -> None:
    root = Path(muse_graph.frontend.__file__).parent
    files = sorted(root.glob("*.py"))
    assert len(files) >= 10, f"expected the front end's modules under {root}, found {len(files)}"
    long = []
    for path in files:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                n = (node.end_lineno or node.lineno) - node.lineno + 1
                if n > MAX_LINES:
                    long.append(f"{path.name}:{node.lineno} {node.name} ({n} lines)")
    assert not long, f"functions over {MAX_LINES} lines: {long}"
