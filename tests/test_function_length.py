"""No function in the package is longer than 120 lines (issue 14).

Long estimator cores (a 221-line numba kernel, a 171-line problem builder) were where changes
were hard and risky; this keeps every module of ``muse_graph/`` in small pieces.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "muse_graph"
MAX_LINES = 120


def test_no_function_in_the_package_is_longer_than_120_lines() -> None:
    files = sorted(PACKAGE.rglob("*.py"))
    assert len(files) > 100, f"expected the package's modules under {PACKAGE}, found {len(files)}"
    long = []
    for path in files:
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                n = (node.end_lineno or node.lineno) - node.lineno + 1
                if n > MAX_LINES:
                    rel = path.relative_to(PACKAGE.parent)
                    long.append(f"{rel}:{node.lineno} {node.name} ({n} lines)")
    assert not long, f"functions over {MAX_LINES} lines: {long}"
